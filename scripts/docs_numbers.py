#!/usr/bin/python3
"""The figures of the docs that describe results, read from results/, never typed.

usage: /usr/bin/python3 scripts/docs_numbers.py --write    # rewrite the figures and blocks from results/
       /usr/bin/python3 scripts/docs_numbers.py --check    # exit 1 when one differs (a test)

Two kinds of generated text (docs/testing-docs.md):
  a block    `<!-- docs_numbers: NAME: begin -->` ... `<!-- docs_numbers: NAME: end -->` (BLOCKS below);
  a figure   `<!-- fig NAME -->VALUE<!-- /fig -->` inside a sentence, VALUE rendered by FIGURES[NAME].
Every figure is rendered from a results/ file that a study script writes (the paper study, the validation
study, the traction curve of the main job); after a study changes, `--write` brings the docs along.
"""
import csv
import json
import math
import os
import re
import sys

from generated_blocks import ROOT, arguments, update

sys.path.insert(0, os.path.join(ROOT, "tests", "reference"))
sys.path.insert(0, os.path.join(ROOT, "benchmarks", "peers"))
import peer_model  # noqa: E402  (reads a problem file with its units)
import spec_reference as ref  # noqa: E402  (docs/model.md §2-4 in NumPy, independent of the C++)

PAPER_DEFAULT = os.path.join(ROOT, "results", "paper", "fixed_angle-ballast-distributed-paper")
FIGURE = re.compile(r"<!-- fig ([\w.-]+) -->(.*?)<!-- /fig -->", re.S)


def read_json(*path):
    with open(os.path.join(ROOT, "results", *path)) as f:
        return json.load(f)


def what_binds():
    """Per substrate of the paper's map (default options): on which edge of the blade-force window
    (docs/model.md §4) the steady blade force N sits at the maximum payload of results/paper/.

    At m* the element is at its margin; at fixed drive load W, d(margin)/dN > 0 means more blade force would
    fail it (the upper edge N_hi: the blade faces' thrust binds), < 0 that the weight's stresses under the
    ballast bind and more blade force would help (the lower edge N_lo). The margin is recomputed with the
    independent NumPy reference at the CSV's D, h and m*; the slope by a central difference in N.
    """
    p = peer_model.Problem(os.path.join(ROOT, "problems", "paper_maarco.yaml"))
    d, o = p.design, p.options
    rows, lower_points = [], []
    totals = [0, 0, 0, 0]
    for name, s in p.substrates.items():
        with open(os.path.join(PAPER_DEFAULT, f"{name}.csv")) as f:
            grid = list(csv.DictReader(f))
        blade = weight = other = 0
        for g in grid:
            if g["status"] != "ok":
                other += 1
                continue
            D, h, m = float(g["drive.ballast_diameter_m"]), float(g["drive.blade_height_m"]), float(g["max_payload_kg"])
            geo = ref.geometry(D, h, d["drive.pitch_angle"], d["drive.length"], d["drive.sinkage"],
                               o["pitch_mode"], o["sinkage_reference"], o["load_sharing"])
            W = (m + 2 * d["drive.mass"]) * ref.G / 2
            mu1, phi = d["contact.mu_drive"], geo["phi"]
            N = mu1 * W * math.sin(phi) / (math.cos(phi) - mu1 * math.sin(phi))  # eq 51

            def margin(n):
                S, _, _ = ref.stress(geo, W, n, mu1, d["contact.mu_substrate"], s["substrate.density"])
                _, tau, _, strength, _ = ref.failure(S, s["substrate.cohesion"], s["substrate.friction_angle"],
                                                     o["failure_criterion"])
                return tau - strength

            slope = (margin(N * (1 + 1e-6)) - margin(N * (1 - 1e-6))) / (2e-6 * N)
            if slope > 0:
                blade += 1
            else:
                weight += 1
                lower_points.append((name, g["x_factor"], g["y_factor"]))
        rows.append(f"| {name} | {len(grid)} | {blade} | {weight} | {other} |")
        for i, v in enumerate([len(grid), blade, weight, other]):
            totals[i] += v
    rows.append(f"| all | {totals[0]} | {totals[1]} | {totals[2]} | {totals[3]} |")
    points = sorted({(x, y) for _, x, y in lower_points}, key=lambda t: (float(t[1]), float(t[0])))
    where = "; ".join(f"({x} D, {y} h)" for x, y in points)
    return ("| substrate | designs | blade faces bind (N on the upper edge N_hi) | weight under the ballast binds "
            "(N on the lower edge N_lo) | not `ok` |\n|---|---|---|---|---|\n" + "\n".join(rows) +
            f"\n\nThe weight binds only at these grid points (factors of the baseline D and h), on one substrate or more: "
            f"{where}: small ballasts under tall blades.")


