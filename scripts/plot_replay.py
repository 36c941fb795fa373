#!/usr/bin/env python3
"""Time-series plot of one replay: speeds, blade forces against the capacity N_fail, utilisation, slip.

usage: /usr/bin/python3 scripts/plot_replay.py REPLAY.csv [--json REPLAY.json] [--out FILE.png]
"""
import argparse
import csv
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot(csv_path, json_path=None, out=None):
    """Draws a replay's CSV (with its JSON beside it, unless `json_path`) into `out` (default REPLAY.png)."""
    with open(csv_path) as f:
        rows = list(csv.DictReader(f))
    col = {k: np.array([float(r[k]) for r in rows]) for k in rows[0] if not k.startswith("regime")}
    reg = {k: [r[k] for r in rows] for k in ("regime_L", "regime_R")}
    meta = {}
    jpath = json_path or os.path.splitext(csv_path)[0] + ".json"
    if os.path.exists(jpath):
        with open(jpath) as f:
            meta = json.load(f)
    t = col["t_s"]
    fig, ax = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    pitch = None
    ax[0].plot(t, col["xd_m_s"], label="rover speed x'")
    ver = meta.get("verification", {})
    steady = ver.get("steady", {})
    ax[0].set_ylabel("speed [m/s]")
    ax[0].plot(t, col["yd_m_s"], label="lateral speed y'", lw=0.8)
    ax0b = ax[0].twinx()
    ax0b.plot(t, col["thetad_l_rad_s"], "C2--", lw=0.8, label="spin left")
    ax0b.plot(t, col["thetad_r_rad_s"], "C3:", lw=0.8, label="spin right")
    ax0b.set_ylabel("spin [rad/s]")
    ax[0].legend(loc="upper left", fontsize=8)
    ax0b.legend(loc="lower right", fontsize=8)
    ax[1].plot(t, col["N_L_n"], label="N left")
    ax[1].plot(t, col["N_R_n"], "--", label="N right")
    cap = ver.get("blade_capacity_n")
    if cap:
        ax[1].axhline(cap, color="crimson", lw=1, label=f"capacity N_fail = {cap:.3f} N")
    if steady.get("normal_force_spec_n"):
        ax[1].axhline(steady["normal_force_spec_n"], color="gray", ls=":", label="eq 51 steady N")
    ax[1].set_ylabel("blade force [N]")
    ax[1].legend(fontsize=8)
    ax[2].plot(t, col["U_L"], label="U left")
    ax[2].plot(t, col["U_R"], "--", label="U right")
    ax[2].axhline(1, color="crimson", lw=1)
    ax[2].set_ylabel("utilisation U")
    ax[2].set_ylim(0, max(1.2, float(np.nanmax(np.minimum(col["U_L"][1:], 5))) * 1.05) if len(t) > 1 else 1.2)
    ax[2].legend(fontsize=8)
    ax[3].plot(t, col["slip_L"], label="slip left")
    ax[3].plot(t, col["slip_R"], "--", label="slip right")
    ax[3].plot(t, col["tau_L_nm"] / max(1e-12, np.max(np.abs(col["tau_L_nm"]))), "C4", lw=0.8, label="torque left / max")
    for side, style in (("regime_L", "C0"), ("regime_R", "C1")):
        slipping = np.array([r != "stick" for r in reg[side]])
        if slipping.any():
            ax[3].fill_between(t, 0, 1, where=slipping, color=style, alpha=0.12, step="mid",
                               transform=ax[3].get_xaxis_transform(), label=f"{side[-1]} not sticking")
    ax[3].set_ylabel("slip ratio")
    ax[3].set_xlabel("time [s]")
    ax[3].legend(fontsize=8)
    title = meta.get("name", os.path.basename(csv_path))
    if meta:
        title += f" — {meta['substrate']}, {meta['payload_kg']:.3f} kg ({meta['payload_source']})"
        title += "  PASSED" if ver.get("passed") else "  NOT PASSED"
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    out = out or os.path.splitext(csv_path)[0] + ".png"
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("--json", default=None)
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    print(f"plot_replay: wrote {plot(args.csv, args.json, args.out)}")


if __name__ == "__main__":
    main()
