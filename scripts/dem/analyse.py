#!/usr/bin/python3
"""Reduce the DEM campaign's finished runs (results/dem/runs/) to what screwprop reads and what the report
shows:

- per material, the virtual bevameter in exactly the CSV formats of `screwprop fit-substrate`
  (results/dem/<material>/sinkage.csv, shear.csv), the interface friction (interface.csv), the fitted
  substrate file written by fit-substrate (<material>/dem_<material>.yaml, fit.json);
- one problem file per DEM geometry and load (results/dem/problems/), so `check`, `payload` and `traction`
  predict every DEM run as they are;
- the steady values of every screw run with their standard errors (results/dem/steady.csv).

    /usr/bin/python3 scripts/dem/analyse.py [CAMPAIGN] [--results results/dem] [--screwprop build/release/bin/screwprop]
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np

import campaign as campaign_file
import steady

ROOT = Path(__file__).resolve().parents[2]
G = 9.81


def load_series(run_dir: Path) -> dict[str, np.ndarray]:
    path = run_dir / "series.csv"
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    names = lines[0].strip().split(",")
    data = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    return {n: data[:, k] for k, n in enumerate(names)}


def load_meta(run_dir: Path) -> dict:
    with open(run_dir / "meta.json") as f:
        return json.load(f)


def finished_runs(results: Path, camp, work: Path | None = None) -> dict[str, tuple[dict, Path]]:
    """The planned runs whose results are those of the deck and meshes the campaign makes now: a run left from
    an earlier form of its deck (its input hash differs) is left out, and said so."""
    import engine
    paths = engine.Paths(results, work or ROOT / ".dem-work")
    out, stale = {}, []
    for r in camp.runs:
        d = results / "runs" / r.id
        if not (d / "meta.json").exists():
            continue
        meta = load_meta(d)
        if r.kind != "bed" and r.needs[0] not in out:
            stale.append(r.id)          # its bed is not (or no longer) finished
            continue
        try:
            deck, files, _ = engine.prepare(camp, r, paths)
        except (FileNotFoundError, KeyError):
            stale.append(r.id)
            continue
        version = meta.get("engine", "").removeprefix("LIGGGHTS ")
        if meta.get("input_sha256") != engine.input_hash(deck, files, version):
            stale.append(r.id)
            continue
        out[r.id] = (meta, d)
    if stale:
        print(f"analyse: {len(stale)} runs left out, their results not of today's decks: {', '.join(stale[:4])}"
              f"{' ...' if len(stale) > 4 else ''}", file=sys.stderr)
    return out


# ---- virtual bevameter --------------------------------------------------------------------------------------
def plate_curve(meta: dict, s: dict, points: int = 40) -> tuple[np.ndarray, np.ndarray]:
    """Sinkage below the bed's mean surface and the plate pressure, resampled at `points` even sinkages."""
    width = meta["width"]
    length = meta["box"][1][1] - meta["box"][1][0]
    z = meta["surface"] - s["zplate"]
    p = s["fz"] / (width * length)
    keep = z > 0
    z, p = z[keep], p[keep]
    grid = np.linspace(z.max() / points, z.max(), points)
    # the mean pressure over each sinkage step: DEM forces fluctuate from grain to grain
    edges = np.concatenate([[0.0], grid])
    idx = np.clip(np.searchsorted(edges, z, side="right") - 1, 0, points - 1)
    sums = np.bincount(idx, weights=p, minlength=points)
    counts = np.bincount(idx, minlength=points)
    return grid[counts > 0], np.maximum(sums[counts > 0] / counts[counts > 0], 0.0)


def shear_curve(meta: dict, s: dict, points: int = 40) -> tuple[np.ndarray, np.ndarray]:
    j = s["xtop"] - s["xtop"][0]
    tau = np.abs(s["fx"]) / meta["area"]
    grid = np.linspace(0.0, j.max(), points + 1)
    idx = np.clip(np.searchsorted(grid, j, side="right") - 1, 0, points - 1)
    sums = np.bincount(idx, weights=tau, minlength=points)
    counts = np.bincount(idx, minlength=points)
    centres = 0.5 * (grid[1:] + grid[:-1])
    ok = counts > 0
    return np.concatenate([[0.0], centres[ok]]), np.concatenate([[0.0], sums[ok] / counts[ok]])


def interface_friction(meta: dict, s: dict) -> tuple[float, float, float]:
    """Normal and shear stress on the wall plate over the second half of the drag, and their ratio."""
    half = len(s["t"]) // 2
    area = meta["area"]
    normal = meta["pressure"] + float(np.mean(s["msoil"][half:])) * G / area
    shear = float(np.mean(np.abs(s["fx"][half:]))) / area
    return normal, shear, shear / normal


