#!/usr/bin/env python3
"""Reproduces the paper's payload maps (Figs 7-10) under every model variant and writes REPORT.md.

usage: /usr/bin/python3 scripts/paper_study.py [--screwprop BIN] [--study problems/paper/study.yaml]
                                               [--out results/paper] [--jobs 2]
Every number in the report is read from the CSV files that this run's `screwprop sweep` wrote (the grids) or
from the Python module (the density effect of §3.4). The heatmaps (scripts/plot_sweep.py) are drawn in this
process's forked workers, two variants at a time (scripts/workers.py).
"""
import argparse
import csv
import datetime
import itertools
import os
import subprocess
import sys

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
# The module of the release build, unless PYTHONPATH names another (docs/python.md).
sys.path.append(os.path.join(ROOT, "build", "release", "python"))
import plot_sweep  # noqa: E402
import screwprop  # noqa: E402
import workers  # noqa: E402
ORDER = ["dry_sand", "sandy_loam", "clayey_soil", "snow"]


def variant_name(opts):
    return "-".join(opts.values())


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    grid = {}
    for r in rows:
        key = (round(float(r["x_factor"]), 6), round(float(r["y_factor"]), 6))
        grid[key] = (r["status"], float(r["max_payload_kg"]) if r["status"] == "ok" else None)
    return grid


def payload(grid, fx, fy):
    status, m = grid[(fx, fy)]
    return m


def fmt(x, digits=2):
    return "n/a" if x is None else f"{x:.{digits}f}"


def diff(a, b):
    return None if a is None or b is None else a - b


def claims(grids, xs, ys):
    """What the variant says about each claim of §3.1-3.4; `grids` maps substrate -> grid."""
    lo_x, hi_x, lo_y, hi_y = xs[0], xs[-1], ys[0], ys[-1]
    out = {}
    sand = grids["dry_sand"]
    out["ballast_gain"] = diff(payload(sand, hi_x, lo_y), payload(sand, lo_x, lo_y))
    out["blade_gain"] = diff(payload(sand, lo_x, hi_y), payload(sand, lo_x, lo_y))

    def monotone(axis):
        n_ok = n_all = 0
        for sub, g in grids.items():
            lines = ys if axis == "x" else xs
            steps = xs if axis == "x" else ys
            for fixed in lines:
                vals = [payload(g, s, fixed) if axis == "x" else payload(g, fixed, s) for s in steps]
                if any(v is None for v in vals):
                    continue
                n_all += 1
                n_ok += all(b >= a for a, b in zip(vals, vals[1:]))
        return n_ok, n_all

    out["rises_with_D"] = monotone("x")
    out["rises_with_h"] = monotone("y")

    # §3.2: blade height matters more than ballast diameter: mean gain over the range, all substrates.
    def mean_gain(axis):
        gains = []
        for g in grids.values():
            for fixed in (ys if axis == "x" else xs):
                a = payload(g, lo_x, fixed) if axis == "x" else payload(g, fixed, lo_y)
                b = payload(g, hi_x, fixed) if axis == "x" else payload(g, fixed, hi_y)
                if a is not None and b is not None:
                    gains.append(b - a)
        return sum(gains) / len(gains) if gains else None

    out["mean_gain_D"] = mean_gain("x")
    out["mean_gain_h"] = mean_gain("y")

    def share(pred):
        n_ok = n_all = 0
        for k in grids["dry_sand"]:
            vals = {s: grids[s][k][1] for s in ORDER}
            if any(v is None for v in vals.values()):
                continue
            n_all += 1
            n_ok += pred(vals)
        return n_ok, n_all

    out["loam_over_clay"] = share(lambda v: v["sandy_loam"] > v["clayey_soil"])
    out["sand_over_snow"] = share(lambda v: v["dry_sand"] > v["snow"])
    ratios = [grids["snow"][k][1] / grids["dry_sand"][k][1] for k in grids["dry_sand"]
              if grids["snow"][k][1] is not None and grids["dry_sand"][k][1] is not None]
    out["snow_to_sand"] = (min(ratios), max(ratios)) if ratios else None
    return out


