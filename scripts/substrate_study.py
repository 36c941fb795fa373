#!/usr/bin/env python3
"""The substrate-fit study of results/substrates/REPORT.md, end to end: synthetic bevameter tests of known
parameters, `screwprop fit-substrate` on them (peak and residual strength), the fit's figure, the fitted file
on the paper's and the tier's problems (payload, payload map, an uncertainty study on the file's own
`distributions:` block), and the coverage counts of tests/study/substrate_fit_test.cpp at 200 and 2000 seeds.
Every number in the report it writes is read from the outputs of this run; the truth and the test design are
imported from scripts/synthetic_bevameter.py.

usage: /usr/bin/python3 scripts/substrate_study.py [--bin build/release/bin/screwprop]
                                                   [--study-tests build/release/bin/study_tests]
                                                   [--seed 1] [--coverage-seeds 2000]
"""
import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time
from decimal import ROUND_HALF_UP, Decimal

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import plot_substrate_fit  # noqa: E402
import plot_sweep  # noqa: E402
import synthetic_bevameter as gen  # noqa: E402

OUT = "results/substrates/synthetic"
REPORT = "results/substrates/REPORT.md"
FIT_TEST = "tests/study/substrate_fit_test.cpp"
FIT_CLI_TEST = "tests/cli/fit_substrate_test.cpp"
# The uncertainty study on the paper's problem (as in tests/cli/fit_substrate_test.cpp).
UQ_SAMPLES, UQ_SEED, UQ_RELIABILITY = 200, 3, 0.95
SWEEP_X = "drive.ballast_diameter=30mm:70mm:5"
SWEEP_Y = "drive.blade_height=4mm:16mm:7"