def _write_curves(path: Path, header: str, columns: list, runs: list, curve, labels, x_scale: float,
                  y_scale: float) -> None:
    """One CSV of fit-substrate's formats: per run, its label cells and its (x, y) curve in the columns' units."""
    with open(path, "w", newline="") as f:
        f.write(f"{header} (scripts/dem/analyse.py)\n")
        w = csv.writer(f)
        w.writerow(columns)
        for meta, d in runs:
            xs, ys = curve(meta, load_series(d))
            for x, y in zip(xs, ys):
                w.writerow([*labels(meta), f"{x * x_scale:.4f}", f"{y * y_scale:.5f}"])


def write_bevameter(camp, runs, results: Path) -> dict[str, dict]:
    out = {}
    for mname in camp.materials:
        folder = results / mname
        folder.mkdir(parents=True, exist_ok=True)
        plates = [(meta, d) for rid, (meta, d) in runs.items() if meta["kind"] == "plate" and meta["material"] == mname]
        shears = [(meta, d) for rid, (meta, d) in runs.items() if meta["kind"] == "shear" and meta["material"] == mname]
        faces = [(meta, d) for rid, (meta, d) in runs.items() if meta["kind"] == "interface" and meta["material"] == mname]
        info = {"plates": len(plates), "shears": len(shears), "interfaces": len(faces)}
        header = f"# DEM virtual bevameter, material {mname}: campaign sha256 {camp.sha256[:16]}"
        if plates:
            _write_curves(folder / "sinkage.csv", header, ["test", "plate_width [mm]", "sinkage [mm]", "pressure [kPa]"],
                          sorted(plates, key=lambda x: x[0]["width"]), plate_curve,
                          lambda meta: (f"plate_b{meta['width'] * 1e3:g}mm", f"{meta['width'] * 1e3:g}"), 1e3, 1e-3)
        if shears:
            _write_curves(folder / "shear.csv", header,
                          ["test", "normal_pressure [kPa]", "displacement [mm]", "shear_stress [kPa]"],
                          sorted(shears, key=lambda x: x[0]["pressure"]), shear_curve,
                          lambda meta: (f"shear_p{meta['pressure'] / 1e3:g}kPa", f"{meta['pressure'] / 1e3:g}"), 1e3, 1e-3)
        if faces:
            rows = [interface_friction(meta, load_series(d)) for meta, d in sorted(faces, key=lambda x: x[0]["pressure"])]
            sn, st = np.array([r[0] for r in rows]), np.array([r[1] for r in rows])
            mu = float(np.dot(sn, st) / np.dot(sn, sn))               # a line through the origin
            with open(folder / "interface.csv", "w", newline="") as f:
                f.write(f"{header}: wall-material plate dragged over the bed (mu_drive = {mu:.4f}, a line through "
                        "the origin)\n")
                w = csv.writer(f)
                w.writerow(["normal_stress [kPa]", "shear_stress [kPa]", "ratio [-]"])
                for r in rows:
                    w.writerow([f"{r[0] / 1e3:.5f}", f"{r[1] / 1e3:.5f}", f"{r[2]:.5f}"])
            info["mu_drive"] = mu
        out[mname] = info
    return out


def fit_substrates(camp, runs, results: Path, screwprop: Path, bevameter: dict) -> None:
    for mname, info in bevameter.items():
        folder = results / mname
        if not (info["plates"] >= 2 and info["shears"] >= 2):
            continue
        bed = next((meta for meta, _ in runs.values() if meta["kind"] == "bed" and meta["material"] == mname
                    and meta["bed"] == "plate"), None)
        density = bed["state"]["bulk_density"] if bed else camp.materials[mname].density * 0.6
        cmd = [str(screwprop), "fit-substrate", "--sinkage", str(folder / "sinkage.csv"), "--shear",
               str(folder / "shear.csv"), "--name", f"dem_{mname}", "--density", f"{density:.1f}",
               "--out", str(folder / f"dem_{mname}.yaml"), "--json-out", str(folder / "fit.json"),
               "--shear-model", "auto"]   # a dense bed's shear curves may peak and soften (docs/model.md 9.8)
        if not screwprop.exists():
            print(f"analyse: {screwprop} not found (build it: cmake --preset release && cmake --build --preset "
                  "release): no substrate fitted", file=sys.stderr)
            info["fit_exit"] = None
            continue
        res = subprocess.run(cmd, capture_output=True, text=True)
        (folder / "fit.txt").write_text(res.stdout + res.stderr)
        if res.returncode != 0:
            print(f"analyse: fit-substrate failed for {mname}: {res.stderr.strip()}", file=sys.stderr)
        info["fit_exit"] = res.returncode
        info["density"] = density


