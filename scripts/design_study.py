#!/usr/bin/env python3
"""The snow designer's questions answered end to end (docs/design-study.md): every number and figure the page
quotes, into results/design_study/.

usage: /usr/bin/python3 scripts/design_study.py [--out DIR] [--no-doc]

Runs, on problems/snow_designer.yaml (0.3 m drives, a 3 N m motor, snow, SF 1.2):
  1. `screwprop optimize` -> DIR/optimize/optimize.json, and what binds at the optimum over the design plane
     (scripts/plot_optimum.py) -> DIR/optimum.png, with the constraint values there (the Python module's
     `constraints`);
  2. `screwprop tradeoff` over the motor torque limit and over the envelope -> DIR/tradeoff_torque/,
     DIR/tradeoff_envelope/ with their figures (scripts/plot_tradeoff.py);
  3. an uncertainty study of the optimum design on snow (a batch manifest written to DIR/reliability.batch.yaml,
     the scatter of problems/maarco.batch.yaml) -> DIR/batch/, DIR/reliability.png;
  4. the reliability-based design on the same scatter: DIR/snow_designer_reliability.yaml (the problem with
     SF 1 and an optimize.reliability block) -> `screwprop optimize` -> DIR/optimize_reliability/optimize.json
     with its fresh Monte Carlo check; its design is the manifest's second case, a second route to its
     reliability (run before 3., whose manifest needs it).
Then writes DIR/summary.md (every number, each with where it comes from) and, unless --no-doc, the same
answers into the generated block of docs/design-study.md (between its `design_study.py` markers).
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

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.append(os.path.join(ROOT, "build", "release", "python"))
import screwprop  # noqa: E402
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_optimum  # noqa: E402 (scripts/plot_optimum.py)
import plot_tradeoff  # noqa: E402 (scripts/plot_tradeoff.py: drawn here, without a second matplotlib start-up)

PROBLEM = "problems/snow_designer.yaml"
BIN = os.path.join("build", "release", "bin", "screwprop")
DOC = os.path.join("docs", "design-study.md")
BEGIN, END = "<!-- design_study.py: begin (generated, do not edit) -->", "<!-- design_study.py: end -->"
TORQUE_AXIS = "optimize.motor_torque_max=1:5:17"        # N m, steps of 0.25
ENVELOPE_AXIS = "optimize.envelope_max=150mm:250mm:21"  # steps of 5 mm
# The scatter of the reliability study of problems/maarco.batch.yaml: the batch study of the SF optimum (3.) and
# the reliability-based design (4.) draw from these.
SCATTER = (("cohesion", "{dist: lognormal, cv: 0.3}"), ("friction_angle", "{dist: normal, sd: 2 deg}"),
           ("density", "{dist: normal, cv: 0.1}"), ("mu_drive", "{dist: uniform, cv: 0.15}"),
           ("mu_substrate", "{dist: uniform, cv: 0.2}"))
LEVEL = 0.95  # the reliability asked for


def distributions(indent):
    return "".join(f"{' ' * indent}{k}: {v}\n" for k, v in SCATTER)


UNCERTAINTY = (f"    uncertainty:\n      samples: 4000\n      seed: 2026\n      reliability: {LEVEL:g}\n"
               "      distributions:\n" + distributions(8))
# The chance constraint of the reliability-based design (docs/optimize.md "Reliability-based design"), with
# the fixed sample of problems/maarco_design_reliability.yaml: a Latin hypercube of 200 draws.
RELIABILITY = (f"  reliability:\n    target: {LEVEL:g}\n    samples: 200\n    seed: 2026\n    sampling: lhs\n"
               "    distributions:\n" + distributions(6))


def run(*args):
    print("design_study: " + " ".join(args), flush=True)
    subprocess.run(args, check=True, cwd=ROOT, stdout=subprocess.DEVNULL)


def fresh(path):
    """`path` (relative to the repository, as the commands are given it: no machine's paths in their output),
    emptied."""
    if os.path.isdir(os.path.join(ROOT, path)):
        shutil.rmtree(os.path.join(ROOT, path))
    return path


def optimum(problem, folder, what):
    """`screwprop optimize problem --out folder`: its optimize.json, which must have converged."""
    run(BIN, "optimize", problem, "--out", fresh(folder))
    with open(os.path.join(ROOT, folder, "optimize.json")) as f:
        opt = json.load(f)
    if opt["results"][0]["status"] != "converged":
        raise SystemExit(f"design_study: {what} did not converge ({opt['results'][0]['message']})")
    return opt


def read_front(folder):
    with open(os.path.join(ROOT, folder, "tradeoff.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    axis = list(rows[0].keys())[1]
    return axis, [r for r in rows if r["status"] == "converged"], len(rows)


def at(front, axis, x):
    """The front's point at axis value x (a point of the axis)."""
    for r in front:
        if math.isclose(float(r[axis]), x, rel_tol=1e-9):
            return r
    raise SystemExit(f"design_study: no converged front point at {axis} = {x}")


def sensitivity(result, name):
    return next(s for s in result["sensitivities"] if s["parameter"] == name)


def write_reliability_problem(path):
    """problems/snow_designer.yaml designed for a reliability instead of a safety factor: SF 1 and the
    optimize.reliability block RELIABILITY (the study's scatter), written to `path` (relative to the repository)."""
    with open(os.path.join(ROOT, PROBLEM)) as f:
        text = f.read()
    body = text[text.index("\nname: ") + 1:]  # the file without its header comment
    here = os.path.dirname(os.path.join(ROOT, path))
    snow = os.path.relpath(os.path.join(ROOT, "problems", "substrates", "snow.yaml"), here)
    for pattern, repl in ((r"^name: .*$", "name: snow_designer_reliability"),
                          (r"^description: .*$", 'description: "snow_designer with P(U <= 1) >= '
                           f'{LEVEL:g} over the scatter of the design study in place of SF 1.2"'),
                          (r"^substrates: \[snow\]$", f"substrates: [{snow}]"),
                          (r"^  safety_factor: .*$", "  safety_factor: 1")):
        body, n = re.subn(pattern, repl, body, flags=re.M)
        if n != 1:
            raise SystemExit(f"design_study: {PROBLEM} has no line matching {pattern!r} to rewrite")
    sections = re.findall(r"^(\w+):", body, flags=re.M)
    if sections[-1] != "optimize" or "  reliability:" in body:
        raise SystemExit(f"design_study: {PROBLEM} must end with its optimize: section, without a reliability block")
    with open(os.path.join(ROOT, path), "w") as f:
        f.write(f"# Written by scripts/design_study.py from {PROBLEM} (do not edit): the same rover designed for\n"
                f"# P(U <= 1) >= {LEVEL:g} on the scatter of the design study (docs/design-study.md, 4.), SF 1,\n"
                "# the substrate file named by its path from here.\n"
                + body.rstrip("\n") + "\n" + RELIABILITY)


def reliability_plot(curve, rcurve, rel, m_star, out):
    fig, ax = plt.subplots(figsize=(7.5, 4.6))
    for points, colour, style, label in ((curve, "C0", "-", f"the SF {rel['sf']:g} optimum design"),
                                         (rcurve, "C1", (0, (4, 3)), f"the {rel['level']:.0%}-reliability optimum design")):
        ax.plot([float(p["payload_kg"]) for p in points], [float(p["probability_of_failure"]) for p in points],
                color=colour, ls=style, lw=1.8, label=f"P(snow fails): {label}")
    ax.axvline(m_star, color="C0", ls="--", lw=1.2,
               label=f"the SF {rel['sf']:g} optimum's payload m* = {m_star:.2f} kg: P_f = {rel['pf_at_m_star']:.3f}")
    ax.axvline(rel["reliable"], color="C0", ls=":", lw=1.5,
               label=f"SF {rel['sf']:g} design: {rel['level']:.0%} reliable below {rel['reliable']:.2f} kg")
    ax.axvline(rel["nominal"], color="0.4", ls="-.", lw=1.0,
               label=f"SF {rel['sf']:g} design's nominal maximum payload (SF 1, nominal snow) {rel['nominal']:.2f} kg")
    ax.axvline(rel["design_payload"], color="C1", ls="--", lw=1.2,
               label=f"the reliability optimum's payload {rel['design_payload']:.2f} kg: P_f = {rel['design_pf']:.3f}")
    ax.axhline(1 - rel["level"], color="C2", lw=0.6, alpha=0.6)
    ax.set_xlabel("payload [kg]")
    ax.set_ylabel("probability of failure")
    ax.set_xlim(0, max(m_star, rel["nominal"]) * 1.6)
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=1)
    ax.set_title(f"snow_designer optimum designs on scattered snow ({rel['samples']:.0f} samples, seed 2026)",
                 fontsize=10)
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)


