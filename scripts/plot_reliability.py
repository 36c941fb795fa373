#!/usr/bin/env python3
"""Probability of substrate failure against payload, from the uncertainty cases of a batch folder.

usage: /usr/bin/python3 scripts/plot_reliability.py BATCH_DIR [--out FILE.png]
One curve per uncertainty case, with its nominal maximum payload and the payload that holds with the
study's reliability marked; beside it, when the cases report them (docs/batch.md#uncertainty-studies), the
first-order and total Sobol indices of m* per uncertain property.
"""
import argparse
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("batch_dir")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    with open(os.path.join(args.batch_dir, "results.csv")) as f:
        rows = [r for r in csv.DictReader(f) if r["kind"] == "uncertainty" and r["status"] == "ok"]
    if not rows:
        raise SystemExit("plot_reliability: no finished uncertainty cases in " + args.batch_dir)
    props = ["cohesion", "friction_angle", "density", "mu_drive", "mu_substrate"]
    sobol = [p for p in props if f"sobol.{p}.first_order" in rows[0] and rows[0][f"sobol.{p}.first_order"] != ""]
    if sobol:
        fig, (ax, bx) = plt.subplots(1, 2, figsize=(13, 5), gridspec_kw={"width_ratios": [3, 2]})
    else:
        fig, ax = plt.subplots(figsize=(8, 5))
    for k, r in enumerate(rows):
        # results.csv has a column per output (docs/batch.md#output): numbers as numbers, the CSV's path as text.
        out = {key: r[key] if key == "csv" else float(r[key])
               for key in ("csv", "reliability", "reliable_payload_kg", "nominal_payload_kg",
                           "probability_of_failure_at_nominal", "samples")}
        with open(os.path.join(args.batch_dir, out["csv"])) as f:
            pts = list(csv.DictReader(f))
        m = [float(p["payload_kg"]) for p in pts]
        pf = [float(p["probability_of_failure"]) for p in pts]
        color = f"C{k}"
        ax.plot(m, pf, color=color, label=f"{r['substrate']}: {out['reliability']:.0%} reliable below "
                f"{out['reliable_payload_kg']:.2f} kg (nominal m* {out['nominal_payload_kg']:.2f} kg, "
                f"P_f there {out['probability_of_failure_at_nominal']:.2f})")
        ax.axvline(out["reliable_payload_kg"], color=color, ls="--", lw=0.8)
        ax.axvline(out["nominal_payload_kg"], color=color, ls=":", lw=0.8)
        rel = out["reliability"]
    ax.axhline(1 - rel, color="gray", lw=0.8)
    ax.text(ax.get_xlim()[0] + 2, 1 - rel + 0.01, f"P_f = {1 - rel:.2f}", ha="left", fontsize=8, color="gray")
    ax.set_xlabel("payload m_cc [kg]")
    ax.set_ylabel("probability of substrate failure")
    ax.set_ylim(0, 1.02)
    ax.set_title(f"Substrate failure under uncertain c, phi_F, rho, mu1, mu2 ({int(out['samples'])} samples per substrate)")
    ax.legend(fontsize=7, loc="lower right")
    if sobol:
        # Grouped bars: per property, one bar per case (first order, filled) with its total index (outline).
        width = 0.8 / len(rows)
        for k, r in enumerate(rows):
            xs = [i + (k - (len(rows) - 1) / 2) * width for i in range(len(sobol))]
            first = [float(r[f"sobol.{p}.first_order"]) for p in sobol]
            total = [float(r[f"sobol.{p}.total"]) for p in sobol]
            bx.bar(xs, total, width, fill=False, edgecolor=f"C{k}", lw=1)
            bx.bar(xs, first, width, color=f"C{k}", alpha=0.8, label=r["substrate"])
        bx.set_xticks(range(len(sobol)))
        bx.set_xticklabels(sobol, fontsize=8)
        bx.set_ylabel("Sobol index of m* (filled: first order, outline: total)")
        bx.set_ylim(0, 1.05)
        bx.set_title("Which scatter the payload's scatter comes from", fontsize=9)
        bx.legend(fontsize=7)
    fig.tight_layout()
    path = args.out or os.path.join(args.batch_dir, "reliability.png")
    fig.savefig(path, dpi=110)
    print(f"plot_reliability: wrote {path}")


if __name__ == "__main__":
    main()