def write_problems(camp, results: Path, bevameter: dict) -> list[Path]:
    """A screwprop problem file per material, DEM geometry and load: the drive as the DEM had it, the rover
    reduced to one drive's load (payload 0, drive mass W/g, so W = m_HD g), the fitted substrate, the interface
    friction as mu_drive and tan(phi) of the fit as mu_substrate, and the whole terramechanics tier on."""
    folder = results / "problems"
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    sr = camp.raw["screw_runs"]
    for mname, info in bevameter.items():
        sub = results / mname / f"dem_{mname}.yaml"
        fit = results / mname / "fit.json"
        if not sub.exists() or "mu_drive" not in info:
            continue
        with open(fit) as f:
            fj = json.load(f)
        phi = _fitted(fj, "shear", "friction_angle_rad")
        mu_sub = math.tan(phi) if phi is not None else 0.5
        cases = [(g, w, 0.0) for g in camp.drives for w in sr["loads"]]
        cases += [(sr["pull_geometry"], sr["pull_load"], dp) for dp in sr["drawbar_pulls"] if dp > 0]
        for gname, load, dp in cases:
            g = camp.drives[gname]
            name = f"dem_{mname}_{gname}_W{load:g}N" + (f"_DP{dp:g}N" if dp else "")
            rel = Path("..") / mname / sub.name
            text = f"""# DEM screw run, predicted by screwprop (scripts/dem/analyse.py; docs/dem.md): material {mname},
# drive {gname}, vertical load {load:g} N per drive{f', drawbar pull {dp:g} N per drive' if dp else ''}.
# The rover is one drive's load: payload 0 and drive mass W/g, so that each drive carries W = m_HD g.
# Substrate fitted from the virtual bevameter only; mu_drive from the interface test; mu_substrate = tan(phi).
name: {name}
substrates: [{rel.as_posix()}]
rover:
  payload: 0 kg
  drawbar_pull: {2 * dp:g} N
drive:
  ballast_diameter: {g.ballast_diameter * 1e3:g} mm
  blade_height: {g.blade_height * 1e3:g} mm
  pitch_length: {g.pitch * 1e3:g} mm
  length: {g.length * 1e3:g} mm
  mass: {load / G:.6g} kg
  sinkage: 5 mm           # not used: model.sinkage = bekker gives it
contact:
  mu_drive: {info['mu_drive']:.4f}
  mu_substrate: {mu_sub:.4f}
model:
  pitch_mode: fixed_length
  sinkage: bekker
  bearing_check: "on"
  motion_resistance: compaction
  traction: janosi
  max_slip: 1
"""
            path = folder / f"{name}.yaml"
            path.write_text(text)
            written.append(path)
    return written


def _fitted(fj: dict, section: str, key: str):
    """A fitted value of fit-substrate's JSON (docs/config.md), or None where the fit has none."""
    entry = fj.get(section, {}).get(key)
    return entry.get("value") if isinstance(entry, dict) else None


# ---- screw runs ---------------------------------------------------------------------------------------------
STEADY_COLUMNS = ["id", "material", "geometry", "load_N", "mode", "slip_set", "pull_set_N", "held_out", "group",
                  "status", "window_s", "revolutions", "slip", "slip_se", "thrust_N", "thrust_se_N", "torque_Nm",
                  "torque_se_Nm", "sinkage_mm", "sinkage_se_mm", "sinkage_rate_mm_per_rev", "fz_N", "fz_rel_error",
                  "lateral_N", "lateral_se_N", "yaw_Nm", "pitch_Nm", "tip_depth_end_mm", "floor_clear_end_mm"]


