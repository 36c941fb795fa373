#!/usr/bin/env python3
"""Heatmaps of maximum payload from a `screwprop sweep` folder: one panel per substrate CSV.

usage: /usr/bin/python3 scripts/plot_sweep.py SWEEP_DIR [--out FILE.png] [--title TEXT]
Cells are labelled with the payload in kg; infeasible, unbounded and invalid designs are marked, and where the
sweep ran with --windows, a design that fails empty but holds every limit over a window of heavier payloads is
marked with that window (docs/model.md §9.5). A 1-D sweep
(`sweep --x` alone: CSVs without a y column) is drawn as lines instead, one per substrate on one panel, with
the points that carry no payload marked on the axis by their status.
"""
import argparse
import csv
import glob
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

MARK = {"infeasible": "fails\nempty", "unbounded": "unbnd", "invalid": "n/a"}
# What each mark means, under the maps (a reader should not have to know the CSV's vocabulary); only the
# marks a figure shows are explained.
KEY = {"infeasible": "fails empty: a limit fails already without payload",
       "unbounded": "unbnd: no limit fails at any payload",
       "invalid": "n/a: the design is outside the model's domain (the CSV's message says why)",
       "buried": "buried: the empty rover sinks its bearing cylinder 2R deep",
       "immobile": "immobile: the empty rover cannot give its thrust at any slip",
       "window": "hatched: fails empty, but every limit holds over a window of heavier payloads "
                 "(a-b kg where it fits; the CSV's window_min/max_payload_kg)"}


def label(column):
    """'drive.ballast_diameter_m' -> 'ballast diameter'"""
    name = column.split(".")[-1]
    for suffix in ("_m", "_deg", "_kg"):
        if name.endswith(suffix):
            name = name[: -len(suffix)]
    return name.replace("_", " ")