def run(cmd, **kw):
    print("+", " ".join(cmd), flush=True)
    r = subprocess.run(cmd, cwd=kw.pop("cwd", ROOT), capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.stderr.write(r.stdout + r.stderr)
        raise SystemExit(f"failed ({r.returncode}): {' '.join(cmd)}")
    return r.stdout


def sep(x):
    """An integer with thin spaces between thousands, as the report writes them: 31 550."""
    return f"{int(round(x)):,}".replace(",", " ")


def r10(x):
    return sep(round(x, -1))


def coverage(study_tests, seeds):
    env = dict(os.environ)
    if seeds is not None:
        env["SCREWPROP_FIT_SEEDS"] = str(seeds)
    out = run([study_tests, "--gtest_filter=SubstrateFit.*IntervalsCoverAtTheStatedRate"], env=env)
    b = re.search(r"Bekker 95% coverage over (\d+) seeds: n (\d+), k_c (\d+), k_phi (\d+)", out)
    s = re.search(r"Shear 95% coverage over (\d+) seeds: c (\d+), phi (\d+), K (\d+)", out)
    if not (b and s) or b.group(1) != s.group(1):
        raise SystemExit("study_tests did not print the coverage counts:\n" + out)
    n = int(b.group(1))
    counts = dict(zip(("bekker_n", "bekker_k_c", "bekker_k_phi"), map(int, b.groups()[1:])))
    counts.update(zip(("cohesion", "friction_angle", "shear_deformation_modulus"), map(int, s.groups()[1:])))
    return n, counts


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default="build/release/bin/screwprop")
    ap.add_argument("--study-tests", default="build/release/bin/study_tests")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--coverage-seeds", type=int, default=2000)
    a = ap.parse_args()
    t0 = time.time()
    binp = os.path.abspath(os.path.join(ROOT, a.bin))
    stp = os.path.abspath(os.path.join(ROOT, a.study_tests))
    for b in (binp, stp):
        if not os.access(b, os.X_OK):
            raise SystemExit(f"{b}: not found (build it, or pass --bin / --study-tests)")
    os.chdir(ROOT)

    # 1. Data, fit (peak strength: the default), figure.
    # The generator and the plots run in this process (no interpreter and matplotlib start-up per figure).
    print(f"+ synthetic_bevameter {OUT} --seed {a.seed}", flush=True)
    gen.main([OUT, "--seed", str(a.seed)])
    sk, sh, yml = f"{OUT}/sinkage.csv", f"{OUT}/shear.csv", f"{OUT}/synthetic_loam.yaml"
    fit_txt = run([binp, "fit-substrate", "--sinkage", sk, "--shear", sh, "--name", "synthetic_loam",
                   "--density", "1500", "--out", yml, "--json-out", f"{OUT}/fit.json"])
    with open(f"{OUT}/fit.txt", "w") as f:
        f.write(fit_txt)
    print(f"+ plot_substrate_fit {OUT}/fit.json {OUT}", flush=True)
    plot_substrate_fit.plot(f"{OUT}/fit.json", OUT)
    fit = json.load(open(f"{OUT}/fit.json"))
    # The residual-strength variant (no file written).
    run([binp, "fit-substrate", "--sinkage", sk, "--shear", sh, "--name", "synthetic_loam",
         "--strength", "residual", "--json-out", f"{OUT}/fit_residual.json"])
    res = json.load(open(f"{OUT}/fit_residual.json"))

    # 2. The fitted file on the problems: check, payload, the payload map.
    subst = f"substrates=[../{yml}]"
    run([binp, "check", "problems/paper_maarco.yaml", "--set", subst])
    run([binp, "check", "problems/maarco_terramechanics.yaml", "--set", subst])
    pay = {}
    for p in ("paper_maarco", "maarco_terramechanics"):
        out = run([binp, "payload", f"problems/{p}.yaml", "--set", subst, "--json"])
        with open(f"{OUT}/payload_{p}.json", "w") as f:
            f.write(out)
        pay[p] = json.loads(out)["results"][0]
    shutil.rmtree(f"{OUT}/sweep", ignore_errors=True)
    run([binp, "sweep", "problems/maarco_terramechanics.yaml", "--set", subst,
         "--x", SWEEP_X, "--y", SWEEP_Y, "--out", f"{OUT}/sweep"])
    print(f"+ plot_sweep {OUT}/sweep --out {OUT}/payload_map.png", flush=True)
    plot_sweep.plot(f"{OUT}/sweep", f"{OUT}/payload_map.png")

    # 3. The uncertainty study on the file's own distributions, the paper's problem.
    uq = f"{OUT}/uncertainty"
    shutil.rmtree(uq, ignore_errors=True)
    os.makedirs(uq)
    with open("problems/paper_maarco.yaml") as f:
        prob = f.read()
    prob, k = re.subn(r"(?m)^substrates: .*$", "substrates: [../synthetic_loam.yaml]", prob)
    assert k == 1
    with open(f"{uq}/problem.yaml", "w") as f:
        f.write("# problems/paper_maarco.yaml on the fitted file (written by scripts/substrate_study.py)\n" + prob)
    with open(f"{uq}/m.batch.yaml", "w") as f:
        f.write("# written by scripts/substrate_study.py\nstudies:\n  - name: rel\n    kind: uncertainty\n"
                "    problems: [problem.yaml]\n"
                f"    uncertainty: {{samples: {UQ_SAMPLES}, seed: {UQ_SEED}, reliability: {UQ_RELIABILITY},"
                " distributions: {}}\n")
    run([binp, "batch", "m.batch.yaml", "--out", "out", "--quiet"], cwd=os.path.join(ROOT, uq))
    with open(f"{uq}/out/results.csv") as f:
        row = next(csv.DictReader(f))
    if row["status"] != "ok":
        raise SystemExit(f"uncertainty case failed: {row}")
    # one column per output in results.csv (docs/batch.md#output)
    uqo = {k: float(row[k]) for k in ("reliability", "reliable_payload_kg", "nominal_payload_kg")}
    uqo["samples"] = int(float(row["samples"]))

    # 4. Coverage (the ctest's default seed count, and more).
    n_lo, cov_lo = coverage(stp, None)
    n_hi, cov_hi = coverage(stp, a.coverage_seeds)
    src = open(FIT_TEST).read()
    lo_b = float(re.search(r"EXPECT_GE\(c, ([0-9.]+) \* seeds\)", src).group(1))
    hi_b = float(re.search(r"EXPECT_LE\(c, ([0-9.]+) \* seeds\)", src).group(1))

    write_report(a.seed, fit, res, pay, uqo, (n_lo, cov_lo), (n_hi, cov_hi), (lo_b, hi_b))
    print(f"wrote {REPORT} in {time.time() - t0:.1f} s")


