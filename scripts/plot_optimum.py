#!/usr/bin/env python3
"""Draws what binds at each optimum of a `screwprop optimize --out` result over the design plane.

usage: /usr/bin/python3 scripts/plot_optimum.py RESULT.json PROBLEM.yaml [RESULT.json PROBLEM.yaml ...]
                                                [--out FILE.png]

For every result (substrate or all-terrain set) one panel over ballast diameter D and blade height h within the
optimiser's bounds, the other design variables at their optimum (the Python module's constraint_grid: the
optimiser's own constraint rows, docs/python.md):

* colour: the largest payload that every constraint allows together at the problem's SF (the substrates'
  U <= 1/SF, motor torque and power, flotation, envelope, the tier's limits); grey where no payload in the
  bounds is feasible; a colour bar only when the panel has such a payload anywhere;
* thin black outlines with a name: the regions where one constraint sets that payload ("binds");
* coloured lines: each constraint's boundary at the optimum's payload m* (where that constraint alone allows
  exactly m*); the active ones meet at the optimum;
* the optimum (star) inside the axes (the limits reach past the bounds; outside the bounds is hatched), with
  its payload and its active set (constraints and bounds) in the legend.

Several pairs make one figure each (RESULT.png beside each RESULT.json), two at a time; --out only with one pair.
"""
import argparse
import json
import math
import os
import sys
import textwrap

import matplotlib
import matplotlib.patches
import matplotlib.ticker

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

X, Y = "drive.ballast_diameter", "drive.blade_height"
# The optimum's design (optimize --json "design") as the module's SI variable values.
DESIGN_FIELDS = {"drive.ballast_diameter": ("ballast_diameter_m", 1.0), "drive.blade_height": ("blade_height_m", 1.0),
                 "drive.pitch_angle": ("pitch_angle_deg", math.pi / 180), "drive.pitch_length": ("pitch_length_m", 1.0),
                 "drive.length": ("length_m", 1.0), "drive.sinkage": ("sinkage_m", 1.0)}
# Colours of the constraint kinds (the part of a row's name before the substrate).
KIND_COLOURS = {"substrate": "tab:red", "motor_torque_max": "tab:orange", "motor_power_max": "tab:purple",
                "flotation": "tab:cyan", "envelope_max": "white", "bearing": "tab:pink", "max_slip": "tab:olive",
                "buried": "tab:brown"}
SUBSTRATE_STYLES = ["-", "--", "-.", ":"]
GRID = 61


def quantity_mm(text):
    text = str(text).strip()
    if text.endswith("mm"):
        return float(text[:-2])
    if text.endswith(" m"):
        return float(text[:-2]) * 1e3
    return float(text) * 1e3


def short(name):
    """A constraint row's name as the figure says it."""
    kind, _, sub = name.partition(".")
    text = {"substrate": "U = 1/SF", "motor_torque_max": "torque limit", "motor_power_max": "power limit",
            "flotation": "flotation", "envelope_max": "envelope", "bearing": "bearing U_b = 1/SF",
            "max_slip": "slip limit", "buried": "buried"}.get(kind, kind)
    return f"{sub} {text}" if sub else text


def active_names(r):
    """The active set of a result without its equalities (eq 50-51, the tier's balances: always active); a
    result of an older screwprop, without `kind`, by the equalities' names."""
    def equality(a):
        if "kind" in a:
            return a["kind"] == "equality"
        return a["name"].startswith(("eq50_", "eq51_", "bekker_balance", "janosi_thrust"))
    return [a["name"] for a in r["active_constraints"] if not equality(a)]


def bounds_of(result, problem_path):
    """The decision variables of an optimisation, {key: (lower, upper)} in SI: as the optimiser took them (the
    result's `variables`), or, for a result of an older screwprop, from the problem file (lengths only)."""
    if "variables" in result:
        return {v["key"]: (v["lower"], v["upper"]) for v in result["variables"]}
    with open(problem_path) as f:
        return {k: tuple(quantity_mm(b) * 1e-3 for b in v) if k in (X, Y) else None
                for k, v in yaml.safe_load(f)["optimize"]["variables"].items()}