def read_grid(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    xkey, ykey = list(rows[0].keys())[:2]
    xf = sorted({float(r["x_factor"]) for r in rows})
    yf = sorted({float(r["y_factor"]) for r in rows})
    grid = np.full((len(yf), len(xf)), np.nan)
    status = [["" for _ in xf] for _ in yf]
    for r in rows:
        i, j = yf.index(float(r["y_factor"])), xf.index(float(r["x_factor"]))
        status[i][j] = r["status"]
        if r["status"] == "ok":
            grid[i, j] = float(r["max_payload_kg"])
        elif r.get("window_min_payload_kg"):
            status[i][j] = f"{float(r['window_min_payload_kg']):.1f}-\n{float(r['window_max_payload_kg']):.1f} kg"
    xs = sorted({float(r[xkey]) for r in rows})
    ys = sorted({float(r[ykey]) for r in rows})
    return xkey, ykey, xf, yf, xs, ys, grid, status


def _unit(column):
    """(' [mm]', 1e3) for a length column, and the like: the axis label's unit and the factor from SI."""
    if column.endswith("_m"):
        return " [mm]", 1e3
    if column.endswith("_deg"):
        return " [deg]", 1.0
    if column.endswith("_kg"):
        return " [kg]", 1.0
    return "", 1.0


def _every(n, most=8):
    return max(1, math.ceil(n / most))


def is_line(path):
    with open(path, newline="") as f:
        return "y_factor" not in (csv.DictReader(f).fieldnames or [])


def plot_lines(files, sweep_dir, out, title):
    """A 1-D sweep: maximum payload against x, one line per substrate."""
    fig, ax = plt.subplots(figsize=(7.5, 5))
    xkey = None
    for k, path in enumerate(files):
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        xkey = list(rows[0].keys())[0]
        scale = 1e3 if xkey.endswith("_m") else 1.0
        ok = [(float(r[xkey]) * scale, float(r["max_payload_kg"])) for r in rows if r["status"] == "ok"]
        name = os.path.basename(path)[:-4].replace("_", " ")
        ax.plot([p[0] for p in ok], [p[1] for p in ok], "o-", color=f"C{k}", ms=4, label=name)
        bad = [float(r[xkey]) * scale for r in rows if r["status"] != "ok"]
        if bad:
            ax.plot(bad, [0] * len(bad), "x", color=f"C{k}", ms=7, label=f"{name}: no payload ({len(bad)} points)")
    unit = " [mm]" if xkey.endswith("_m") else " [deg]" if xkey.endswith("_deg") else " [kg]" if xkey.endswith("_kg") else ""
    ax.set_xlabel(label(xkey) + unit)
    ax.set_ylabel("maximum payload m_cc* [kg]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title or f"Maximum payload over {label(xkey)}", fontsize=10)
    fig.tight_layout()
    out = out or os.path.join(sweep_dir, "payload_lines.png")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def plot(sweep_dir, out=None, title=None):
    """Draws the heatmaps of `sweep_dir` into `out` (default SWEEP_DIR/payload_maps.png), or its lines for a 1-D
    sweep (default SWEEP_DIR/payload_lines.png); returns the path."""
    files = sorted(glob.glob(os.path.join(sweep_dir, "*.csv")))
    order = ["dry_sand", "sandy_loam", "clayey_soil", "snow"]
    files.sort(key=lambda p: (order.index(os.path.basename(p)[:-4]) if os.path.basename(p)[:-4] in order else 99, p))
    if not files:
        raise SystemExit(f"plot_sweep: no CSV files in {sweep_dir}")
    if all(is_line(p) for p in files):
        return plot_lines(files, sweep_dir, out, title)
    n = len(files)
    cols = 2 if n > 1 else 1
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6.2 * cols, 5.0 * rows), squeeze=False)
    shown = set()
    for ax, path in zip(axes.flat, files):
        xkey, ykey, xf, yf, xs, ys, grid, status = read_grid(path)
        shown.update("window" if st.endswith(" kg") else st for row in status for st in row if st != "ok")
        im = ax.imshow(grid, origin="lower", cmap="viridis", aspect="auto")
        finite = grid[np.isfinite(grid)]
        mid = (finite.min() + finite.max()) / 2 if finite.size else 0
        for i in range(len(yf)):
            for j in range(len(xf)):
                if status[i][j] == "ok":
                    ax.text(j, i, f"{grid[i, j]:.1f}", ha="center", va="center", fontsize=8,
                            color="white" if grid[i, j] < mid else "black")
                elif status[i][j].endswith(" kg"):          # a payload window: hatched, its range where it fits
                    ax.add_patch(plt.Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, hatch="///",
                                               edgecolor="darkorange", lw=0))
                    if len(xf) <= 8:
                        ax.text(j, i, status[i][j], ha="center", va="center", fontsize=6, color="saddlebrown",
                                fontweight="bold")
                else:
                    ax.text(j, i, MARK.get(status[i][j], status[i][j]), ha="center", va="center", fontsize=7,
                            color="crimson")
        # Ticks in the quantity's unit (a factor of a file value the reader never sees says little), thinned
        # to at most eight a side.
        ux, sx = _unit(xkey)
        uy, sy = _unit(ykey)
        tx, ty = _every(len(xf)), _every(len(yf))
        ax.set_xticks(range(0, len(xf), tx), [f"{x * sx:.3g}" for x in xs[::tx]], fontsize=8)
        ax.set_yticks(range(0, len(yf), ty), [f"{y * sy:.3g}" for y in ys[::ty]], fontsize=8)
        ax.set_xlabel(f"{label(xkey)}{ux}")
        ax.set_ylabel(f"{label(ykey)}{uy}")
        ax.set_title(os.path.basename(path)[:-4].replace("_", " "))
        if finite.size:   # a map without one payload has nothing for a colour bar to explain
            fig.colorbar(im, ax=ax, label="maximum payload m_cc* [kg]")
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    if title:
        fig.suptitle(title)
    key = "; ".join(KEY[k] for k in KEY if k in shown)
    if key:
        fig.tight_layout(rect=(0, 0.025 * (1 + len(key) // 160) / rows, 1, 1))
        fig.text(0.5, 0.005, key, ha="center", va="bottom", fontsize=7, wrap=True)
    else:
        fig.tight_layout()
    out = out or os.path.join(sweep_dir, "payload_maps.png")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir")
    ap.add_argument("--out", default=None)
    ap.add_argument("--title", default=None)
    args = ap.parse_args(argv)
    print(f"plot_sweep: wrote {plot(args.sweep_dir, args.out, args.title)}")


if __name__ == "__main__":
    main()