def sweep_and_plot(task):
    """One variant: `screwprop sweep` (run in the repository, so that its files name relative paths), then
    its heatmaps; returns the sweep's folder."""
    cmd, folder, title = task
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    if p.returncode != 0:
        sys.exit(f"paper_study: {' '.join(cmd)} failed ({p.returncode}):\n{p.stderr}")
    plot_sweep.plot(folder, title=title)
    return folder


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--screwprop", default=os.path.join(ROOT, "build", "release", "bin", "screwprop"))
    ap.add_argument("--study", default=os.path.join(ROOT, "problems", "paper", "study.yaml"))
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "paper"))
    ap.add_argument("--jobs", type=int, default=workers.default_jobs(),
                    help="variants (sweep and figure) at a time (default 2: the machine is shared)")
    args = ap.parse_args()
    with open(args.study) as f:
        study = yaml.safe_load(f)
    # Paths handed to screwprop are relative to the repository (it runs there), so that no result file
    # records where this machine keeps it.
    problem = os.path.relpath(os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(args.study)), study["problem"])), ROOT)
    out_root = os.path.relpath(os.path.abspath(args.out), ROOT)
    keys = list(study["options"].keys())
    variants = [dict(zip(keys, combo)) for combo in itertools.product(*study["options"].values())]
    # The CSV grids come from `screwprop sweep` itself (the files the reference compares, byte for byte); each
    # variant's sweep and heatmap run as one task, `--jobs` tasks at a time on forked workers (scripts/workers.py).
    tasks = []
    for opts in variants:
        name = variant_name(opts)
        sets = sum((["--set", f"model.{k}={v}"] for k, v in opts.items()), [])
        cmd = [os.path.abspath(args.screwprop), "sweep", problem, "--x", study["x"], "--y", study["y"],
               "--out", os.path.join(out_root, name), "--json"] + sets
        tasks.append((cmd, os.path.join(ROOT, out_root, name), f"Maximum payload, variant {name}"))
    results = {}
    for i, (opts, out) in enumerate(zip(variants, workers.map_ordered(sweep_and_plot, tasks, args.jobs)), 1):
        name = variant_name(opts)
        grids = {s: read(os.path.join(out, f"{s}.csv")) for s in ORDER}
        results[name] = (opts, grids)
        print(f"paper_study: [{i}/{len(variants)}] {name}", file=sys.stderr)

    default = variant_name(variants[0])
    any_grid = results[default][1]["dry_sand"]
    xs = sorted({k[0] for k in any_grid})
    ys = sorted({k[1] for k in any_grid})
    summary = {name: claims(grids, xs, ys) for name, (opts, grids) in results.items()}
    # §3.4 isolated: dry sand at the baseline with its own density and with snow's (125 kg/m^3), the maximum
    # payload of `screwprop payload --json` through the module (the same number to the last bit).
    density_effect = {}
    for rho in (None, 125):
        p = screwprop.load(os.path.join(ROOT, problem), [] if rho is None else [f"substrate.density={rho}"])
        density_effect[rho] = screwprop.payload(p, "dry_sand")["max_payload_kg"]
    summary[default]["density_effect"] = density_effect
    write_report(args, study, problem, variants, results, summary, default, xs, ys)


