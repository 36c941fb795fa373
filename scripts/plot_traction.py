#!/usr/bin/env python3
"""Drawbar pull, motor torque and tractive efficiency against slip from a `screwprop traction --out DIR` folder.

usage: /usr/bin/python3 scripts/plot_traction.py DIR [--out FILE.png] [--title TEXT]
Reads DIR/traction.json and DIR/traction_<substrate>.csv; writes DIR/traction.png unless --out says otherwise.
One line per substrate; the operating point (the file's drawbar pull) is a filled circle, the peak efficiency an
open one, and model.max_slip a dotted line. Buried or immobile substrates have no curve and are named in the
title.
"""
import argparse
import csv
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLUMNS = ["slip", "drawbar_pull_n", "gross_thrust_per_drive_n", "motor_torque_per_drive_nm", "tractive_efficiency"]


def read_curve(path):
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        if reader.fieldnames != COLUMNS:
            raise SystemExit(f"plot_traction: {path}: columns {reader.fieldnames}, expected {COLUMNS}")
        rows = list(reader)
    return {c: [float(r[c]) for r in rows] for c in COLUMNS}


def plot(folder, out=None, title=None):
    """Draws the curves of a `screwprop traction --out` folder into `out` (default FOLDER/traction.png)."""
    summary_path = os.path.join(folder, "traction.json")
    try:
        with open(summary_path) as f:
            summary = json.load(f)
    except OSError as e:
        raise SystemExit(f"plot_traction: {summary_path}: {e.strerror}")
    if summary.get("command") != "traction":
        raise SystemExit(f"plot_traction: {summary_path} is not the output of `screwprop traction`")

    fig, (ax_dp, ax_tau, ax_eta) = plt.subplots(3, 1, figsize=(7.5, 9.5), sharex=True)
    missing = []
    max_slip = None
    for k, res in enumerate(summary["results"]):
        name = res["substrate"]
        if res["status"] != "ok":
            missing.append(f"{name}: {res['status']}")
            continue
        curve = read_curve(os.path.join(folder, f"traction_{name}.csv"))
        colour = f"C{k}"
        op, peak = res["operating_point"], res["peak_efficiency"]
        max_slip = res["max_slip"]
        ax_dp.plot(curve["slip"], curve["drawbar_pull_n"], color=colour,
                   label=f"{name}: $i_0$ = {op['slip']:.2g}, DP/W(20 %) = "
                         f"{res['drawbar_pull_per_weight_at_reference_slip']:.2f}")
        mark = dict(marker="o", ls="none", color=colour, mec="k", ms=7, zorder=5)
        ax_dp.plot(op["slip"], op["drawbar_pull_n"], **mark)
        ax_tau.plot(curve["slip"], curve["motor_torque_per_drive_nm"], color=colour,
                    label=f"{name}: {op['motor_torque_per_drive_nm']:.3g} N m at $i_0$")
        ax_tau.plot(op["slip"], op["motor_torque_per_drive_nm"], **mark)
        ax_eta.plot(curve["slip"], curve["tractive_efficiency"], color=colour,
                    label=f"{name}: peak {peak['tractive_efficiency']:.3f} at i = {peak['slip']:.3f}")
        ax_eta.plot(op["slip"], op["tractive_efficiency"], **mark)
        ax_eta.plot(peak["slip"], peak["tractive_efficiency"], "o", color=colour, mfc="none", ms=9, zorder=5)

    ax_dp.axhline(0, color="0.5", lw=0.8)
    for ax in (ax_dp, ax_tau, ax_eta):
        if max_slip is not None:
            ax.axvline(max_slip, color="0.4", ls=":", lw=1)
        ax.grid(alpha=0.3)
    ax_dp.set_ylabel("drawbar pull DP, both drives [N]")
    ax_tau.set_ylabel("motor torque per drive [N m]")
    ax_eta.set_ylabel("tractive efficiency [-]")
    ax_eta.set_xlabel("slip i [-]")
    ax_eta.set_xlim(0, 1)
    ax_eta.set_ylim(bottom=0)
    ax_dp.legend(fontsize=8, loc="lower right")
    ax_tau.legend(fontsize=8, loc="lower right")
    ax_eta.legend(fontsize=8, loc="upper right")
    title = title or f"{summary.get('name', '')}: drawbar-pull curve (filled: operating point; " \
                          f"open: peak efficiency; dotted: max slip)"
    if missing:
        title += "\nno curve: " + ", ".join(missing)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    out = out or os.path.join(folder, "traction.png")
    fig.savefig(out, dpi=130)
    plt.close(fig)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("--out", default=None)
    ap.add_argument("--title", default=None)
    args = ap.parse_args(argv)
    print(plot(args.dir, args.out, args.title))


if __name__ == "__main__":
    main()
