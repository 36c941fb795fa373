"""One DEM run from the campaign's plan to its committed outputs: the deck and meshes written into a scratch
folder, LIGGGHTS run there, and what the run measured copied into results/dem/runs/<id>/ in one rename.

A run is finished when its folder under results/dem/runs/ holds a meta.json whose input hash is that of the
deck and meshes it would run now; a killed run leaves only its scratch folder, which the next attempt wipes.
Restart files and dumps stay in the scratch folder (.dem-work/, not committed)."""
from __future__ import annotations

import hashlib
import json
import math
import os
import re
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np

import decks
from bed import bed_state, read_dump
from campaign import Campaign, Run, timestep
from drive_mesh import DriveGeometry, drive_triangles, grouser_plate_triangles, write_stl

_PERIODIC = {"plate": "y", "shear": "xy", "screw": ""}


def engine_version(executable: str) -> str:
    import tempfile
    with tempfile.TemporaryDirectory() as scratch:      # even -h writes log.liggghts into the working folder
        out = subprocess.run([executable, "-h"], capture_output=True, text=True, stdin=subprocess.DEVNULL, cwd=scratch)
    match = re.search(r"LIGGGHTS \(Version ([^,]+)", out.stdout)
    return match.group(1) if match else "unknown"


class Paths:
    def __init__(self, results: Path, work: Path):
        self.results, self.work = results, work

    def out(self, run_id: str) -> Path:
        return self.results / "runs" / run_id

    def scratch(self, run_id: str) -> Path:
        return self.work / run_id


def bed_box(camp: Campaign, run: Run) -> tuple:
    """The box a bed is poured in: high enough for the loose fill and for the tallest drive above it."""
    spec = run.spec
    m, size = spec["material"], spec["size"]
    fill_top = decks.fill_height(size["depth"], camp.raw["pour"]["packing_at_insertion"], m) + 2 * m.d_mean
    top = size["depth"] + 4 * m.d_mean
    if spec["bed"] == "screw":
        top += 2 * max(g.tip_radius for g in camp.drives.values())
    return ((0.0, size["length"]), (0.0, size["width"]), (0.0, max(fill_top, top)))


def _bed_meta(paths: Paths, camp: Campaign, bed_id: str) -> dict:
    with open(paths.out(bed_id) / "meta.json") as f:
        return json.load(f)