def write_report(args, study, problem, variants, results, summary, default, xs, ys):
    paper = study["paper_numbers"]
    rev = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short=12", "HEAD"], capture_output=True, text=True).stdout.strip()
    d = summary[default]
    L = []
    L.append("# The paper's payload maps, reproduced\n")
    L.append(f"Made by `scripts/paper_study.py` from `{os.path.relpath(args.study, ROOT)}` on "
             f"{datetime.date.today().isoformat()} at revision `{rev or 'unknown'}`. Every number below was read "
             "from the CSV grids this run wrote; nothing is typed in by hand except the paper's own two numbers.\n")
    L.append(f"Grid: `{study['x']}` by `{study['y']}` (0.5, 1, ..., 3 x baseline D = 48 mm, h = 9 mm), "
             f"on dry sand, sandy loam, clayey soil and snow, for all {len(variants)} combinations of the model "
             "options (docs/model.md). The default variant is "
             f"`{default}`; its heatmaps are `{default}/payload_maps.png`.\n")
    L.append(f"![default variant]({default}/payload_maps.png)\n")
    L.append("## The paper's two numbers (dry sand)\n")
    L.append("| quantity | paper | default model | distance |")
    L.append("|---|---|---|---|")
    for key, label in (("ballast_gain", "payload gain, D 0.5x to 3x at h = 0.5x [kg]"),
                       ("blade_gain", "payload gain, h 0.5x to 3x at D = 0.5x [kg]")):
        ours = d[key]
        ref = paper[f"{key}_kg"]
        dist = "n/a" if ours is None else f"{ours - ref:+.2f} kg ({(ours - ref) / ref * 100:+.0f}%)"
        L.append(f"| {label} | {ref} | {fmt(ours)} | {dist} |")
    L.append("")
    L.append("## Every claim of §3.1-3.4, default model\n")
    L.append("| claim | paper | default model | holds? |")
    L.append("|---|---|---|---|")
    a, n = d["rises_with_D"]
    L.append(f"| §3.1 payload rises with ballast diameter, all substrates | yes | monotone on {a} of {n} rows of "
             f"fixed h | {'yes' if a == n else 'partly' if a else 'no'} |")
    a, n = d["rises_with_h"]
    L.append(f"| §3.2 payload rises with blade height, all substrates | yes | monotone on {a} of {n} columns of "
             f"fixed D | {'yes' if a == n else 'partly' if a else 'no'} |")
    gd, gh = d["mean_gain_D"], d["mean_gain_h"]
    L.append(f"| §3.2 blade height matters far more than ballast diameter | yes | mean gain over the range: "
             f"D {fmt(gd)} kg, h {fmt(gh)} kg | {'yes' if gh is not None and gd is not None and gh > gd else 'no'} |")
    a, n = d["loam_over_clay"]
    L.append(f"| §3.3 sandy loam (higher c) carries more than clayey soil | yes | on {a} of {n} designs | "
             f"{'yes' if a == n else 'partly' if a else 'no'} |")
    a, n = d["sand_over_snow"]
    L.append(f"| §3.3 dry sand (higher phi) carries more than snow | yes | on {a} of {n} designs | "
             f"{'yes' if a == n else 'partly' if a else 'no'} |")
    r = d["snow_to_sand"]
    de = d["density_effect"]
    change = (de[125] - de[None]) / de[None] * 100
    L.append(f"| §3.4 density (13x) matters little | 'marginal' | dry sand at baseline: {fmt(de[None])} kg; with "
             f"snow's density 125 kg/m^3: {fmt(de[125])} kg ({change:+.1f}%) | {'yes' if abs(change) < 10 else 'no'} |")
    L.append(f"| §3.4 ... so snow and dry sand maps differ only marginally | 'marginal' | snow / dry sand payload "
             f"ratio {fmt(r[0])} to {fmt(r[1])} over the grid | {'no: the gap comes from phi, not rho' if r and r[1] < 0.8 else 'yes'} |")
    L.append("")
    L.append("## Every variant side by side\n")
    L.append("Columns: the two numbers of the paper (dry sand, kg; paper: "
             f"{paper['ballast_gain_kg']} and {paper['blade_gain_kg']}), the mean gains over the range on all "
             "substrates, which of D and h matters more, and the designs (of 144) with no result (`invalid`: "
             "outside the model's domain, e.g. h >= s with `blade_tip`; `infeasible`: fails empty).\n")
    L.append("| variant | D gain | h gain | distance to 70.64 | mean D gain | mean h gain | h > D? | no result |")
    L.append("|---|---|---|---|---|---|---|---|")
    for name, (opts, grids) in results.items():
        s = summary[name]
        missing = sum(1 for g in grids.values() for st, m in g.values() if st != "ok")
        hd = "yes" if (s["mean_gain_h"] or -1e9) > (s["mean_gain_D"] or 1e9) else "no"
        L.append(f"| `{name}` | {fmt(s['ballast_gain'])} | {fmt(s['blade_gain'])} | "
                 f"{fmt(diff(s['blade_gain'], paper['blade_gain_kg']))} | {fmt(s['mean_gain_D'])} | "
                 f"{fmt(s['mean_gain_h'])} | {hd} | {missing} |")
    L.append("")
    best = min((n for n in summary if summary[n]["blade_gain"] is not None),
               key=lambda n: abs(summary[n]["blade_gain"] - paper["blade_gain_kg"]), default=None)
    L.append("## Reading\n")
    L.append(f"The default model puts the dry-sand gain of a six-fold ballast diameter at {fmt(d['ballast_gain'])} kg "
             f"(paper: {paper['ballast_gain_kg']} kg) and of a six-fold blade height at {fmt(d['blade_gain'])} kg "
             f"(paper: {paper['blade_gain_kg']} kg). The variant closest to the paper's second number is "
             f"`{best}` at {fmt(summary[best]['blade_gain']) if best else 'n/a'} kg. The paper does not state its "
             "element areas (docs/model.md, 'What the paper leaves open'); the model has not been bent to hit its "
             "numbers. docs/model.md (section 4, the blade-force window) discusses what in the specified geometry "
             "works against blade height.\n")
    L.append("Per-variant CSV grids and heatmaps: `<variant>/<substrate>.csv`, `<variant>/payload_maps.png`.\n")
    os.makedirs(args.out, exist_ok=True)
    tmp = os.path.join(args.out, "REPORT.md.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(L))
    os.replace(tmp, os.path.join(args.out, "REPORT.md"))
    print(f"paper_study: wrote {os.path.join(args.out, 'REPORT.md')}", file=sys.stderr)


if __name__ == "__main__":
    main()