def screw_steady(meta: dict, s: dict, d_mean: float) -> dict:
    """Steady values of one screw run (docs/dem.md): thrust is the soil's net axial force on the drive, torque
    the soil's moment about the axis (the motor's torque is its opposite), sinkage the ballast's lowest point
    below the bed's mean surface, slip 1 - v/(P w/2 pi) from the measured advance."""
    t = s["t"]
    travelled = s["x"] - meta["x_start"]
    period = 2 * math.pi / meta["omega"]
    sink = meta["surface"] - (s["z"] - meta["ballast_radius"])
    row = {"window_s": "", "revolutions": 0}
    w = steady.window(t, travelled, meta["length"], period)
    tip_depth_end = float(meta["surface"] - (s["z"][-1] - meta["tip_radius"]))
    row["tip_depth_end_mm"] = tip_depth_end * 1e3
    row["floor_clear_end_mm"] = float(s["z"][-1] - meta["tip_radius"] - meta["box"][2][0]) * 1e3
    if w is None:
        # A drive that reached the floor before its window kept sinking: the tier's `buried`, or slip-sinkage,
        # is what it shows, and that is a result to predict, not a failed run.
        if meta.get("stop") == "floor":
            row["status"] = "augered to the floor"
            last = t >= t[-1] - period
            if last.sum() > 2:
                row["sinkage_rate_mm_per_rev"] = float(np.polyfit(t[last], sink[last] * 1e3, 1)[0] * period)
        else:
            row["status"] = "not steady"
        return row
    row["window_s"] = f"{w.start:.3f}-{w.end:.3f}"
    row["revolutions"] = w.batches
    # the advance per revolution from the batch means of x: slip from the measured speed
    xb = steady.batch_means(t, s["x"], w)
    adv = np.diff(xb)
    free = meta["free_speed"] * period
    slips = 1 - adv / free
    row["slip"] = float(np.mean(slips))
    row["slip_se"] = float(np.std(slips, ddof=1) / math.sqrt(len(slips))) if len(slips) > 1 else math.nan
    for key, series, scale in (("thrust_N", s["fx"], 1.0), ("torque_Nm", -s["tx"], 1.0),
                               ("sinkage_mm", sink, 1e3), ("fz_N", s["fz"], 1.0), ("lateral_N", s["fy"], 1.0)):
        e = steady.estimate(t, series * scale, w)
        row[key] = e.mean
        se_key = {"thrust_N": "thrust_se_N", "torque_Nm": "torque_se_Nm", "sinkage_mm": "sinkage_se_mm",
                  "lateral_N": "lateral_se_N"}.get(key)
        if se_key:
            row[se_key] = e.se
    row["yaw_Nm"] = steady.estimate(t, s["tz"], w).mean
    row["pitch_Nm"] = steady.estimate(t, s["ty"], w).mean
    row["fz_rel_error"] = row["fz_N"] / meta["load"] - 1.0
    slope, slope_se = steady.trend_per_batch(t, sink * 1e3, w)
    row["sinkage_rate_mm_per_rev"] = slope
    # still digging: the sinkage rises by more than a tenth of a grain per revolution, beyond its noise
    if slope > max(0.1 * d_mean * 1e3, 3 * slope_se):
        row["status"] = "sinking"
    else:
        tslope, tse = steady.trend_per_batch(t, s["fx"], w)
        scale = max(abs(row["thrust_N"]), 0.05 * meta["load"])
        row["status"] = "not steady" if (abs(tslope) > 3 * tse and abs(tslope) * w.batches > 0.2 * scale) else "steady"
    return row


def write_steady(camp, runs, results: Path) -> list[dict]:
    rows = []
    for r in camp.runs:
        if r.kind not in ("screw", "pull") or r.id not in runs:
            continue
        meta, d = runs[r.id]
        m = r.spec["material"]
        row = {"id": r.id, "material": meta["material"], "geometry": meta["geometry"], "load_N": meta["load"],
               "mode": "slip" if r.kind == "screw" else "pull", "slip_set": meta.get("slip"),
               "pull_set_N": meta.get("pull"), "held_out": r.held_out, "group": r.group}
        row.update(screw_steady(meta, load_series(d), m.d_mean))
        rows.append(row)
    with open(results / "steady.csv", "w", newline="") as f:
        f.write(f"# steady values of the DEM screw runs (scripts/dem/analyse.py); campaign sha256 {camp.sha256[:16]}\n")
        w = csv.DictWriter(f, fieldnames=STEADY_COLUMNS, extrasaction="ignore")
        w.writeheader()
        for row in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else ("" if v is None else v)) for k, v in row.items()})
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("campaign", nargs="?", default=str(ROOT / "problems/dem/campaign.yaml"))
    p.add_argument("--results", default=str(ROOT / "results/dem"))
    p.add_argument("--screwprop", default=str(ROOT / "build/release/bin/screwprop"))
    p.add_argument("--no-report", action="store_true")
    a = p.parse_args(argv)
    try:
        camp = campaign_file.load(a.campaign, check_engine=False)
    except campaign_file.CampaignError as e:
        print(f"analyse: {e}", file=sys.stderr)
        return 2
    results = Path(a.results)
    runs = finished_runs(results, camp)
    bev = write_bevameter(camp, runs, results)
    fit_substrates(camp, runs, results, Path(a.screwprop), bev)
    problems = write_problems(camp, results, bev)
    rows = write_steady(camp, runs, results)
    with open(results / "bevameter.json", "w") as f:
        json.dump(bev, f, indent=1, sort_keys=True)
    print(f"analyse: {len(runs)} finished runs, {len(rows)} screw runs reduced, {len(problems)} problem files")
    if not a.no_report:
        import report
        report.main([a.campaign, "--results", str(results)])
    return 0


if __name__ == "__main__":
    sys.exit(main())