def reliable_answer(rr, rd, d, check, band, rel, m_star, sf):
    """The paragraph on the reliability-based design, chosen from what its results say."""
    m_r = rr["max_payload_kg"]
    cost = m_star - m_r
    fresh, se, target = check["fresh_reliability"], check["fresh_standard_error"], check["target"]
    text = (f"**What does a {target:.0%}-reliable design carry?** Designed for P(U ≤ 1) ≥ {target:g} on the same "
            f"scatter ({check['samples']} {check['sampling']} draws fixed in the problem, SF 1), the optimum carries "
            f"{m_r:.2f} kg at D = {rd['ballast_diameter_m'] * 1e3:.1f} mm, h = {rd['blade_height_m'] * 1e3:.1f} mm, "
            f"φ = {rd['pitch_angle_deg']:.2f}°, ")
    text += (f"{cost:.2f} kg ({cost / m_star:.0%}) less than the SF {sf:g} optimum's m* = {m_star:.2f} kg. "
             if cost > 0 else f"{-cost:.2f} kg more than the SF {sf:g} optimum's m* = {m_star:.2f} kg. ")
    # The equivalent safety factor: the margin the chance row asks of the nominal snow.
    text += (f"At nominal snow it uses U = {check['nominal_utilization']:.3f} of the soil's strength: the safety "
             f"factor that asks the same margin of the nominal snow is 1/U = {1 / check['nominal_utilization']:.2f}, "
             f"not {sf:g}. ")
    # Redesign or derate: the batch's 95 % payload of both geometries, on the same 4000 draws.
    change = max(abs(rd[k] / d[k] - 1) for k in ("ballast_diameter_m", "blade_height_m", "pitch_angle_deg"))
    gain = rel["design_reliable"] - rel["reliable"]
    if abs(gain) <= 0.01 * rel["reliable"]:
        text += (f"D, h and φ differ from the SF {sf:g} optimum's by at most {change:.0%}, and on the batch's "
                 f"{rel['samples']:.0f} draws both designs hold {rel['level']:.0%} at the same payload "
                 f"({rel['design_reliable']:.2f} and {rel['reliable']:.2f} kg): here designing for the reliability "
                 f"and carrying less on the SF {sf:g} design come to "
                 + ("the same rover. " if change < 0.05 else "the same payload on different drives. "))
    else:
        text += (f"On the batch's {rel['samples']:.0f} draws the new geometry holds {rel['level']:.0%} at "
                 f"{rel['design_reliable']:.2f} kg, the SF {sf:g} design at {rel['reliable']:.2f} kg: redesigning "
                 f"{'gains' if gain > 0 else 'loses'} {abs(gain):.2f} kg over carrying less on the SF {sf:g} "
                 "design. ")
    text += (f"A fresh Monte Carlo of {check['fresh_samples']} draws at the optimum finds it holding with "
             f"{fresh:.4f} ± {se:.4f} against the target {target:g} ({fresh - target:+.4f}, "
             + ("within" if check["within_sampling_error"] else "outside")
             + f" the band {band:.4f} that the fixed sample's own scatter allows); the batch gives it "
             f"P(failure) = {rel['design_pf']:.3f} at {m_r:.2f} kg. ")
    if (fresh > target) == (m_r < rel["design_reliable"]):
        text += (f"Both say the same of the {check['samples']}-draw sample: it is "
                 f"{'conservative' if fresh > target else 'optimistic'} by about {abs(m_r - rel['design_reliable']):.2f} "
                 "kg of payload" + (", within its sampling error." if check["within_sampling_error"] else
                                   ", more than its sampling error allows."))
    else:
        text += ("The fresh check and the batch disagree on the side the fixed sample errs on: neither difference "
                 "is resolved beyond the sampling errors.")
    return text


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join("results", "design_study"))
    ap.add_argument("--no-doc", action="store_true", help="do not rewrite the generated block of docs/design-study.md")
    args = ap.parse_args()
    out = args.out
    os.makedirs(os.path.join(ROOT, out), exist_ok=True)

    # 1. The optimum, and what binds there.
    opt = optimum(PROBLEM, os.path.join(out, "optimize"), "the optimum")
    r = opt["results"][0]
    plot_optimum.plot(os.path.join(ROOT, out, "optimize", "optimize.json"), os.path.join(ROOT, PROBLEM),
                      out=os.path.join(ROOT, out, "optimum.png"))
    d = r["design"]
    design = {"drive.ballast_diameter": d["ballast_diameter_m"], "drive.blade_height": d["blade_height_m"],
              "drive.pitch_angle": math.radians(d["pitch_angle_deg"])}
    p = screwprop.load(os.path.join(ROOT, PROBLEM))
    rows = screwprop.constraints(p, design, r["max_payload_kg"], substrates="snow")
    m_star, sf = r["max_payload_kg"], opt["safety_factor"]
    torque = next(c for c in rows if c["name"] == "motor_torque_max")
    active = [a["name"] for a in r["active_constraints"] if a["kind"] != "equality"]

    # 2. The trade-off fronts.
    fronts = {}
    for name, axis, title in (
            ("tradeoff_torque", TORQUE_AXIS, "snow_designer: payload against the motor's torque limit"),
            ("tradeoff_envelope", ENVELOPE_AXIS, "snow_designer: payload against the envelope D + 2h")):
        folder = os.path.join(out, name)
        run(BIN, "tradeoff", PROBLEM, "--vary", axis, "--out", fresh(folder))
        plot_tradeoff.plot_dir(os.path.join(ROOT, folder), title_text=title)
        fronts[name] = read_front(folder)
    t_axis, t_front, _ = fronts["tradeoff_torque"]
    m_at = {x: float(at(t_front, t_axis, x)["max_payload_kg"]) for x in (2.0, 2.5, 3.0, 4.0)}
    t_slope = (m_at[2.5] - m_at[2.0]) / 0.5  # kg per N m where the motor binds
    e_axis, e_front, _ = fronts["tradeoff_envelope"]
    # The first envelope at which the motor, not the envelope, sets the payload.
    e_motor = [r_ for r_ in e_front if "motor_torque_max" in r_["binding"].split("+")]
    e_kink = float(e_motor[0][e_axis]) * 1e3 if e_motor else float("nan")
    e_lo, e_hi = e_front[0], e_front[-1]

    # 4. (run first: 3.'s batch checks its design too) The reliability-based design on the same scatter.
    rproblem = os.path.join(out, "snow_designer_reliability.yaml")
    write_reliability_problem(rproblem)
    rr = optimum(rproblem, os.path.join(out, "optimize_reliability"), "the reliability-based optimum")["results"][0]
    rd, rcheck = rr["design"], rr["reliability"]["snow"]
    r_active = [a["name"] for a in rr["active_constraints"] if a["kind"] != "equality"]
    # The band the fresh check is judged in: the fixed sample's and the fresh sample's binomial errors.
    r_band = 3 * math.hypot(rcheck["sample_standard_error"], rcheck["fresh_standard_error"])

    # 3. Is the optimum reliable? The optimum design on scattered snow, as a batch uncertainty study; and the
    # reliability-based design (4.) on the same draws, a second route to its reliability.
    manifest = os.path.join(out, "reliability.batch.yaml")
    problem_from_manifest = os.path.relpath(os.path.join(ROOT, PROBLEM), os.path.dirname(os.path.join(ROOT, manifest)))
    with open(os.path.join(ROOT, manifest), "w") as f:
        f.write("# Written by scripts/design_study.py: the snow_designer optimum (optimize/optimize.json) and the\n"
                "# reliability-based optimum (optimize_reliability/optimize.json) on scattered snow, the scatter of\n"
                "# problems/maarco.batch.yaml's reliability study.\n"
                "name: snow_designer_reliability\nstudies:\n  - name: reliability\n    kind: uncertainty\n"
                f"    problems: [{problem_from_manifest}]\n"
                "    parameters:\n"
                f"      drive.ballast_diameter: [{d['ballast_diameter_m']!r} m]\n"
                f"      drive.blade_height: [{d['blade_height_m']!r} m]\n"
                f"      drive.pitch_angle: [{d['pitch_angle_deg']!r} deg]\n" + UNCERTAINTY
                + "  - name: reliable_design\n    kind: uncertainty\n"
                f"    problems: [{problem_from_manifest}]\n"
                "    parameters:\n"
                f"      drive.ballast_diameter: [{rd['ballast_diameter_m']!r} m]\n"
                f"      drive.blade_height: [{rd['blade_height_m']!r} m]\n"
                f"      drive.pitch_angle: [{rd['pitch_angle_deg']!r} deg]\n" + UNCERTAINTY)
    batch = fresh(os.path.join(out, "batch"))
    run(BIN, "batch", manifest, "-j", "2", "--quiet", "--out", batch)
    with open(os.path.join(ROOT, batch, "results.csv"), newline="") as f:
        cases = {c["study"]: c for c in csv.DictReader(f) if c["kind"] == "uncertainty"}
    curves = {}
    for name, c in cases.items():
        if c["status"] != "ok":
            raise SystemExit(f"design_study: the uncertainty case {name} failed: {c['error']}")
        with open(os.path.join(ROOT, batch, c["csv"]), newline="") as f:
            curves[name] = list(csv.DictReader(f))

    def pf_at(name, m):
        """The study's probability of failure at payload m, interpolated on its curve."""
        return float(np.interp(m, [float(c["payload_kg"]) for c in curves[name]],
                               [float(c["probability_of_failure"]) for c in curves[name]]))

    case, curve = cases["reliability"], curves["reliability"]
    rel = {"level": float(case["reliability"]), "reliable": float(case["reliable_payload_kg"]),
           "nominal": float(case["nominal_payload_kg"]), "samples": float(case["samples"]),
           "pf_nominal": float(case["probability_of_failure_at_nominal"]), "sf": sf,
           "pf_at_m_star": pf_at("reliability", m_star),
           "design_payload": rr["max_payload_kg"], "design_pf": pf_at("reliable_design", rr["max_payload_kg"]),
           "design_reliable": float(cases["reliable_design"]["reliable_payload_kg"])}
    reliability_plot(curve, curves["reliable_design"], rel, m_star, os.path.join(ROOT, out, "reliability.png"))

    # The answers, every number from the runs above.
    s_torque = sensitivity(r, "optimize.motor_torque_max")
    s_env = sensitivity(r, "optimize.envelope_max")
    s_sf = sensitivity(r, "optimize.safety_factor")
    s_c = sensitivity(r, "snow.cohesion")
    # The page's block carries no build stamp (it would change the page at every revision); summary.md does.
    lines = [
        f"*Generated by `scripts/design_study.py` from `{PROBLEM}`; every figure and number below is in `{out}/`.*",
        "",
        "| quantity | value | from |",
        "|---|---|---|",
        f"| optimum payload m* (SF {sf:g}, snow) | {m_star:.2f} kg | `optimize/optimize.json` |",
        f"| optimum design D, h, φ | {d['ballast_diameter_m'] * 1e3:.1f} mm, {d['blade_height_m'] * 1e3:.1f} mm, "
        f"{d['pitch_angle_deg']:.2f}° (drive mass {d['drive_mass_kg']:.2f} kg) | `optimize/optimize.json` |",
        f"| active at the optimum | {', '.join(active)} | `optimize/optimize.json` |",
    ]
    for c in rows:
        unit = "" if c["unit"] == "-" else " " + c["unit"]
        lines.append(f"| {c['name']} at the optimum | {c['value']:.4g}{unit} of {c['limit']:.4g}{unit} "
                     f"({'active' if c['name'] in active else 'slack'}) | `screwprop.constraints` |")
    lines += [
        f"| d m*/d motor_torque_max at {s_torque['value']:g} N m | {s_torque['derivative_kg_per_unit']:.3g} kg per N m "
        f"| `optimize/optimize.json` sensitivities |",
        f"| d m*/d envelope_max at {s_env['value']:g} mm | {s_env['derivative_kg_per_unit']:.3g} kg per mm "
        f"| `optimize/optimize.json` sensitivities |",
        f"| d m*/d SF at {s_sf['value']:g} | {s_sf['derivative_kg_per_unit']:.3g} kg per unit of SF "
        f"| `optimize/optimize.json` sensitivities |",
        f"| d m*/d snow cohesion at {s_c['value']:g} Pa | {s_c['derivative_kg_per_unit'] * 100:.3g} kg per 100 Pa "
        f"| `optimize/optimize.json` sensitivities |",
        f"| m* with a 2, 2.5, 3, 4 N m motor | {m_at[2.0]:.2f}, {m_at[2.5]:.2f}, {m_at[3.0]:.2f}, {m_at[4.0]:.2f} kg "
        f"| `tradeoff_torque/tradeoff.csv` |",
        f"| torque the optimum needs | {torque['value']:.3f} N m | `screwprop.constraints` |",
        f"| m* over the envelope {float(e_lo[e_axis]) * 1e3:g} to {float(e_hi[e_axis]) * 1e3:g} mm | "
        f"{float(e_lo['max_payload_kg']):.2f} to {float(e_hi['max_payload_kg']):.2f} kg; the motor binds from "
        f"{e_kink:g} mm | `tradeoff_envelope/tradeoff.csv` |",
        f"| nominal maximum payload of the optimum design (SF 1, nominal snow) | {rel['nominal']:.2f} kg "
        f"| `batch/results.csv` |",
        f"| probability of soil failure at m* = {m_star:.2f} kg | {rel['pf_at_m_star']:.3f} "
        f"| `batch/uncertainty/*.csv`, interpolated |",
        f"| payload {rel['level']:.0%} reliable on scattered snow | {rel['reliable']:.2f} kg "
        f"| `batch/results.csv` |",
        f"| probability of failure at the nominal maximum | {rel['pf_nominal']:.3f} | `batch/results.csv` |",
        f"| {rel['level']:.0%}-reliability optimum payload (SF 1, {rcheck['samples']} {rcheck['sampling']} draws) "
        f"| {rr['max_payload_kg']:.2f} kg | `optimize_reliability/optimize.json` |",
        f"| its design D, h, φ | {rd['ballast_diameter_m'] * 1e3:.1f} mm, {rd['blade_height_m'] * 1e3:.1f} mm, "
        f"{rd['pitch_angle_deg']:.2f}° (drive mass {rd['drive_mass_kg']:.2f} kg) | `optimize_reliability/optimize.json` |",
        f"| active at the reliability optimum | {', '.join(r_active)} | `optimize_reliability/optimize.json` |",
        f"| nominal U there (SF 1) | {rcheck['nominal_utilization']:.3f} | `optimize_reliability/optimize.json` |",
        f"| share of the fixed sample that holds | {rcheck['sample_reliability']:.3f} ± "
        f"{rcheck['sample_standard_error']:.3f} | `optimize_reliability/optimize.json` reliability |",
        f"| fresh Monte Carlo reliability ({rcheck['fresh_samples']} draws) | {rcheck['fresh_reliability']:.4f} ± "
        f"{rcheck['fresh_standard_error']:.4f} (target {rcheck['target']:g}) | `optimize_reliability/optimize.json` "
        "reliability |",
        f"| fresh − target, and the band 3 √(se_N² + se_fresh²) | {rcheck['fresh_reliability'] - rcheck['target']:+.4f}, "
        f"{r_band:.4f} ({'within' if rcheck['within_sampling_error'] else 'outside'}) "
        "| `optimize_reliability/optimize.json` reliability |",
        f"| batch P(failure) of the reliability optimum at {rr['max_payload_kg']:.2f} kg | {rel['design_pf']:.3f} "
        f"({rel['samples']:.0f} draws) | `batch/uncertainty/*.csv`, interpolated |",
        f"| payload {rel['level']:.0%} reliable on the reliability optimum, by the batch | "
        f"{rel['design_reliable']:.2f} kg | `batch/results.csv` |",
        "",
    ]
    table = "\n".join(lines)
    answers = [
        f"**What does 1 N m more motor buy?** Nothing at {torque['limit']:g} N m: the optimum needs "
        f"{torque['value']:.2f} N m of the {torque['limit']:g} N m, the torque limit is slack and d m*/d τ_max = "
        f"{s_torque['derivative_kg_per_unit']:g} kg per N m. A 4 N m motor carries {m_at[4.0]:.2f} kg, as the "
        f"{torque['limit']:g} N m one does ({m_at[3.0]:.2f} kg). Below {torque['value']:.2f} N m the motor binds "
        f"and the front falls, by about {t_slope:.2f} kg per N m between 2 and 2.5 N m ({m_at[2.0]:.2f} kg at 2 N m): "
        f"the {torque['limit']:g} N m motor has a margin of {torque['limit'] - torque['value']:.2f} N m, and a motor "
        f"of {torque['value']:.2f} N m would do as well."
        if "motor_torque_max" not in active else
        f"**What does 1 N m more motor buy?** d m*/d τ_max = {s_torque['derivative_kg_per_unit']:.3g} kg per N m at "
        f"{torque['limit']:g} N m; from the front, {m_at[4.0] - m_at[3.0]:.2f} kg for the step from 3 to 4 N m.",
        f"**What sets the payload instead, and what does envelope buy?** The active set: {', '.join(active)}. Each "
        f"mm of envelope is worth {s_env['derivative_kg_per_unit']:.3g} kg at {s_env['value']:g} mm, but only "
        f"until the motor binds, at {e_kink:g} mm on the front (points 5 mm apart): from there the "
        f"{torque['limit']:g} N m motor binds and the payload stays at "
        f"{float(e_hi['max_payload_kg']):.2f} kg (front from {float(e_lo[e_axis]) * 1e3:g} to "
        f"{float(e_hi[e_axis]) * 1e3:g} mm). The safety factor costs {-s_sf['derivative_kg_per_unit']:.3g} kg per "
        f"unit of SF, and 100 Pa more snow cohesion would give {s_c['derivative_kg_per_unit'] * 100:.3g} kg.",
        f"**Is the SF {sf:g} optimum reliable?** On snow scattered as in the batch study ({rel['samples']:.0f} "
        f"samples), the soil under the optimum design fails at m* = {m_star:.2f} kg with probability "
        f"{rel['pf_at_m_star']:.3f}; {rel['level']:.0%} reliability allows {rel['reliable']:.2f} kg "
        f"({'more' if rel['reliable'] >= m_star else 'less'} than m*). "
        + (f"SF {sf:g} covers this scatter." if rel["reliable"] >= m_star else
           f"SF {sf:g} does not cover this scatter: for {rel['level']:.0%} reliability carry at most "
           f"{rel['reliable']:.2f} kg, or raise the safety factor."),
        reliable_answer(rr, rd, d, rcheck, r_band, rel, m_star, sf),
    ]
    stamp = f"screwprop {opt['screwprop_version']}, revision {opt['git_revision']}"
    summary = (f"# snow_designer: the numbers of docs/design-study.md\n\n({stamp})\n\n" + table + "\n"
               + "\n\n".join(answers) + "\n")
    with open(os.path.join(ROOT, out, "summary.md"), "w") as f:
        f.write(summary)
    print(f"design_study: wrote {out}/summary.md")
    if not args.no_doc:
        path = os.path.join(ROOT, DOC)
        with open(path) as f:
            doc = f.read()
        block = f"{BEGIN}\n{table}\n" + "\n\n".join(answers) + f"\n{END}"
        new, n = re.subn(re.escape(BEGIN) + ".*?" + re.escape(END), lambda _: block, doc, flags=re.S)
        if n != 1:
            raise SystemExit(f"design_study: {DOC} has no generated block ({BEGIN} ... {END})")
        with open(path, "w") as f:
            f.write(new)
        print(f"design_study: updated the generated block of {DOC}")


if __name__ == "__main__":
    main()
