#!/usr/bin/env python3
"""Runs every problems/replays/verify_*.yaml, plots each, and writes results/verification/REPORT.md.

usage: /usr/bin/python3 scripts/verification_study.py [--screwprop BIN] [--out results/verification]
Every number in the report is read from the verification JSON that this run's `screwprop replay` wrote.
"""
import argparse
import datetime
import glob
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import plot_replay  # noqa: E402
import workers  # noqa: E402


def fmt(x, spec=".3g"):
    return "–" if x is None else format(x, spec)


def replay_and_plot(task):
    """One replay (CVODE; run in the repository, so that its files name relative paths), then its figure;
    returns the output stem (OUT/NAME, with .json, .csv and .png)."""
    cmd, stem = task
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    if p.returncode not in (0, 3):
        sys.exit(f"verification_study: {cmd[2]} failed ({p.returncode}):\n{p.stderr}")
    plot_replay.plot(stem + ".csv")
    return stem


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--screwprop", default=os.path.join(ROOT, "build", "release", "bin", "screwprop"))
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "verification"))
    ap.add_argument("--jobs", type=int, default=workers.default_jobs(),
                    help="replays (with their figures) at a time (default 2: the machine is shared)")
    args = ap.parse_args()
    # Paths relative to the repository (screwprop runs there): no result records where this machine keeps it.
    files = sorted(os.path.relpath(f, ROOT) for f in glob.glob(os.path.join(ROOT, "problems", "replays", "verify_*.yaml")))
    out_rel = os.path.relpath(os.path.abspath(args.out), ROOT)
    args.out = os.path.abspath(args.out)

    tasks = [([os.path.abspath(args.screwprop), "replay", path, "--out", out_rel],
              os.path.join(args.out, os.path.splitext(os.path.basename(path))[0])) for path in files]
    results = []
    for i, stem in enumerate(workers.map_ordered(replay_and_plot, tasks, args.jobs), 1):
        with open(stem + ".json") as f:
            results.append(json.load(f))
        print(f"verification_study: [{i}/{len(files)}] {os.path.basename(stem)}: "
              f"{'passed' if results[-1]['verification']['passed'] else 'NOT passed'}", file=sys.stderr)
    rev = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short=12", "HEAD"], capture_output=True, text=True).stdout.strip()
    L = ["# Verification replays of the maarco_design optima and of the terramechanics tier\n",
         f"Made by `scripts/verification_study.py` on {datetime.date.today().isoformat()} at revision `{rev or 'unknown'}`: "
         "every `problems/replays/verify_*.yaml` replayed with the transient planar model (CVODE, BDF, rtol 1e-10 "
         "unless the file says otherwise), every number read from the JSON that run wrote.\n",
         "Per substrate: the optimum design at its optimum payload (must stick; steady state = docs/model.md §3 to 1e-6), "
         "at 1.05 x its maximum payload (must slip), a launch from rest at the 5 N m torque limit (does the design "
         "survive the transient?), and a left turn. The `*_terramechanics` replays run problems/maarco_terramechanics.yaml "
         "with the smooth Janosi-Hanamoto slip law (docs/model.md §9.6, docs/replay.md): no stick/slip events; the steady "
         "slip, speed (1 - i0) P omega / 2 pi, N and tau must equal the tier's steady state (§9.4) to 1e-6.\n",
         f"**{sum(r['verification']['passed'] for r in results)} of {len(results)} replays passed.**\n",
         "| replay | expect | payload [kg] | passed | N err | tau err | speed err | peak U (t [s]) | final slip | events | energy residual |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        v = r["verification"]
        s = v["steady"]
        L.append(f"| [{r['name']}]({r['name']}.png) | {r['expect']} | {r['payload_kg']:.4f} | "
                 f"{'yes' if v['passed'] else 'NO'} | {fmt(s['normal_force_rel_error'])} | {fmt(s['motor_torque_rel_error'])} | "
                 f"{fmt(s['speed_rel_error'])} | {v['peak_utilization']:.4f} ({v['peak_utilization_time_s']:.3g}) | "
                 f"{v['final_slip_ratio']:.3g} | {len(v['events'])} | {v['energy']['residual_rel']:.2e} |")
    L.append("")
    L.append("## What the replays show\n")
    for r in results:
        v = r["verification"]
        ev = v["events"]
        first = f"first switch at t = {ev[0]['t_s']:.4f} s ({ev[0]['drive']}: {ev[0]['from']} -> {ev[0]['to']}: {ev[0]['reason']})" if ev else "no stick/slip switch"
        line = f"* `{r['name']}` ({r['payload_source']}): {first}; peak U {v['peak_utilization']:.4f}."
        if not v["passed"]:
            line += " Not passed: " + "; ".join(v["reasons"]) + "."
        L.append(line)
    L.append("")
    # What the designs did, apart from whether the model verified (the `motion` block of each JSON).
    L.append("## Did the designs do what they were told\n")
    L.append("The verification above says whether the model holds together; this says whether the rover moved as "
             "commanded (docs/replay.md \"Did the design work\"): speed reached and when, how long a motor sat at its "
             "torque limit, where the rover ended.\n")
    L.append("| replay | commanded [m/s] | reached | time to speed [s] | final speed [m/s] | at torque limit | distance [m] | end (x, y) [m] |")
    L.append("|---|---|---|---|---|---|---|---|")
    for r in results:
        m = r.get("motion", {})
        L.append(f"| {r['name']} | {fmt(m.get('commanded_speed_m_s'))} | "
                 f"{'–' if m.get('commanded_speed_m_s') is None else 'yes' if m.get('reached') else 'NO'} | "
                 f"{fmt(m.get('time_to_speed_s'))} | {fmt(m.get('final_speed_m_s'))} | "
                 f"{100 * m.get('torque_limited_fraction', 0):.0f} % | {fmt(m.get('distance_m'))} | "
                 f"({fmt(m.get('final_x_m'))}, {fmt(m.get('final_y_m'))}) |")
    L.append("")

    def kind(r):
        return r["name"].rsplit("_", 1)[-1]
    for k, verb in [("optimum", "hold their optimum payload in steady motion"), ("launch", "launch from rest to their speed"),
                    ("terramechanics", "reach the tier's steady state")]:
        group = [r for r in results if kind(r) == k]
        if group:
            good = [r["name"] for r in group if r["verification"]["passed"] and r.get("motion", {}).get("reached", True)]
            L.append(f"* {len(good)} of {len(group)} designs {verb}"
                     + (f"; not: {', '.join(sorted(set(r['name'] for r in group) - set(good)))}." if len(good) < len(group) else "."))
    over = [r for r in results if kind(r) == "overload"]
    if over:
        slipped = [r for r in over if r["verification"]["events"]]
        L.append(f"* {len(slipped)} of {len(over)} overloaded designs slip, as they must.")
    turns = [r for r in results if kind(r) == "turn"]
    if turns:
        L.append(f"* {len(turns)} turns: they end at y = " + ", ".join(f"{r['motion']['final_y_m']:.3g} m" for r in turns if "motion" in r)
                 + f" with final slip ratios " + ", ".join(f"{r['verification']['final_slip_ratio']:.3g}" for r in turns)
                 + " (turning a screw vehicle needs lateral sliding that kinetic friction resists).")
    L.append("")
    L.append("Plots: `<replay>.png` (speeds, blade force against N_fail, U, slip ratio); data: `<replay>.csv`, `<replay>.json`.\n")
    tmp = os.path.join(args.out, "REPORT.md.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(L))
    os.replace(tmp, os.path.join(args.out, "REPORT.md"))
    print(f"verification_study: wrote {os.path.join(args.out, 'REPORT.md')}", file=sys.stderr)


if __name__ == "__main__":
    main()