def write_report(a_seed, fit, res, pay, uqo, lo, hi, bounds):
    T = gen.TRUTH
    s, h = fit["sinkage"], fit["shear"]
    deg = math.degrees
    mm = 1e3

    def row(key, truth, est, scale, fmt_v, fmt_se, fmt_hw, truth_txt, unit=""):
        v, se, hw = est["value"] * scale, est["se"] * scale, est["ci95"] * scale
        inside = "yes" if abs(est["value"] - truth) <= est["ci95"] else "**no**"
        return f"| {key} | {truth_txt} | {fmt_v(v)} ± {fmt_se(se)}{unit} | {fmt_hw(hw)} | {inside} |"

    def f(n):
        return lambda x: f"{x:.{n}f}"

    phi_est = {k: deg(v) for k, v in h["friction_angle_rad"].items()}
    table = [
        row("bekker_n", T["n"], s["bekker_n"], 1, f(4), f(4), f(3), f"{T['n']:g}"),
        row("bekker_k_c", T["k_c"], s["bekker_k_c"], 1, r10, sep, r10, f"{sep(T['k_c'])} N/m^{T['n'] + 1:g}"),
        row("bekker_k_phi", T["k_phi"], s["bekker_k_phi"], 1, r10, r10, r10,
            f"{sep(T['k_phi'])} N/m^{T['n'] + 2:g}"),
        row("cohesion", T["c"], h["cohesion_pa"], 1e-3, f(3), f(3), f(3), f"{T['c'] / 1e3:.2f} kPa", " kPa"),
        row("friction_angle", deg(T["phi"]), phi_est, 1, f(2), f(2), f(2), f"{deg(T['phi']):.2f}°", "°"),
        row("shear_deformation_modulus", T["K"], h["shear_deformation_modulus_m"], mm, f(2), f(2), f(2),
            f"{T['K'] * mm:.1f} mm", " mm"),
    ]
    order = s["covariance_order"]
    cv = s["covariance"]
    i, j = order.index("bekker_k_c"), order.index("bekker_k_phi")
    corr = cv[i][j] / math.sqrt(cv[i][i] * cv[j][j])
    dropped = len(s["dropped"]) + len(h["dropped"])
    dropped_txt = "no point dropped" if dropped == 0 else f"{dropped} point{'s' if dropped > 1 else ''} dropped"
    tm = pay["maarco_terramechanics"]
    paper = pay["paper_maarco"]
    c_pk, c_res = h["cohesion_pa"], res["shear"]["cohesion_pa"]
    p_pk, p_res = h["friction_angle_rad"], res["shear"]["friction_angle_rad"]
    phi_high = "a little high" if p_pk["value"] > T["phi"] else "not high"
    c_high = "high" if c_pk["value"] > T["c"] else "not high"
    wider = "wider but honest" if (c_res["ci95"] > c_pk["ci95"] and p_res["ci95"] > p_pk["ci95"]) else "honest"
    res_inside = all(abs(e["value"] - t) <= e["ci95"] for e, t in ((c_res, T["c"]), (p_res, T["phi"])))
    j_max = gen.DISPLACEMENT_STEP_MM * gen.DISPLACEMENT_STEPS / mm
    z_lo, z_hi = gen.SINKAGE_STEP_MM, gen.SINKAGE_STEP_MM * gen.SINKAGE_STEPS
    widths = ", ".join(f"{b:g}" for b in gen.PLATE_WIDTHS_MM)
    pressures = ", ".join(f"{p:g}" for p in gen.NORMAL_PRESSURES_KPA)
    assert fit["shear"]["strength"] == "peak" and res["shear"]["strength"] == "residual"

    n_lo, cov_lo = lo
    n_hi, cov_hi = hi
    names = ["bekker_n", "bekker_k_c", "bekker_k_phi", "cohesion", "friction_angle", "shear_deformation_modulus"]
    label = {"cohesion": "cohesion (residual)", "friction_angle": "friction_angle (residual)"}
    def pct(c, n):  # exact, half up: 1897 of 2000 is 94.9 %
        return str((Decimal(100 * c) / Decimal(n)).quantize(Decimal("0.1"), rounding=ROUND_HALF_UP))

    cov_rows = [f"| {label.get(k, k)} | {cov_lo[k]} ({pct(cov_lo[k], n_lo)} %) | "
                f"{cov_hi[k]} ({pct(cov_hi[k], n_hi)} %) |" for k in names]
    se_rate = math.sqrt(0.95 * 0.05 / n_hi)
    dev = {k: abs(cov_hi[k] / n_hi - 0.95) / se_rate for k in names}
    far = max(names, key=dev.get)
    if dev[far] <= 1:
        within = "every parameter is within 1 se of the stated rate"
    else:
        inside = sum(dev[k] <= 1 for k in names)
        within = (f"{inside} of {len(names)} parameters are within 1 se of the stated rate, the farthest "
                  f"({far}, {pct(cov_hi[far], n_hi)} %) {dev[far]:.2f} se from it")
    lo_b, hi_b = bounds

    text = f"""# Substrate files from measurements: the fit, its coverage, and a round trip

Issue 16. `screwprop fit-substrate` (docs/config.md, "Fitting a substrate"; method in docs/model.md §9.8)
turns plate-sinkage and shear tests into a substrate file with standard errors and a `distributions:` block.
Written by `scripts/substrate_study.py` from the outputs of its own run (`results/substrates/synthetic/`).

## No published case

**None could be had.** The search tool was asked for published plate-sinkage or shear-test *readings*
(Bekker's and Wong's books, the papers they tabulate, bevameter papers) and returned no table of raw
readings: only abstracts and fitted parameters (e.g. an ISTRO 2014 heavy-clay bevameter paper quoting its
fitted k_c, k_φ, n, without its readings). A fit needs the readings, and digitising curves from figures we
could not see was not an option. So there is no fit of a real terrain compared with its published
parameters here; the round trip below is on synthetic data from known parameters instead. Whoever has a
bevameter file can run the same two commands on it.

## Synthetic round trip

`scripts/synthetic_bevameter.py results/substrates/synthetic --seed {a_seed}` writes the two CSV files from known
parameters with Gaussian noise: plates {widths} mm wide, z = {z_lo:g}…{z_hi:g} mm, sd {gen.SD_PRESSURE_PA / 1e3:g} kPa; shear tests at
σ = {pressures} kPa, j = 0…{j_max * mm:g} mm, sd {gen.SD_SHEAR_PA / 1e3:g} kPa. Then:

```sh
screwprop fit-substrate --sinkage results/substrates/synthetic/sinkage.csv \\
    --shear results/substrates/synthetic/shear.csv --name synthetic_loam --density 1500 \\
    --out results/substrates/synthetic/synthetic_loam.yaml --json-out results/substrates/synthetic/fit.json
/usr/bin/python3 scripts/plot_substrate_fit.py results/substrates/synthetic/fit.json results/substrates/synthetic
screwprop sweep problems/maarco_terramechanics.yaml \\
    --set "substrates=[../results/substrates/synthetic/synthetic_loam.yaml]" \\
    --x {SWEEP_X} --y {SWEEP_Y} --out results/substrates/synthetic/sweep
/usr/bin/python3 scripts/plot_sweep.py results/substrates/synthetic/sweep --out results/substrates/synthetic/payload_map.png
```

| key | truth | fitted ± se | 95 % half-width | inside? |
|---|---|---|---|---|
""" + "\n".join(table) + f"""

(default options: {s['weighting']} weights, {h['strength']} shear stress.) Bekker R² = {s['r_squared']:.4f}
(rms {s['rms_residual_pa'] / 1e3:.2f} kPa against the {gen.SD_PRESSURE_PA / 1e3:g} kPa noise), Mohr–Coulomb R² = {h['mohr_coulomb_r_squared']:.5f}, Janosi–Hanamoto R² = {h['janosi_r_squared']:.4f} (rms {h['janosi_rms_residual_pa'] / 1e3:.2f} kPa against {gen.SD_SHEAR_PA / 1e3:g} kPa);
{dropped_txt}. k_c and k_φ are correlated ({corr:+.2f}): the plate sizes separate them, but not by much.

![fit](synthetic/substrate_fit.png)

The written file (`synthetic/synthetic_loam.yaml`) loads with `screwprop check`, runs `payload` on the paper's
problem ({paper['max_payload_kg']:.1f} kg) and on the tier's (`maarco_terramechanics`: {tm['max_payload_kg']:.1f} kg,
{tm['limit']}-limited), and gives the payload map:

![payload map](synthetic/payload_map.png)

With `distributions: {{}}` in a manifest, an uncertainty study on it draws cohesion and friction angle from
the file's own block: {uqo['samples']} samples, reliability {uqo['reliability']:g} on the paper's problem give a reliable payload of
{uqo['reliable_payload_kg']:.1f} kg against the nominal {uqo['nominal_payload_kg']:.1f} kg (`synthetic/uncertainty/`; {FIT_CLI_TEST}
checks that it is lower).

**Peak against residual.** The peak shear stress of a noisy plateau sits above the asymptote by about the
largest of the plateau's noise draws, so with `--strength peak` c comes out {c_high} ({c_pk['value'] / 1e3:.2f} kPa for {T['c'] / 1e3:.2f}) and φ {phi_high}.
`--strength residual` (the last reading) is unbiased when the tests run well past K
(here to {j_max / T['K']:g} K): c = {c_res['value'] / 1e3:.2f} ± {c_res['se'] / 1e3:.2f} kPa, φ = {deg(p_res['value']):.2f} ± {deg(p_res['se']):.2f}°, {wider} intervals{'' if res_inside else ' (not both holding the truth at this seed)'}. The coverage test uses
`residual` for that reason; `peak` stays the default because it is what a bevameter user means by strength
for a soil with a hump.

## Coverage of the 95 % intervals

{FIT_TEST} draws the same design with {n_lo} seeds (the ctest) or more
(`SCREWPROP_FIT_SEEDS={n_hi} build/release/bin/study_tests`) and counts how often the 95 % interval holds the
true value:

| parameter | {n_lo} seeds | {n_hi} seeds |
|---|---|---|
""" + "\n".join(cov_rows) + f"""

At {n_hi} seeds the binomial standard error of a 95 % rate is {100 * se_rate:.1f} %: {within}.
The ctest asserts {100 * lo_b:g}–{100 * hi_b:g} % at {n_lo} seeds.

## Limits

* The coverage is shown for independent Gaussian readings. The default fit (weights from the residuals'
  spread, HC3 standard errors; docs/model.md §9.8) holds its 95 % intervals at 92-97 % whether that spread is
  constant, proportional to the reading or both (tests/study/substrate_fit_test.cpp). Real bevameter scatter
  (plate-to-plate, layering, rate effects) is also correlated within a test; the intervals then understate the
  uncertainty, and the fit's runs-test warning is the sign to look for.
* The Mohr–Coulomb fit has only as many points as normal pressures; with two it has no standard errors.
* The library rows added here (`sandy_loam_michigan`, `clayey_soil_13`) come from a secondary source (public
  code quoting Wong's table); their density and K are stated assumptions. Wong's other rows (LETE sand,
  Upper Michigan/Grenville loam, heavy and lean clay, North Gower clayey loam, further snow rows) are not in
  the library: the search tool found no copy of their numbers.
"""
    with open(REPORT, "w") as fo:
        fo.write(text)


if __name__ == "__main__":
    main()
