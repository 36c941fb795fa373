#!/usr/bin/python3
"""results/dem/REPORT.md and its figures from the reduced campaign (scripts/dem/analyse.py writes the tables
this reads). Every number in the report is read from results/dem/; nothing is typed.

    /usr/bin/python3 scripts/dem/report.py [CAMPAIGN] [--results results/dem]
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import os
import platform
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import analyse  # noqa: E402
import campaign as campaign_file  # noqa: E402
import steady  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def _steady_rows(results: Path) -> list[dict]:
    path = results / "steady.csv"
    if not path.exists():
        return []
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def _num(row, key):
    try:
        return float(row[key])
    except (KeyError, ValueError, TypeError):
        return math.nan


def fig_bed(results: Path, runs: dict, out: Path) -> str | None:
    """Grains of a slice through the drive's axis mid-run, coloured by speed, with the drive's outline."""
    pick = [(m, d, name) for m, d in runs.values() for name in ("snapshot", "snapshot_end")
            if m["kind"] == "screw" and (d / f"{name}.csv").exists()]
    if not pick:
        return None
    pick.sort(key=lambda md: (md[0]["group"] != "main", md[0]["id"], md[2]))
    meta, d, name = pick[0]
    with open(d / f"{name}.csv") as f:
        rows = [line for line in f if not line.startswith("#")]
    names = rows[0].strip().split(",")
    data = np.loadtxt(rows[1:], delimiter=",", ndmin=2)
    col = {n: data[:, k] for k, n in enumerate(names)}
    speed = np.sqrt(col["vx"] ** 2 + col["vy"] ** 2 + col["vz"] ** 2)
    fig, ax = plt.subplots(figsize=(9, 3.4))
    from matplotlib.collections import EllipseCollection
    diam = 2e3 * col["radius"]
    sc = EllipseCollection(diam, diam, np.zeros_like(diam), units="xy", offsets=np.c_[col["x"], col["z"]] * 1e3,
                           offset_transform=ax.transData, cmap="viridis", edgecolors="none")
    sc.set_array(speed * 1e3)
    sc.set_clim(0, np.percentile(speed * 1e3, 99))
    ax.add_collection(sc)
    ax.set_xlim(meta["box"][0][0] * 1e3, meta["box"][0][1] * 1e3)
    ax.set_ylim(0, (meta["surface"] + 2 * meta["tip_radius"]) * 1e3)
    ax.axhline(meta["surface"] * 1e3, color="0.5", lw=0.8, ls="--", label="bed surface before the run")
    ax.set_aspect("equal")
    ax.set_xlabel("x along the travel [mm]")
    ax.set_ylabel("z [mm]")
    ax.set_title(f"{meta['id']}: grains within 1.5 d of the axis plane, "
                 f"{'a quarter into the run' if name == 'snapshot' else 'at its end'}", fontsize=10)
    fig.colorbar(sc, ax=ax, label="grain speed [mm/s]", shrink=0.8)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)
    return meta["id"]


def fig_bevameter(results: Path, camp, out: Path) -> list[str]:
    """Plate pressure against sinkage and shear stress against displacement, with the fitted curves."""
    mats = [m for m in camp.materials if (results / m / "sinkage.csv").exists()]
    if not mats:
        return []
    fig, axes = plt.subplots(len(mats), 2, figsize=(10, 3.6 * len(mats)), squeeze=False)
    for row, mname in enumerate(mats):
        fit_path = results / mname / "fit.json"
        fj = json.loads(fit_path.read_text()) if fit_path.exists() else {}
        ax = axes[row][0]
        data = _read_csv(results / mname / "sinkage.csv")
        for b in sorted({float(r["plate_width [mm]"]) for r in data}):
            pts = [(float(r["sinkage [mm]"]), float(r["pressure [kPa]"])) for r in data if float(r["plate_width [mm]"]) == b]
            z, p = np.array(pts).T
            line, = ax.plot(z, p, "o", ms=3, label=f"DEM plate b = {b:g} mm")
            if fj.get("sinkage"):
                s = fj["sinkage"]
                n, kc, kp = (s[k]["value"] for k in ("bekker_n", "bekker_k_c", "bekker_k_phi"))
                zz = np.linspace(0, z.max(), 100)
                ax.plot(zz, (kc / (b / 1e3) + kp) * (zz / 1e3) ** n / 1e3, "-", color=line.get_color(), lw=1,
                        label=f"Bekker fit, b = {b:g} mm")
        ax.set_xlabel("sinkage z [mm]")
        ax.set_ylabel("pressure [kPa]")
        ax.set_title(f"{mname}: plate sinkage (strip plates)", fontsize=10)
        ax.legend(fontsize=7)
        ax = axes[row][1]
        if not (results / mname / "shear.csv").exists():
            ax.text(0.5, 0.5, "no shear tests finished yet", ha="center", va="center", transform=ax.transAxes)
            ax.set_axis_off()
            continue
        data = _read_csv(results / mname / "shear.csv")
        for sigma in sorted({float(r["normal_pressure [kPa]"]) for r in data}):
            pts = [(float(r["displacement [mm]"]), float(r["shear_stress [kPa]"])) for r in data
                   if float(r["normal_pressure [kPa]"]) == sigma]
            j, tau = np.array(pts).T
            line, = ax.plot(j, tau, "o", ms=3, label=f"DEM, sigma = {sigma:g} kPa")
            if fj.get("shear"):
                s = fj["shear"]
                c, phi, k = s["cohesion_pa"]["value"], s["friction_angle_rad"]["value"], \
                    s["shear_deformation_modulus_m"]["value"]
                jj = np.linspace(0, j.max(), 100)
                ax.plot(jj, (c + sigma * 1e3 * math.tan(phi)) * (1 - np.exp(-jj / 1e3 / k)) / 1e3, "-",
                        color=line.get_color(), lw=1)
        ax.set_xlabel("shear displacement j [mm]")
        ax.set_ylabel("shear stress [kPa]")
        ax.set_title(f"{mname}: shear box (lines: the fit)", fontsize=10)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)
    return mats


def _read_csv(path: Path) -> list[dict]:
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def fig_slip_curves(rows: list[dict], out: Path) -> bool:
    """Net thrust and torque against the measured slip, per material, geometry and load (bars: 2 SE)."""
    main = [r for r in rows if r["group"] == "main" and r["mode"] == "slip" and r["status"] in ("steady", "sinking")]
    if not main:
        return False
    mats = sorted({r["material"] for r in main})
    fig, axes = plt.subplots(len(mats), 2, figsize=(10, 3.6 * len(mats)), squeeze=False)
    for i, mname in enumerate(mats):
        for (g, w) in sorted({(r["geometry"], r["load_N"]) for r in main if r["material"] == mname}):
            sel = sorted([r for r in main if r["material"] == mname and r["geometry"] == g and r["load_N"] == w],
                         key=lambda r: _num(r, "slip"))
            x = [_num(r, "slip") for r in sel]
            for ax, key, se in ((axes[i][0], "thrust_N", "thrust_se_N"), (axes[i][1], "torque_Nm", "torque_se_Nm")):
                ax.errorbar(x, [_num(r, key) for r in sel], yerr=[2 * _num(r, se) for r in sel], marker="o",
                            ms=4, capsize=2, label=f"{g}, W = {float(w):g} N" + (" (held out)" if sel[0]["held_out"] == "True" else ""))
        axes[i][0].axhline(0, color="0.6", lw=0.6)
        axes[i][0].set_ylabel("net thrust [N]")
        axes[i][1].set_ylabel("torque on the drive [N m]")
        for ax in axes[i]:
            ax.set_xlabel("measured slip i [-]")
            ax.set_title(mname)
            ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)
    return True


def fig_sinkage(rows: list[dict], out: Path) -> bool:
    main = [r for r in rows if r["group"] == "main" and r["mode"] == "slip" and r["status"] in ("steady", "sinking")]
    if not main:
        return False
    fig, ax = plt.subplots(figsize=(6, 4))
    for key in sorted({(r["material"], r["geometry"], r["slip_set"]) for r in main}):
        sel = sorted([r for r in main if (r["material"], r["geometry"], r["slip_set"]) == key], key=lambda r: float(r["load_N"]))
        ax.errorbar([float(r["load_N"]) for r in sel], [_num(r, "sinkage_mm") for r in sel],
                    yerr=[2 * _num(r, "sinkage_se_mm") for r in sel], marker="o", ms=4, capsize=2,
                    label=f"{key[0]} {key[1]} i = {key[2]}")
    ax.set_xlabel("vertical load W per drive [N]")
    ax.set_ylabel("steady sinkage of the ballast [mm]")
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)
    return True


def fig_series(runs: dict, rows: list[dict], out: Path) -> str | None:
    """The time series of one run (the seed case if finished) with its steady window shaded."""
    candidates = [r for r in rows if r["window_s"]] or rows
    if not candidates:
        return None
    row = candidates[0]
    meta, d = runs[row["id"]]
    s = analyse.load_series(d)
    fig, axes = plt.subplots(4, 1, figsize=(8, 8), sharex=True)
    sink = (meta["surface"] - (s["z"] - meta["ballast_radius"])) * 1e3
    for ax, y, label in ((axes[0], s["fx"], "net thrust Fx [N]"), (axes[1], -s["tx"], "torque [N m]"),
                         (axes[2], s["fz"], "vertical force Fz [N]"), (axes[3], sink, "sinkage [mm]")):
        ax.plot(s["t"], y, lw=0.6)
        ax.set_ylabel(label, fontsize=8)
        if row["window_s"]:
            a, b = (float(v) for v in row["window_s"].split("-"))
            ax.axvspan(a, b, color="C1", alpha=0.15)
    axes[2].axhline(meta["load"], color="k", lw=0.8, ls="--", label="servo target W")
    axes[2].legend(fontsize=7)
    axes[3].set_xlabel("time [s]")
    axes[0].set_title(f"{row['id']}: status {row['status']} (shaded: the steady window)")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return row["id"]


def _fmt(v, digits=3):
    return "" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{digits}g}"


def write_report(camp, results: Path, runs: dict, rows: list[dict], figures: dict) -> None:
    metas = [m for m, _ in runs.values()]
    wall = sum(m["wall_seconds"] for m in metas)
    cpu = sum(m.get("cpu_seconds", 0) for m in metas)
    lines = ["# DEM test rig: virtual bevameter and virtual screw runs", "",
             "Made by `/usr/bin/python3 scripts/dem/run_campaign.py` (docs/dem.md) from "
             f"`problems/dem/campaign.yaml` (sha256 `{camp.sha256[:16]}`); every number below is read from "
             "results/dem/. Engine: " + (metas[0]["engine"] if metas else "none yet") + ".", "",
             f"Machine: {platform.machine()}, {os.cpu_count()} cores, {platform.system()} "
             f"{platform.release()}. Finished runs: {len(runs)} of {len(camp.runs)}; their engine time "
             f"{wall / 3600:.2f} h of wall clock ({cpu / 3600:.2f} CPU hours), two runs side by side.", ""]
    if len(runs) < len(camp.runs):
        todo = [r.id for r in camp.runs if r.id not in runs]
        lines += [f"**The campaign is not complete**: {len(todo)} runs are still to run (the same command "
                  "resumes it), so the tables below hold what has finished.", ""]
    lines += ["## Beds", "", "| bed | grains | surface [mm] | bulk density [kg/m^3] | porosity | dt [s] | "
              "largest dt / Rayleigh time | wall [s] |", "|---|---|---|---|---|---|---|---|"]
    for m in sorted(metas, key=lambda m: m["id"]):
        if m["kind"] == "bed":
            st = m["state"]
            lines.append(f"| {m['id']} | {m['grains']} | {st['surface'] * 1e3:.2f} | {st['bulk_density']:.0f} | "
                         f"{st['porosity']:.3f} | {m['dt']:.3g} | {m['rayleigh_fraction_max']:.3f} | "
                         f"{m['wall_seconds']:.0f} |")
    lines += ["", "## Virtual bevameter", ""]
    if figures.get("bevameter"):
        lines += ["![bevameter](bevameter.png)", ""]
    for mname in camp.materials:
        fit = results / mname / "fit.json"
        if fit.exists():
            fj = json.loads(fit.read_text())
            s, h = fj["sinkage"], fj["shear"]
            lines += [f"**{mname}** (fit-substrate, `{mname}/dem_{mname}.yaml`): n = {_fmt(s['bekker_n']['value'])} "
                      f"± {_fmt(s['bekker_n']['se'])}, k_c = {_fmt(s['bekker_k_c']['value'])} ± "
                      f"{_fmt(s['bekker_k_c']['se'])} N/m^(n+1), k_phi = {_fmt(s['bekker_k_phi']['value'])} ± "
                      f"{_fmt(s['bekker_k_phi']['se'])} N/m^(n+2), c = {_fmt(h['cohesion_pa']['value'])} ± "
                      f"{_fmt(h['cohesion_pa']['se'])} Pa, phi = {_fmt(math.degrees(h['friction_angle_rad']['value']))} "
                      f"deg, K = {_fmt(h['shear_deformation_modulus_m']['value'] * 1e3)} mm; plate fit R^2 "
                      f"{_fmt(s['r_squared'], 4)}.", ""]
        bev = results / "bevameter.json"
        if bev.exists():
            info = json.loads(bev.read_text()).get(mname, {})
            if "mu_drive" in info:
                lines += [f"Interface (wall material over {mname}): mu_drive = {info['mu_drive']:.3f} "
                          f"(`{mname}/interface.csv`).", ""]
    lines += ["## Screw runs", ""]
    if figures.get("bed"):
        lines += [f"![bed](bed.png)", "", f"The bed during `{figures['bed']}`.", ""]
    for key, text in (("slip", "![thrust and torque against slip](slip_curves.png)"),
                      ("sinkage", "![sinkage against load](sinkage.png)")):
        if figures.get(key):
            lines += [text, ""]
    if figures.get("series"):
        lines += ["![time series](series.png)", "", f"Time series of `{figures['series']}`.", ""]
    lines += ["| run | status | revs | slip | thrust [N] | torque [N m] | sinkage [mm] | Fz/W - 1 | lateral [N] |",
              "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        def pm(k, se):
            v, e = _num(r, k), _num(r, se)
            return "" if math.isnan(v) else f"{v:.3g} ± {e:.2g}"
        lines.append(f"| {r['id']}{' (held out)' if r['held_out'] == 'True' else ''} | {r['status']} | "
                     f"{r['revolutions']} | {pm('slip', 'slip_se')} | {pm('thrust_N', 'thrust_se_N')} | "
                     f"{pm('torque_Nm', 'torque_se_Nm')} | {pm('sinkage_mm', 'sinkage_se_mm')} | "
                     f"{_fmt(_num(r, 'fz_rel_error'), 2)} | {pm('lateral_N', 'lateral_se_N')} |")
    servo = [abs(_num(r, "fz_rel_error")) for r in rows if r["window_s"]]
    if servo:
        lines += ["", f"Servo accuracy: the steady mean of the vertical force is within {max(servo) * 100:.2f} % "
                  f"of W on every averaged run (median {np.median(servo) * 100:.2f} %).", ""]
    lines += _scatter_and_convergence(camp, rows)
    (results / "REPORT.md").write_text("\n".join(lines) + "\n")


def _scatter_and_convergence(camp, rows: list[dict]) -> list[str]:
    sc = camp.raw["seeds"]["case"]
    base = [r for r in rows if r["material"] == sc["material"] and r["geometry"] == sc["geometry"]
            and float(r["load_N"]) == sc["load"] and r["mode"] == "slip" and r["slip_set"] and
            float(r["slip_set"]) == sc["slip"] and r["group"] in ("main", "seed") and r["window_s"]]
    out = ["## Seed scatter and convergence", ""]
    if len(base) < 2:
        return out + ["The seed-scatter runs have not all finished.", ""]
    keys = [("thrust_N", "thrust"), ("torque_Nm", "torque"), ("sinkage_mm", "sinkage")]
    out += ["| quantity | mean over seeds | sd over seeds | relative sd |", "|---|---|---|---|"]
    ref = {}
    for k, name in keys:
        v = np.array([_num(r, k) for r in base])
        ref[k] = (v.mean(), v.std(ddof=1))
        out.append(f"| {name} | {v.mean():.4g} | {v.std(ddof=1):.3g} | {v.std(ddof=1) / abs(v.mean()):.3f} |")
    conv = [r for r in rows if r["group"] == "convergence" and r["window_s"]]
    if conv:
        out += ["", "| change | " + " | ".join(f"{n}: relative change (seed sd)" for _, n in keys) + " |",
                "|---|" + "---|" * len(keys)]
        for r in conv:
            cells = []
            for k, _ in keys:
                m, sd = ref[k]
                cells.append(f"{(_num(r, k) - m) / abs(m):+.3f} ({sd / abs(m):.3f})")
            out.append(f"| {r['id'].split('-')[1]} | " + " | ".join(cells) + " |")
    return out + [""]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("campaign", nargs="?", default=str(ROOT / "problems/dem/campaign.yaml"))
    p.add_argument("--results", default=str(ROOT / "results/dem"))
    a = p.parse_args(argv)
    camp = campaign_file.load(a.campaign, check_engine=False)
    results = Path(a.results)
    runs = analyse.finished_runs(results, camp)
    rows = _steady_rows(results)
    figures = {"bed": fig_bed(results, runs, results / "bed.png"),
               "bevameter": fig_bevameter(results, camp, results / "bevameter.png"),
               "slip": fig_slip_curves(rows, results / "slip_curves.png"),
               "sinkage": fig_sinkage(rows, results / "sinkage.png"),
               "series": fig_series(runs, rows, results / "series.png")}
    write_report(camp, results, runs, rows, figures)
    print(f"report: {results / 'REPORT.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