def prepare(camp: Campaign, run: Run, paths: Paths) -> tuple[str, dict, dict]:
    """The run's deck, the extra files it reads (name -> text) and what the report needs to know of it."""
    c = camp.raw
    m: decks.Material = run.spec["material"]
    dt = timestep(camp, m)
    chk = c["timestep"]["check_fraction_max"]
    info: dict = {"dt": dt, "material": m.name}
    files: dict[str, str] = {}
    if run.kind == "bed":
        box = bed_box(camp, run)
        kind = run.spec["bed"]
        deck = decks.pour_deck(m, camp.wall, box, _PERIODIC[kind], run.spec["size"]["depth"], dt, chk,
                               c["pour"]["packing_at_insertion"], c["pour"]["settle_time"], run.spec["seed"],
                               "bed.restart", "bed.dump", c["pour"]["settle_velocity"])
        info.update(box=box, periodic=_PERIODIC[kind], seed=run.spec["seed"], bed=kind,
                    steps=int(1.5 * round(c["pour"]["settle_time"] / dt)))
        return deck, files, info
    bed_id = run.needs[0]
    bed = _bed_meta(paths, camp, bed_id)
    box = tuple(tuple(b) for b in bed["box"])
    surface = box[2][0] + bed["state"]["surface"]
    restart = f"../{bed_id}/bed.restart"        # relative: a run's deck does not depend on where the work folder is
    every = max(1, int(round(c["screw_runs"]["print_interval"] / dt)))
    info.update(bed=bed_id, seed=bed["seed"], surface=surface, box=box)
    bev = c["bevameter"]
    if run.kind == "plate":
        b = run.spec["width"]
        files["plate.stl"] = _stl_text(grouser_plate_triangles(b, box[1][1] - box[1][0]))
        depth = bev["press_to"] * b
        deck = decks.plate_deck(m, camp.wall, box, dt, chk, restart, surface, b, depth, bev["press_speed"],
                                max(1, every // 2))
        info.update(width=b, steps=int(math.ceil(depth / bev["press_speed"] / dt)))
    elif run.kind in ("shear", "interface"):
        p = run.spec["pressure"]
        deck = decks.shear_deck(m, camp.wall, box, dt, chk, restart, surface, p, bev["shear_displacement"],
                                bev["shear_speed"], max(1, every // 2), run.kind == "interface")
        info.update(pressure=p, area=(box[0][1] - box[0][0]) * (box[1][1] - box[1][0]),
                    steps=int(math.ceil(bev["shear_displacement"] / bev["shear_speed"] / dt)))
    else:
        deck, more = _screw(camp, run, m, dt, chk, restart, box, surface, every)
        info.update(more)
        g = camp.drives[run.spec["geometry"]]
        t = drive_triangles(g)
        files["drive.stl"] = _stl_text(np.concatenate([t["ballast"], t["blade"]]))
    return deck, files, info


def _screw(camp, run, m, dt, chk, restart, box, surface, every):
    sr, rules = camp.raw["screw_runs"], camp.raw["geometry_rules"]
    g: DriveGeometry = camp.drives[run.spec["geometry"]]
    r = g.tip_radius
    omega = run.spec["rate"]
    free_speed = g.pitch * omega / (2 * math.pi)
    x_start = box[0][0] + rules["wall_clearance_tip_radii"] * r + m.d_mean
    x_stop = box[0][1] - rules["wall_clearance_tip_radii"] * r - g.length
    z_axis = surface + r + 0.5 * m.d_mean
    y_axis = 0.5 * (box[1][0] + box[1][1])
    n_rev = sr["travel_revolutions"]
    if run.kind == "screw":
        v = (1 - run.spec["slip"]) * free_speed
        axial = {"mode": "slip", "speed": v}
        duration = (g.length + n_rev * (1 - run.spec["slip"]) * g.pitch) / v
    else:
        axial = {"mode": "pull", "free_speed": free_speed, "gain": sr["pull_gain"], "pull": run.spec["pull"],
                 "vmax": 2 * free_speed, "integral_gain": 0.4 * sr["pull_gain"]}
        duration = g.length / (0.5 * free_speed) + n_rev * 2 * math.pi / omega
    steps = int(math.ceil(1.02 * duration / dt))
    deck = decks.screw_deck(m, camp.wall, box, dt, chk, restart, x_start, y_axis, z_axis, omega, run.spec["load"],
                            axial, sr["servo_gain"], sr["servo_speed_max"], steps, every, x_stop,
                            box[2][0] + r + 0.5 * m.d_mean)
    return deck, {"steps": steps, "x_start": x_start, "x_stop": x_stop, "z_axis0": z_axis, "omega": omega,
                  "free_speed": free_speed, "load": run.spec["load"], "geometry": run.spec["geometry"],
                  "slip": run.spec.get("slip"), "pull": run.spec.get("pull"), "ballast_radius": g.ballast_radius,
                  "tip_radius": r, "pitch": g.pitch, "length": g.length}


def _stl_text(tris) -> str:
    import io
    import tempfile
    with tempfile.NamedTemporaryFile("w+", suffix=".stl", delete=True) as f:
        write_stl(f.name, tris)
        return Path(f.name).read_text()


def input_hash(deck: str, files: dict, version: str) -> str:
    h = hashlib.sha256(version.encode())
    for name, text in [("deck", deck)] + sorted(files.items()):
        h.update(name.encode() + b"\0" + text.encode() + b"\0")
    return h.hexdigest()


def is_finished(paths: Paths, run: Run, expected_hash: str | None = None) -> bool:
    meta = paths.out(run.id) / "meta.json"
    if not meta.exists():
        return False
    if expected_hash is None:
        return True
    with open(meta) as f:
        return json.load(f).get("input_sha256") == expected_hash


def bed_restart_ready(paths: Paths, bed_id: str) -> bool:
    return (paths.scratch(bed_id) / "bed.restart").exists()


def execute(camp: Campaign, run: Run, paths: Paths, version: str, stop_flag=None) -> dict:
    """Run one engine job to completion and copy its outputs; returns its meta. Raises RuntimeError with the
    engine's last error line when LIGGGHTS fails."""
    deck, files, info = prepare(camp, run, paths)
    scratch = paths.scratch(run.id)
    if scratch.exists():
        shutil.rmtree(scratch)
    scratch.mkdir(parents=True)
    (scratch / "in.liggghts").write_text(deck)
    for name, text in files.items():
        (scratch / name).write_text(text)
    t0 = time.time()
    with open(scratch / "screen.txt", "w") as screen:
        # LIGGGHTS' -screen none crashes in region seeding (Region::reset_random), so the screen goes to a file
        proc = subprocess.Popen([camp.raw["engine"]["executable"], "-in", "in.liggghts", "-log", "log.liggghts"],
                                cwd=scratch, stdout=screen, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                start_new_session=True)
        status, cpu = _wait(proc, stop_flag)
    wall = time.time() - t0
    log = (scratch / "log.liggghts").read_text(errors="replace") if (scratch / "log.liggghts").exists() else ""
    if status != 0 or "ERROR" in log:
        err = [line for line in log.splitlines() if "ERROR" in line] or log.splitlines()[-3:]
        raise RuntimeError(f"{run.id}: LIGGGHTS failed (exit {status}): {' | '.join(err[-2:])}")
    meta = {"id": run.id, "kind": run.kind, "group": run.group, "held_out": run.held_out,
            "campaign": Path(camp.path).name, "campaign_sha256": camp.sha256,
            "input_sha256": input_hash(deck, files, version), "engine": f"LIGGGHTS {version}",
            "wall_seconds": round(wall, 2), "cpu_seconds": round(cpu, 2)}
    meta.update({k: v for k, v in info.items()})
    meta.update(_log_summary(log))
    settled = re.findall(r"^screwprop: settle: rms speed (\S+)$", log, flags=re.M)
    if settled:
        meta["settled_rms_speed"] = float(settled[-1])
    stops = re.findall(r"^screwprop: stop: (.+)$", log, flags=re.M)
    if run.kind in ("screw", "pull"):
        meta["stop"] = stops[0] if stops else "steps"
    if meta.get("grains") and meta.get("steps_run"):
        meta["particle_steps_per_cpu_second"] = round(meta["grains"] * meta["steps_run"] / max(cpu, 1e-9))
    if run.kind == "bed":
        state = bed_state(read_dump(scratch / "bed.dump"), info["box"], info["periodic"], run.spec["material"].d_mean)
        meta["state"] = state.__dict__
        if state.surface < run.spec["size"]["depth"] - run.spec["material"].d_mean:
            raise RuntimeError(f"{run.id}: the bed settled to {state.surface * 1e3:.1f} mm, short of its depth "
                               f"{run.spec['size']['depth'] * 1e3:g} mm: too little fill (decks.fill_height)")
        old = paths.out(run.id) / "meta.json"
        if old.exists():            # poured again (its restart file was gone): LIGGGHTS on one rank repeats itself
            with open(old) as f:
                before = json.load(f).get("state")
            meta["repoured_same_state"] = before == meta["state"]
            if before != meta["state"]:
                print(f"run_campaign: warning: {run.id} poured again gives another bed ({before} -> "
                      f"{meta['state']}); the runs on it will run again", flush=True)
    _publish(paths, run, scratch, deck, files, meta)
    return meta


def _wait(proc: subprocess.Popen, stop_flag) -> tuple[int, float]:
    """Wait for the engine, ending it on a stop request; its exit status and its own CPU seconds (wait4's
    rusage of this child alone: runs side by side do not share the figure)."""
    while True:
        if stop_flag is not None and stop_flag.is_set():
            proc.terminate()
            os.wait4(proc.pid, 0)
            raise KeyboardInterrupt
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            proc.returncode = os.waitstatus_to_exitcode(status)
            return proc.returncode, usage.ru_utime + usage.ru_stime
        time.sleep(0.5)


def _log_summary(log: str) -> dict:
    """Grains, steps run and the largest timestep fractions fix check/timestep/gran printed."""
    steps, grains, fr, fh = 0, 0, 0.0, 0.0
    for match in re.finditer(r"Loop time of \S+ on \d+ procs for (\d+) steps with (\d+) atoms", log):
        steps += int(match.group(1))
        grains = int(match.group(2))
    header = None
    for line in log.splitlines():
        words = line.split()
        if words[:1] == ["Step"]:
            header = words
            continue
        if header and len(words) == len(header) and words[0].isdigit():
            row = dict(zip(header, words))
            try:
                fr = max(fr, float(row.get("ts[1]", row.get("f_ts[1]", 0))))     # LIGGGHTS drops the f_
                fh = max(fh, float(row.get("ts[2]", row.get("f_ts[2]", 0))))
            except ValueError:
                pass
        elif header and not (words and words[0].isdigit()):
            header = None
    return {"grains": grains, "steps_run": steps, "rayleigh_fraction_max": fr, "hertz_fraction_max": fh}


def _publish(paths: Paths, run: Run, scratch: Path, deck: str, files: dict, meta: dict) -> None:
    """Copy the deck, the decimated series and meta.json into the run's results folder in one rename."""
    out = paths.out(run.id)
    tmp = out.with_name(out.name + ".partial")
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir(parents=True)
    (tmp / "in.liggghts").write_text(deck)
    series = scratch / "series.txt"
    if series.exists():
        lines = series.read_text().splitlines()
        with open(tmp / "series.csv", "w") as f:
            f.write(f"# {run.id}: campaign sha256 {meta['campaign_sha256'][:16]}, {meta['engine']}, "
                    f"bed seed {meta.get('seed')}\n")
            f.write(",".join(lines[0].lstrip("# ").split()) + "\n")
            for line in lines[1:]:
                if line and not line.startswith("#"):
                    f.write(",".join(line.split()) + "\n")
    # The grains of a slice through the axis, a quarter into the run and at its end: the report's rendering.
    for name, when in (("snapshot", "a quarter into the run"), ("snapshot_end", "at the end of the run")):
        snapshot = scratch / f"{name}.dump"
        if not snapshot.exists():
            continue
        cols = read_dump(snapshot)
        keys = ["x", "y", "z", "vx", "vy", "vz", "radius"]
        with open(tmp / f"{name}.csv", "w") as f:
            f.write(f"# {run.id}: grains within 1.5 diameters of the drive's axis plane, {when}\n")
            f.write(",".join(keys) + "\n")
            for row in zip(*(cols[k] for k in keys)):
                f.write(",".join(f"{v:.6g}" for v in row) + "\n")
    with open(tmp / "meta.json", "w") as f:
        json.dump(meta, f, indent=1, sort_keys=True)
        f.write("\n")
    if out.exists():
        shutil.rmtree(out)
    os.replace(tmp, out)