def panel(ax, fig, problem, var, r, sf, threads):
    """Draws result `r` on `ax`; returns whether it drew a colour bar (only when some payload is feasible).
    `var`: the decision variables' bounds, {key: (lower, upper)} in SI."""
    (dl, dh), (hl, hh) = [[1e3 * b for b in var[k]] for k in (X, Y)]
    d = r["design"]
    design = {k: d[f] * s for k, (f, s) in DESIGN_FIELDS.items() if k in var}
    m_star = r["max_payload_kg"]
    if m_star is None or not math.isfinite(m_star):  # a run without an optimum: no boundaries at m*
        m_star = None
    xs, ys = np.linspace(dl, dh, GRID), np.linspace(hl, hh, GRID)
    g = screwprop.constraint_grid(problem, {X: xs * 1e-3, Y: ys * 1e-3}, design=design, payload=m_star,
                                  substrates=r["substrates"], threads=threads)
    names, best, binding = g["names"], g["max_payload_kg"], g["binding"]

    # Infeasible at every payload: grey; the largest payload elsewhere: colour (a bar only when there is one).
    ax.set_facecolor("0.82")
    if np.isfinite(best).any():
        lo, hi = np.nanmin(best), np.nanmax(best)
        levels = matplotlib.ticker.MaxNLocator(12).tick_values(lo, hi) if hi > lo else [lo - 0.5, lo + 0.5]
        im = ax.contourf(xs, ys, best, levels=levels, cmap="viridis")
        fig.colorbar(im, ax=ax, label=f"largest payload all constraints allow at SF = {sf:g} [kg]")
        has_bar = True
    else:
        has_bar = False
        ax.text(0.5, 0.5, "no payload is feasible anywhere on this plane", transform=ax.transAxes, ha="center",
                va="center", fontsize=9, bbox=dict(fc="white", alpha=0.85))

    # The regions where one constraint sets that payload, named at their middle, with the lines between them
    # (not the edge of the feasible region: the field is NaN outside it).
    feasible = np.isfinite(best)
    regions = np.unique(binding[feasible])
    for b in regions:
        mask = (binding == b) & feasible
        if mask.sum() < 4:
            continue
        if len(regions) > 1:
            ax.contour(xs, ys, np.where(feasible, mask.astype(float), np.nan), levels=[0.5], colors="black",
                       linewidths=0.8)
        j, i = np.argwhere(mask).mean(axis=0)
        label = "payload bound" if b < 0 else short(names[b])
        ax.text(np.interp(i, np.arange(GRID), xs), np.interp(j, np.arange(GRID), ys), f"binds:\n{label}",
                fontsize=7, ha="center", va="center", color="black", bbox=dict(fc="white", alpha=0.6, lw=0, pad=1))

    # Each constraint's boundary at m*: residual = 0 (the residual is in the row's unit; its sign says which
    # side holds).
    subs = r["substrates"]
    handles = []
    for k, name in enumerate(names if m_star is not None else []):
        res = g["residual"][k]
        if not np.isfinite(res).any() or not np.nanmin(res) < 0 < np.nanmax(res):
            continue  # no boundary on this plane
        kind, _, sub = name.partition(".")
        style = SUBSTRATE_STYLES[subs.index(sub) % len(SUBSTRATE_STYLES)] if sub in subs else "-"
        colour = KIND_COLOURS.get(kind, "tab:gray")
        ax.contour(xs, ys, res, levels=[0.0], colors=[colour], linestyles=[style], linewidths=1.6)
        label = f"{short(name)} at m*" if kind != "envelope_max" else \
            f"envelope D + 2h = {g['limit'][k].flat[0] * 1e3:g} mm"
        handles.append(plt.Line2D([], [], color=colour if colour != "white" else "0.4", ls=style, lw=1.6,
                                  label=label))

    # The bounds of the variables, the optimum inside the axes.
    px, py = 0.06 * (dh - dl), 0.06 * (hh - hl)
    ax.set_xlim(dl - px, dh + px)
    ax.set_ylim(hl - py, hh + py)
    ax.add_patch(plt.Rectangle((dl, hl), dh - dl, hh - hl, fill=False, ec="black", lw=1.0, ls="-"))
    for rect in [(dl - px, hl - py, px, hh - hl + 2 * py), (dh, hl - py, px, hh - hl + 2 * py),
                 (dl, hl - py, dh - dl, py), (dl, hh, dh - dl, py)]:
        ax.add_patch(plt.Rectangle(rect[:2], *rect[2:], fill=False, hatch="///", ec="0.55", lw=0))
    active = active_names(r)
    star = ax.plot(d["ballast_diameter_m"] * 1e3, d["blade_height_m"] * 1e3, marker="*", ms=17, color="red",
                   mec="white", mew=1.2, ls="none", clip_on=False,
                   label=f"optimum ({r['status']}): m* = {m_star:.2f} kg" if m_star is not None else
                   f"the solver's last point ({r['status']})")[0]
    what = "active: " + (", ".join(active) or "none")
    if r.get("conflicting_limits"):
        what += "; conflicting: " + ", ".join(r["conflicting_limits"])
    act = plt.Line2D([], [], ls="none", label="\n".join(textwrap.wrap(what, 46)))
    grey = matplotlib.patches.Patch(fc="0.82", ec="0.6", label="no feasible payload")
    out = matplotlib.patches.Patch(fc="white", ec="0.55", hatch="///", label="outside the variable bounds")
    ax.legend(handles=[star, act] + handles + [grey, out], loc="upper center", bbox_to_anchor=(0.5, -0.13),
              fontsize=7, ncol=2, framealpha=0.9)
    ax.set_xlabel("ballast diameter D [mm]")
    ax.set_ylabel("blade height h [mm]")
    title = r["substrate"].replace("_", " ")
    others = [f"{k.split('.', 1)[1].replace('_', ' ')} = {d[f]:.4g}{' deg' if f.endswith('deg') else ' m'}"
              for k, (f, _) in DESIGN_FIELDS.items() if k in var and k not in (X, Y)]
    if others:
        title += " (" + ", ".join(others) + ")"
    ax.set_title(title, fontsize=10)
    return has_bar


