#!/usr/bin/env python3
"""Trade-off fronts from a `screwprop tradeoff --out DIR` folder: maximum payload against the varied key.

usage: /usr/bin/python3 scripts/plot_tradeoff.py DIR [--out FILE.png] [--title TEXT]
Reads DIR/tradeoff.csv; writes DIR/tradeoff.png unless --out says otherwise. One line per front (substrate or
all-terrain); each point's marker says which limits bind there (the active inequality limits, `binding`), so
the place where the motor stops setting the payload and the soil or the envelope takes over is visible.
Points that did not converge are left out and counted in the title.
"""
import argparse
import csv
import json
import os
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MARKERS = "osD^v<>ph*"


def read_fronts(path):
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        cols = reader.fieldnames or []
        if len(cols) < 4 or cols[0] != "front" or cols[2] != "status" or "binding" not in cols:
            raise SystemExit(f"plot_tradeoff: {path} is not a `screwprop tradeoff` CSV (columns {cols})")
        axis = cols[1]
        fronts, failed = {}, 0
        for r in reader:
            if r["status"] != "converged":
                failed += 1
                continue
            # substrate.NAME is the soil limit of that front's substrate: one name for all fronts.
            binding = re.sub(r"substrate\.[A-Za-z0-9_]+", "soil", r["binding"])
            fronts.setdefault(r["front"], []).append((float(r[axis]), float(r["max_payload_kg"]), binding))
    return axis, fronts, failed


def axis_label(folder, column):
    """The varied key with its unit as tradeoff.json spells it ("N m"), else the CSV column."""
    try:
        with open(os.path.join(folder, "tradeoff.json")) as f:
            a = json.load(f)["axis"]
        unit = {"-": "", "x": " [x the file's value]"}.get(a["unit"], f" [{a['unit']}]")
        return a["key"] + unit
    except (OSError, KeyError, ValueError):
        return column


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("--out", default=None)
    ap.add_argument("--title", default=None)
    args = ap.parse_args()
    path = os.path.join(args.dir, "tradeoff.csv")
    if not os.path.exists(path):
        raise SystemExit(f"plot_tradeoff: {path}: no such file (run `screwprop tradeoff ... --out {args.dir}`)")
    axis, fronts, failed = read_fronts(path)
    bindings = sorted({b for pts in fronts.values() for _, _, b in pts})
    marker = {b: MARKERS[i % len(MARKERS)] for i, b in enumerate(bindings)}

    fig, ax = plt.subplots(figsize=(7.5, 5))
    for k, (name, pts) in enumerate(fronts.items()):
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        ax.plot(xs, ys, color=f"C{k}", label=name, lw=1.5)
        for x, y, b in pts:
            ax.plot(x, y, marker[b], color=f"C{k}", ms=6, mfc="white")
    # A legend of what binds: one entry per set of active limits, in black.
    for b in bindings:
        ax.plot([], [], marker[b], color="k", mfc="white", ls="none", label=f"binds: {b}")
    ax.set_xlabel(axis_label(args.dir, axis))
    ax.set_ylabel("maximum payload [kg]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    title = args.title or f"Trade-off front over {axis_label(args.dir, axis)}"
    if failed:
        title += f" ({failed} points did not converge)"
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    out = args.out or os.path.join(args.dir, "tradeoff.png")
    fig.savefig(out, dpi=120)
    print(f"plot_tradeoff: wrote {out}")


if __name__ == "__main__":
    main()