def clayey_sinkage():
    """The Bekker sinkage of the paper's rover (10 kg payload, two 2.25 kg drives) on clayey soil, from the
    validation study's sinkage-against-mass curve (results/validation/data.json, interpolated in log mass)."""
    data = read_json("validation", "data.json")
    masses, z = data["masses_kg"], data["a"]["z"]["clayey_soil"]
    p = peer_model.Problem(os.path.join(ROOT, "problems", "paper_maarco.yaml")).design
    m = p["rover.payload"] + 2 * p["drive.mass"]
    i = next(k for k in range(1, len(masses)) if masses[k] >= m)
    t = (math.log(m) - math.log(masses[i - 1])) / (math.log(masses[i]) - math.log(masses[i - 1]))
    return f"{1e3 * (z[i - 1] + t * (z[i] - z[i - 1])):.1f} mm"


def traction_result(substrate):
    return next(r for r in read_json("traction", "traction.json")["results"] if r["substrate"] == substrate)


def optimum_angle(substrate):
    """The helix angle of maarco_design's per-substrate optimum (results/optimize/, the main job's)."""
    r = next(r for r in read_json("optimize", "maarco_design", "optimize.json")["results"] if r["substrate"] == substrate)
    return f"{r['design']['pitch_angle_deg']:.1f}°"


def torque_kink():
    """Where the motor stops binding on the snow front of results/tradeoff/motor_torque/tradeoff.csv: the last
    torque limit at which `motor_torque_max` binds and the first at which it does not."""
    with open(os.path.join(ROOT, "results", "tradeoff", "motor_torque", "tradeoff.csv")) as f:
        rows = [r for r in csv.DictReader(f) if r["front"] == "snow" and r["status"] == "converged"]
    axis = "optimize.motor_torque_max_nm"
    bound = [float(r[axis]) for r in rows if "motor_torque_max" in r["binding"].split("+")]
    free = [float(r[axis]) for r in rows if "motor_torque_max" not in r["binding"].split("+") and float(r[axis]) > max(bound)]
    return f"{max(bound):g} and {min(free):g} N m"


def survey():
    return read_json("solver_survey", "survey.json")


