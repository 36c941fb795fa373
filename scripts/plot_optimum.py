#!/usr/bin/env python3
"""Marks each optimum of a `screwprop optimize --out` result on its payload map.

usage: /usr/bin/python3 scripts/plot_optimum.py RESULT.json PROBLEM.yaml [RESULT.json PROBLEM.yaml ...]
                                                [--out FILE.png]

For every result (substrate or all-terrain set) it computes the payload map over ballast diameter and blade
height within the optimiser's bounds (the Python module's payload_grid: the numbers of `screwprop sweep`),
with the other design variables at their optimum, and draws the
substrate-limited maximum payload (U = 1/SF is not applied: the map is the plain failure limit) with the
optimum, its payload, and the envelope line D + 2h = E where the problem has one. Several pairs make one
figure each (RESULT.png beside each RESULT.json), two at a time; --out only with one pair.
"""
import argparse
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# The module of the release build, unless PYTHONPATH names another (docs/python.md).
sys.path.append(os.path.join(ROOT, "build", "release", "python"))
import screwprop  # noqa: E402
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import workers  # noqa: E402 (scripts/workers.py)


def quantity_mm(text):
    text = str(text).strip()
    if text.endswith("mm"):
        return float(text[:-2])
    if text.endswith(" m"):
        return float(text[:-2]) * 1e3
    return float(text) * 1e3


def sweep(problem, substrate, bounds, fixed, n=25):
    """The payload map of `screwprop sweep PROBLEM --substrate S --x D=LO:HI:n --y h=LO:HI:n --set K=V ...`
    (mm bounds), in one payload_grid call: the axes in mm and the payload grid [kg], NaN where not ok."""
    p = screwprop.load(problem, [f"{k}={v}" for k, v in fixed.items()])
    (dl, dh), (hl, hh) = bounds
    _, xs = screwprop.axis(p, f"drive.ballast_diameter={dl}mm:{dh}mm:{n}")
    _, ys = screwprop.axis(p, f"drive.blade_height={hl}mm:{hh}mm:{n}")
    g = screwprop.payload_grid(p, substrate, {"drive.ballast_diameter": xs, "drive.blade_height": ys})
    return xs * 1e3, ys * 1e3, g["max_payload_kg"]


def plot(result_path, problem, out=None):
    """Draws the optima of `result_path` (an `optimize --out` JSON of `problem`) on their maps into `out`
    (default RESULT.png); returns the path."""
    with open(result_path) as f:
        result = json.load(f)
    with open(problem) as f:
        spec = yaml.safe_load(f)["optimize"]
    var = spec["variables"]
    bounds = [[quantity_mm(v) for v in var["drive.ballast_diameter"]], [quantity_mm(v) for v in var["drive.blade_height"]]]
    envelope = quantity_mm(spec["envelope_max"]) if "envelope_max" in spec else None
    res = result["results"]
    cols = min(2, len(res))
    rows = math.ceil(len(res) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6.4 * cols, 5.0 * rows), squeeze=False)
    for ax, r in zip(axes.flat, res):
        d = r["design"]
        fixed = {"drive.pitch_angle": f"{d['pitch_angle_deg']!r} deg"} if "drive.pitch_angle" in var else {}
        if "drive.length" in var:
            fixed["drive.length"] = repr(d["length_m"])
        # The map's substrate: the one whose constraint is active (all-terrain) or the run's own.
        sub = r["substrate"]
        if sub == "all_terrain":
            active = [a["name"].split(".", 1)[1] for a in r["active_constraints"] if a["name"].startswith("substrate.")]
            sub = active[0] if active else r["substrates"][0]
        xs, ys, grid = sweep(problem, sub, bounds, fixed)
        im = ax.pcolormesh(xs, ys, grid, shading="auto", cmap="viridis")
        cs = ax.contour(xs, ys, grid, levels=8, colors="white", linewidths=0.6, alpha=0.7)
        ax.clabel(cs, fontsize=7, fmt="%.0f")
        fig.colorbar(im, ax=ax, label=f"substrate-limited max payload on {sub} [kg]")
        if envelope:
            dd = np.linspace(xs[0], xs[-1], 50)
            ax.plot(dd, (envelope - dd) / 2, "w--", lw=1.2, label=f"envelope D + 2h = {envelope:g} mm")
        ax.plot(d["ballast_diameter_m"] * 1e3, d["blade_height_m"] * 1e3, marker="*", ms=16, color="red",
                mec="white", label=f"optimum ({r['status']}): {r['max_payload_kg']:.2f} kg")
        ax.set_xlim(xs[0], xs[-1])
        ax.set_ylim(ys[0], ys[-1])
        ax.set_xlabel("ballast diameter D [mm]")
        ax.set_ylabel("blade height h [mm]")
        title = r["substrate"].replace("_", " ")
        if fixed:
            title += f" (phi = {d['pitch_angle_deg']:.2f} deg)"
        ax.set_title(title)
        ax.legend(loc="upper left", fontsize=8, framealpha=0.85)
    for ax in list(axes.flat)[len(res):]:
        ax.axis("off")
    fig.suptitle(f"{result['name']}: optima by {res[0]['solver']}, SF = {result['safety_factor']}")
    fig.tight_layout()
    out = out or os.path.splitext(result_path)[0] + ".png"
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("pairs", nargs="+", metavar="RESULT.json PROBLEM.yaml")
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    if len(args.pairs) % 2:
        ap.error("give RESULT.json PROBLEM.yaml pairs")
    pairs = list(zip(args.pairs[::2], args.pairs[1::2]))
    if args.out and len(pairs) > 1:
        ap.error("--out needs a single RESULT.json PROBLEM.yaml pair")
    # One figure per pair, two at a time on forked workers (scripts/workers.py).
    for out in workers.map_ordered(plot_pair, [(result, problem, args.out) for result, problem in pairs]):
        print(f"plot_optimum: wrote {out}")


def plot_pair(task):
    return plot(*task)


if __name__ == "__main__":
    main()