def plot(result_path, problem_path, out=None, threads=0):
    """Draws the optima of `result_path` (an `optimize --out` JSON of `problem_path`) into `out` (default
    RESULT.png); returns the path."""
    with open(result_path) as f:
        result = json.load(f)
    var = bounds_of(result, problem_path)
    problem = screwprop.load(problem_path, result.get("overrides") or None)
    res = result["results"]
    cols = min(2, len(res))
    rows = math.ceil(len(res) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6.6 * cols, 7.4 * rows), squeeze=False)
    sf = result["safety_factor"]
    for ax, r in zip(axes.flat, res):
        panel(ax, fig, problem, var, r, sf, threads)
    for ax in list(axes.flat)[len(res):]:
        ax.axis("off")
    which = "optima" if len(res) > 1 else "optimum"
    caption = (f"{result['name']}: what binds at the {which} ({res[0]['solver']}, SF = {sf:g}). Colour: the largest "
               f"payload all constraints allow together; lines: where each constraint alone allows the optimum's "
               f"payload m*; the other design variables at the optimum.")
    lines = textwrap.wrap(caption, 75 * cols)
    fig.suptitle("\n".join(lines), fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 1 - (0.17 * len(lines) + 0.1) / fig.get_figheight()))  # room for the caption
    out = out or os.path.splitext(result_path)[0] + ".png"
    fig.savefig(out, dpi=100)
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
    # One figure per pair, two at a time on forked workers (scripts/workers.py), the cores shared among them.
    jobs = min(workers.default_jobs(), len(pairs))
    threads = max(1, (os.cpu_count() or 1) // jobs)
    tasks = [(result, problem, args.out, threads) for result, problem in pairs]
    for out in workers.map_ordered(plot_pair, tasks, jobs):
        print(f"plot_optimum: wrote {out}")


def plot_pair(task):
    return plot(*task)


if __name__ == "__main__":
    main()
