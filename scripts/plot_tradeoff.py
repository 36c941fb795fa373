#!/usr/bin/env python3
"""Trade-off fronts from a `screwprop tradeoff --out DIR` folder: maximum payload against the varied key.

usage: /usr/bin/python3 scripts/plot_tradeoff.py DIR [DIR ...] [--out FILE.png] [--title TEXT]
Reads DIR/tradeoff.csv (a `--vary` front) and writes DIR/tradeoff.png; reads DIR/pareto.csv (an
`--objectives` Pareto front) and writes DIR/pareto.png; both when both are there (--out: one of them only).
One line per front (substrate or all-terrain); each point's marker says which limits bind there (the active
inequality limits, `binding`), so the place where the motor stops setting the payload and the soil or the
envelope takes over is visible. On a Pareto front the points where epsilon binds are filled, those where it
does not (the payload optimum's end) hollow, and dominated points are crossed out in grey. Points that did
not converge are left out and counted in the title. Several folders are drawn in one process (one start-up
of matplotlib); --out and --title take one folder.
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


def read_converged(path, is_ours, what):
    """The CSV's columns, its converged rows, and how many did not converge; SystemExit when `is_ours(cols)`
    says it is not the `what` CSV."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        cols = reader.fieldnames or []
        if len(cols) < 4 or cols[0] != "front" or cols[2] != "status" or not is_ours(cols):
            raise SystemExit(f"plot_tradeoff: {path} is not a `{what}` CSV (columns {cols})")
        rows = list(reader)
    ok = [r for r in rows if r["status"] == "converged"]
    return cols, ok, len(rows) - len(ok)


def soil(binding):
    """substrate.NAME is the soil limit of that front's substrate: one name for all fronts."""
    return re.sub(r"substrate\.[A-Za-z0-9_]+", "soil", binding)


def read_fronts(path):
    cols, rows, failed = read_converged(path, lambda c: "binding" in c, "screwprop tradeoff")
    axis = cols[1]
    fronts = {}
    for r in rows:
        fronts.setdefault(r["front"], []).append((float(r[axis]), float(r["max_payload_kg"]), soil(r["binding"])))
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


def read_pareto(path):
    cols, rows, failed = read_converged(path, lambda c: c[1].startswith("epsilon") and "dominated" in c,
                                        "screwprop tradeoff --objectives")
    objective = cols[4]
    fronts = {}
    for r in rows:
        binding = re.sub(r"(cost_of_transport|drive_mass)_max(\.[A-Za-z0-9_]+)?", "epsilon", soil(r["binding"]))
        fronts.setdefault(r["front"], []).append(
            (float(r[objective]), float(r["max_payload_kg"]), binding, r["epsilon_binds"] == "true",
             r["dominated"] == "true"))
    return objective, fronts, failed


def binding_markers(fronts):
    """A marker per set of active limits (a point's third field) over all fronts, in a stable order."""
    bindings = sorted({p[2] for pts in fronts.values() for p in pts})
    return {b: MARKERS[i % len(MARKERS)] for i, b in enumerate(bindings)}


def legend_of_bindings(ax, marker):
    """One legend entry per set of active limits, in black."""
    for b, m in marker.items():
        ax.plot([], [], m, color="k", mfc="white", ls="none", label=f"binds: {b}")


def finish(fig, ax, xlabel, title, failed, out):
    """What both figures end with: labels, legend, the title with the count of points that did not converge,
    and the file."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel("maximum payload [kg]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    if failed:
        title += f" ({failed} points did not converge)"
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    print(f"plot_tradeoff: wrote {os.path.relpath(out)}")


def plot_pareto(folder, out, title):
    objective, fronts, failed = read_pareto(os.path.join(folder, "pareto.csv"))
    marker = binding_markers(fronts)
    fig, ax = plt.subplots(figsize=(7.5, 5))
    for k, (name, pts) in enumerate(fronts.items()):
        kept = [p for p in pts if not p[4]]
        ax.plot([p[0] for p in kept], [p[1] for p in kept], color=f"C{k}", label=name, lw=1.5)
        for x, y, b, binds, dominated in pts:
            if dominated:
                ax.plot(x, y, "x", color="0.5", ms=7)
            else:
                ax.plot(x, y, marker[b], color=f"C{k}", ms=6, mfc=f"C{k}" if binds else "white")
    legend_of_bindings(ax, marker)
    if any(p[4] for pts in fronts.values() for p in pts):
        ax.plot([], [], "x", color="0.5", ls="none", label="dominated")
    label = {"cost_of_transport": "cost of transport [-]", "drive_mass_kg": "drive mass m_HD of one drive [kg]"}
    finish(fig, ax, label.get(objective, objective),
           title or f"Pareto front: payload against {label.get(objective, objective)} (filled: epsilon binds)", failed,
           out or os.path.join(folder, "pareto.png"))


def plot_dir(folder, out_file=None, title_text=None):
    path = os.path.join(folder, "tradeoff.csv")
    pareto = os.path.exists(os.path.join(folder, "pareto.csv"))
    if not os.path.exists(path) and not pareto:
        raise SystemExit(f"plot_tradeoff: {path}: no such file (run `screwprop tradeoff ... --out {folder}`)")
    if pareto:
        plot_pareto(folder, out_file, title_text)
        if not os.path.exists(path) or out_file:
            return
    axis, fronts, failed = read_fronts(path)
    marker = binding_markers(fronts)
    fig, ax = plt.subplots(figsize=(7.5, 5))
    for k, (name, pts) in enumerate(fronts.items()):
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        ax.plot(xs, ys, color=f"C{k}", label=name, lw=1.5)
        for x, y, b in pts:
            ax.plot(x, y, marker[b], color=f"C{k}", ms=6, mfc="white")
    legend_of_bindings(ax, marker)
    finish(fig, ax, axis_label(folder, axis), title_text or f"Trade-off front over {axis_label(folder, axis)}",
           failed, out_file or os.path.join(folder, "tradeoff.png"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir", nargs="+")
    ap.add_argument("--out", default=None)
    ap.add_argument("--title", default=None)
    args = ap.parse_args()
    if (args.out or args.title) and len(args.dir) > 1:
        ap.error("--out and --title take one folder")
    for folder in args.dir:
        plot_dir(folder, args.out, args.title)


if __name__ == "__main__":
    main()