def survey_median(solver, single_start=None):
    """Median CPU per optimisation of a solver in the solver survey (results/solver_survey/survey.json), over
    the file's-start cases (single_start), the multi-starts (False) or all (None)."""
    v = sorted(r["cpu_s_per_optimisation"] for r in survey()["records"] if r["solver"] == solver and
               r["seconds"] is not None and (single_start is None or (r["starts"] == 1) == single_start))
    return v[len(v) // 2]


def survey_agreement():
    """The largest relative difference of the converged SLSQP and Ipopt payloads over the survey's cases."""
    found = {}
    for r in survey()["records"]:
        if r["status"] == "converged" and r["solver"] in ("slsqp", "ipopt"):
            found.setdefault((r["problem"], r["case"], r["starts"], r["seed"]), {})[r["solver"]] = r["payload_kg"]
    worst = max(abs(v['ipopt'] - v['slsqp']) / abs(v['slsqp']) for v in found.values() if len(v) == 2)
    return re.sub(r"e([+-])0*(\d)", lambda m: "e" + m.group(1).replace("+", "") + m.group(2), f"{worst:.1e}")


def survey_all_cases():
    """The survey's case count, for the sentence that says SLSQP and Ipopt succeed in all of them: it fails
    when either does not."""
    s = survey()["summary"]
    for solver in ("slsqp", "ipopt"):
        if s[solver]["successes"] != s[solver]["cases"]:
            sys.exit(f"docs_numbers: {solver} succeeds in {s[solver]['successes']} of {s[solver]['cases']} survey "
                     "cases: docs/optimize.md says all")
    return str(s["slsqp"]["cases"])


def binding_text(r):
    """The active inequality limits of an optimum, in docs/optimize.md's words (equalities left out)."""
    words = []
    for a in r["active_constraints"]:
        name = a["name"]
        if a["kind"] == "equality":  # eq 50-51 and the tier's balances hold at every point
            continue
        if name.startswith("substrate."):
            soil = name.split(".", 1)[1]
            words.append("element" if r.get("substrate") == soil else f"{soil.replace('_', ' ')}'s element")
        elif name == "envelope_max":
            words.append("envelope")
        elif name == "drive.pitch_angle (lower bound)":
            words.append(f"φ at {r['design']['pitch_angle_deg']:.3g}°")
        elif name == "drive.blade_height (lower bound)":
            words.append(f"h at {1e3 * r['design']['blade_height_m']:.3g} mm")
        else:
            words.append(name)
    return ", ".join(words)


def tier_optima():
    """docs/optimize.md's table of maarco_terramechanics' optima, from results/optimize/maarco_terramechanics/."""
    rows = []
    for name in ("optimize.json", "optimize_all_terrain.json"):
        for r in read_json("optimize", "maarco_terramechanics", name)["results"]:
            rows.append(f"| {r.get('substrate', 'all_terrain')} | {r['max_payload_kg']:.3f} | {binding_text(r)} |")
    return "| run | max payload [kg] | binding |\n|---|---|---|\n" + "\n".join(rows)


def survey_agreement_on(problem):
    """The largest relative difference of converged SLSQP and Ipopt payloads on one problem of the survey."""
    found = {}
    for r in survey()["records"]:
        if r["problem"] == problem and r["status"] == "converged" and r["solver"] in ("slsqp", "ipopt"):
            found.setdefault((r["case"], r["starts"], r["seed"]), {})[r["solver"]] = r["payload_kg"]
    worst = max(abs(v["ipopt"] - v["slsqp"]) / abs(v["slsqp"]) for v in found.values() if len(v) == 2)
    return re.sub(r"e([+-])0*(\d)", lambda m: "e" + m.group(1).replace("+", "") + m.group(2), f"{worst:.1e}")


YAW_OPTIMA = ["dry_sand", "sandy_loam", "clayey_soil", "snow"]


def yaw_mode(substrate):
    """docs/replay.md "Yaw stability": the stiff-speed-control growth rate of the yaw mode at a verification
    optimum, lambda = m V a / (m a^2 + I_z (1 + mu1 cot phi) / (1 - mu1 tan phi)), a = w cot phi, from the
    optimum of results/optimize/maarco_design/ and the rover and contact of the problem and the replay file."""
    import yaml
    with open(os.path.join(ROOT, "problems", "maarco_design.yaml")) as f:
        doc = yaml.safe_load(f)
    with open(os.path.join(ROOT, "problems", "replays", f"verify_{substrate}_optimum.yaml")) as f:
        replay = yaml.safe_load(f)
    r = next(x for x in read_json("optimize", "maarco_design", "optimize.json")["results"] if x["substrate"] == substrate)
    phi = math.radians(r["design"]["pitch_angle_deg"])
    w, iz = peer_model.quantity(doc["rover"]["half_track"]), peer_model.quantity(doc["rover"]["yaw_inertia"])
    mu1 = peer_model.quantity(doc["contact"]["mu_drive"])
    v = peer_model.quantity(replay["motors"]["both"]["speed"])
    m = r["max_payload_kg"] + 2 * r["design"]["drive_mass_kg"]
    a = w / math.tan(phi)
    lam = m * v * a / (m * a * a + iz * (1 + mu1 / math.tan(phi)) / (1 - mu1 * math.tan(phi)))
    return {"phi_deg": math.degrees(phi), "a": a, "lambda": lam, "m": m, "v": v, "iz": iz, "mu1": mu1}


def short_exponent(x):
    """x as 1.5e3 (two figures, no '+' or leading zeros in the exponent)."""
    return re.sub(r"e([+-])0*(\d)", lambda m: "e" + m.group(1).replace("+", "") + m.group(2), f"{x:.1e}")


def yaw_table():
    rows = []
    for s in YAW_OPTIMA:
        y = yaw_mode(s)
        rows.append(f"| {s.replace('_', ' ')} | {y['phi_deg']:.2f}° | {y['a']:.3f} m | {y['lambda']:.5f} | "
                    f"{short_exponent(math.exp(50 * y['lambda']))} |")
    return ("| optimum | φ | a = w cot φ | λ, stiff speed control [1/s] | × per 50 s |\n|---|---|---|---|---|\n"
            + "\n".join(rows))


def snow_yaw_numbers():
    y = yaw_mode("snow")
    return (f"{y['lambda']:.5f} 1/s on snow: m = {y['m']:.2f} kg, V = {y['v']:g} m/s, I_z = {y['iz']:g} kg m², "
            f"μ1 = {y['mu1']:g}")


def displaced_water():
    """docs/optimize.md: the water the paper's ballasts displace, 2 rho_w pi R_b^2 L (the flotation limit)."""
    import yaml
    paper = peer_model.Problem(os.path.join(ROOT, "problems", "paper_maarco.yaml")).design
    with open(os.path.join(ROOT, "problems", "maarco_design.yaml")) as f:
        rho = peer_model.quantity(yaml.safe_load(f)["optimize"]["water_density"])
    d = paper["drive.ballast_diameter"]
    return f"{2 * rho * math.pi * (d / 2) ** 2 * paper['drive.length']:.2f} kg of water at D = {1e3 * d:g} mm"


def paper_shell_mass():
    """docs/optimize.md: one drive's mass by maarco_design's shell model at the paper's geometry: the fittings
    plus the material of a ballast shell (side and two end caps) and a blade of L/P helicoid turns, against
    the paper's fixed drive mass."""
    import yaml
    paper = peer_model.Problem(os.path.join(ROOT, "problems", "paper_maarco.yaml"))
    d, o = paper.design, paper.options
    with open(os.path.join(ROOT, "problems", "maarco_design.yaml")) as f:
        drive = {k: peer_model.quantity(v) for k, v in yaml.safe_load(f)["drive"].items() if k != "mass_model"}
    geo = ref.geometry(d["drive.ballast_diameter"], d["drive.blade_height"], d["drive.pitch_angle"], d["drive.length"],
                       d["drive.sinkage"], o["pitch_mode"], o["sinkage_reference"], o["load_sharing"])
    rb, r, pitch, length = geo["Rb"], geo["r"], geo["P"], d["drive.length"]
    c = pitch / (2 * math.pi)
    turn = math.pi * sum(sign * (x * math.hypot(x, c) + c * c * math.log(x + math.hypot(x, c))) for sign, x in ((1, r), (-1, rb)))
    shell = (2 * math.pi * rb * length + 2 * math.pi * rb * rb) * drive["shell_thickness"]
    blade = length / pitch * turn * drive["blade_thickness"]
    mass = drive["fittings_mass"] + drive["material_density"] * (shell + blade)
    return f"{mass:.2f} kg against the paper's fixed {d['drive.mass']:g} kg"


def reliability_optima():
    """docs/optimize.md "Reliability-based design": the 95 % optima of problems/maarco_design_reliability.yaml
    beside maarco_design's SF 1.2 optima (results/optimize/), and what the reliable design changed."""
    reliable = read_json("optimize", "maarco_design_reliability", "optimize.json")["results"]
    sf = {r["substrate"]: r for r in read_json("optimize", "maarco_design", "optimize.json")["results"]}
    rows, moves = [], []
    for r in reliable:
        name, d = r["substrate"], r["design"]
        x = r["reliability"][name]
        base = sf[name]
        rows.append(f"| {name} | {r['max_payload_kg']:.2f} ({base['max_payload_kg']:.2f}) | {1e3 * d['ballast_diameter_m']:.1f} | "
                    f"{1e3 * d['blade_height_m']:.2f} | {d['pitch_angle_deg']:.2f} | {x['nominal_utilization']:.3f} | "
                    f"{x['sample_reliability']:.3f} ± {x['sample_standard_error']:.3f} | "
                    f"{x['fresh_reliability']:.4f} ± {x['fresh_standard_error']:.4f} | {'yes' if x['within_sampling_error'] else 'NO'} |")
        cost = base["max_payload_kg"] - r["max_payload_kg"]
        moves.append(f"{name.replace('_', ' ')}: φ {base['design']['pitch_angle_deg']:.1f}° → {d['pitch_angle_deg']:.1f}°, "
                     f"{cost:.2f} kg ({100 * cost / base['max_payload_kg']:.1f} %) less payload")
    head = ("| substrate | payload [kg] (SF 1.2 optimum) | D [mm] | h [mm] | φ [deg] | nominal U | fixed sample holds | "
            "fresh Monte Carlo | within |\n|---|---|---|---|---|---|---|---|---|\n")
    return head + "\n".join(rows) + "\n\nWhat the chance row changed against the SF 1.2 optimum: " + "; ".join(moves) + "."


def reliability_seed_survey():
    """The table `scripts/reliability_survey.py` printed into results/optimize/maarco_design_reliability/seed_survey.md."""
    with open(os.path.join(ROOT, "results", "optimize", "maarco_design_reliability", "seed_survey.md"), encoding="utf-8") as f:
        return "".join(line for line in f if line.startswith("|")).rstrip("\n")


def sobol_ranges():
    """docs/batch.md: the range over substrates of each property's first-order Sobol index of m* in the
    reliability study of results/batch/results.csv (the uncertainty rows with Sobol columns)."""
    import csv
    with open(os.path.join(ROOT, "results", "batch", "results.csv"), newline="", encoding="utf-8") as f:
        rows = [r for r in csv.DictReader(f) if r.get("sobol.cohesion.first_order")]
    def span(prop):
        v = [100 * float(r[f"sobol.{prop}.first_order"]) for r in rows]
        lo, hi = round(min(v)), round(max(v))
        return "nothing" if hi <= 0 else (f"{lo} %" if lo == hi else f"{lo}–{hi} %")
    return (f"the cohesion (lognormal, cv 0.3) explains {span('cohesion')} of Var(m*) alone, μ1 (uniform ±15 %) "
            f"{span('mu_drive')}, φ_F (sd 2°) {span('friction_angle')}, ρ {span('density')} and μ2 {span('mu_substrate')}")


FIGURES = {
    "batch.sobol_ranges": sobol_ranges,
    "optimize.paper_shell_mass": paper_shell_mass,
    "replay.snow_growth_per_50s": lambda: f"{math.exp(50 * yaw_mode('snow')['lambda']):.0f}",
    "replay.snow_knife_edge": lambda: f"{yaw_mode('snow')['a']:.2f} m on snow",
    "replay.snow_stiff_lambda": snow_yaw_numbers,
    "optimize.paper_displaced_water": displaced_water,
    "optimize.tier_agreement": lambda: survey_agreement_on("problems/maarco_terramechanics.yaml"),
    "optimize.survey_cases": survey_all_cases,
    "optimize.survey_agreement": survey_agreement,
    "optimize.survey_start_medians": lambda: (f"{1e3 * survey_median('slsqp', True):.1f} ms against "
                                              f"{1e3 * survey_median('ipopt', True):.1f} ms"),
    "optimize.survey_start_ratio": lambda: f"1/{survey_median('ipopt', True) / survey_median('slsqp', True):.0f}",
    "optimize.survey_all_ratio": lambda: f"1/{survey_median('ipopt') / survey_median('slsqp'):.0f}",
    "optimize.snow_angle": lambda: optimum_angle("snow"),
    "optimize.sandy_loam_angle": lambda: optimum_angle("sandy_loam"),
    "optimize.torque_kink": torque_kink,
    "model.clayey_sinkage": clayey_sinkage,
    "model.sandy_loam_dp_per_weight": lambda: f"{traction_result('sandy_loam')['drawbar_pull_per_weight_at_reference_slip']:.1f}",
}
BLOCKS = [("docs/model.md", "docs_numbers: what binds", what_binds),
          ("docs/optimize.md", "docs_numbers: tier optima", tier_optima),
          ("docs/optimize.md", "docs_numbers: reliability optima", reliability_optima),
          ("docs/optimize.md", "docs_numbers: reliability seed survey", reliability_seed_survey),
          ("docs/replay.md", "docs_numbers: yaw modes", yaw_table)]
DOCS = ["README.md", "docs/model.md", "docs/optimize.md", "docs/traction.md", "docs/replay.md", "docs/batch.md"]


def figures(write):
    stale = []
    for doc in DOCS:
        path = os.path.join(ROOT, doc)
        if not os.path.exists(path):
            continue
        with open(path, encoding="utf-8") as f:
            text = f.read()

        def render(m):
            if m.group(1) not in FIGURES:
                sys.exit(f"docs_numbers: {doc} names a figure `{m.group(1)}` that scripts/docs_numbers.py does not know")
            return f"<!-- fig {m.group(1)} -->{FIGURES[m.group(1)]()}<!-- /fig -->"

        new = FIGURE.sub(render, text)
        if new != text:
            stale.append(doc)
            if write:
                with open(path, "w", encoding="utf-8") as f:
                    f.write(new)
                print(f"docs_numbers: wrote the figures of {doc}")
    return stale


def main():
    ap = arguments(__doc__)
    args = ap.parse_args()
    stale = figures(args.write)
    if stale and args.check:
        print("docs_numbers: figures differ from results/ in " + ", ".join(stale), file=sys.stderr)
    update([(doc, name, make()) for doc, name, make in BLOCKS], args.write, "docs_numbers")
    if stale and args.check:
        sys.exit(1)


if __name__ == "__main__":
    main()
