#!/usr/bin/env python3
"""Confronts the terramechanics tier with the paper's rover and with published helical-drive data; writes REPORT.md.

usage: /usr/bin/python3 scripts/validation_study.py [--screwprop BIN] [--problem problems/paper_maarco.yaml]
                                                    [--published problems/validation/published_helical_drives.yaml]
                                                    [--out results/validation] [--grid 11] [--jobs 2]
(a) Bekker sinkage of the paper's rover against its fixed s, over rover mass; (b) bearing capacity against the
element check; (c) the paper's D x h payload maps under the tier, with what binds and which axis governs;
(d) what the published measurements allow (speed, power). Every number in the report is read from the answers
of the model calls this run makes (check and payload through the Python module, the maps from `screwprop sweep`
CSVs) or from the two input files it names.
"""
import argparse
import concurrent.futures
import csv
import datetime
import json
import math
import os
import re
import subprocess
import sys
import threading
import time

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
# The module of the release build, unless PYTHONPATH names another (docs/python.md); imported by Cli, so that
# the pure helpers below load without a build (tests/validation/test_validation_study.py).
sys.path.append(os.path.join(ROOT, "build", "release", "python"))
screwprop = None
sys.path.insert(0, HERE)
import workers  # noqa: E402
ORDER = ["dry_sand", "sandy_loam", "clayey_soil", "snow"]
COLOURS = {"dry_sand": "tab:orange", "sandy_loam": "tab:brown", "clayey_soil": "tab:red", "snow": "tab:blue"}
G = 9.81  # only to label an axis in kN; no reported number uses it

# The whole tier: Bekker sinkage, the bearing check, compaction resistance and Janosi-Hanamoto slip
# (model.max_slip and rover.drawbar_pull stay at their defaults / the file's values).
TIER = {"sinkage": "bekker", "bearing_check": "on", "motion_resistance": "compaction", "traction": "janosi"}
# The sweep variants of part (c): the core model, each tier piece that changes the map alone, the whole tier.
VARIANTS = [("core", {}), ("bearing", {"bearing_check": "on"}), ("bekker", {"sinkage": "bekker"}), ("tier", TIER)]
LIMIT_MARK = {"element": "E", "bearing": "B", "slip": "S", "buried": "Bu", "immobile": "Im"}


# ----------------------------------------------------------------------------------------------- pure helpers
def model_sets(opts):
    """{'sinkage': 'bekker'} -> ['--set', 'model.sinkage=bekker']"""
    return sum((["--set", f"model.{k}={v}"] for k, v in opts.items()), [])


def mass_sets(rover_mass, drive_mass):
    """The --set arguments that give a rover of total mass `rover_mass` [kg] (m = m_cc + 2 m_HD, eq 12): the
    payload m - 2 m_HD while that is >= 0; below the empty rover, no payload and lighter drives (m / 2 each)."""
    if rover_mass >= 2 * drive_mass:
        return ["--set", f"rover.payload={rover_mass - 2 * drive_mass!r}kg"]
    return ["--set", "rover.payload=0kg", "--set", f"drive.mass={rover_mass / 2!r}kg"]


def bisect(above, lo, hi, rtol=1e-7, log=True, max_iter=200):
    """The boundary x in [lo, hi] where the predicate `above(x)` turns from False (at lo) to True (at hi), to a
    relative width rtol; bisection in log(x) when `log`. Returns (x_lo, x_hi) bracketing it."""
    if above(lo) or not above(hi):
        raise ValueError("bisect: the predicate must be False at lo and True at hi")
    for _ in range(max_iter):
        if hi - lo <= rtol * abs(hi):
            break
        mid = math.sqrt(lo * hi) if log and lo > 0 else 0.5 * (lo + hi)
        if above(mid):
            hi = mid
        else:
            lo = mid
    return lo, hi


def illinois(f, a, b, fa=None, fb=None, rtol=1e-10, max_iter=100):
    """A root of the continuous f in [a, b] with f(a) < 0 <= f(b) (or the reverse), by regula falsi with the
    Illinois modification; stops when the bracket is narrower than rtol |b| or f vanishes. Returns (x, f(x))."""
    fa = f(a) if fa is None else fa
    fb = f(b) if fb is None else fb
    if fa == 0:
        return a, fa
    if fb == 0:
        return b, fb
    if (fa < 0) == (fb < 0):
        raise ValueError("illinois: f must change sign over [a, b]")
    side = 0
    x, fx = b, fb
    for _ in range(max_iter):
        x = (a * fb - b * fa) / (fb - fa)
        fx = f(x)
        if fx == 0 or abs(b - a) <= rtol * max(abs(a), abs(b)):
            break
        if (fx < 0) == (fb < 0):
            b, fb = x, fx
            if side == -1:
                fa /= 2
            side = -1
        else:
            a, fa = x, fx
            if side == 1:
                fb /= 2
            side = 1
        if abs(fx) <= 1e-12:
            break
    return x, fx


def first_crossing(xs, values, target):
    """Index i of the first scan interval (xs[i], xs[i+1]) over which `values` (None = not evaluable, counted as
    above) passes from below `target` to at or above it; None when it never does."""
    for i in range(len(xs) - 1):
        a, b = values[i], values[i + 1]
        if a is not None and a < target and (b is None or b >= target):
            return i
    return None


def axis_sensitivity(grid, xs, ys):
    """Mean relative change of the payload per grid step along x (ys fixed) and along y (xs fixed), over the
    pairs of neighbouring cells that both have a payload; grid maps (x, y) -> payload or None.
    Returns {'x': (mean, n_steps, n_rising, median), 'y': (...)}."""
    out = {}
    for axis in ("x", "y"):
        rel, rising = [], 0
        lines, steps = (ys, xs) if axis == "x" else (xs, ys)
        for fixed in lines:
            for a, b in zip(steps, steps[1:]):
                pa = grid.get((a, fixed) if axis == "x" else (fixed, a))
                pb = grid.get((b, fixed) if axis == "x" else (fixed, b))
                if pa is None or pb is None or pa <= 0:
                    continue
                rel.append((pb - pa) / pa)
                rising += pb > pa
        med = sorted(rel)[len(rel) // 2] if len(rel) % 2 else (sum(sorted(rel)[len(rel) // 2 - 1:len(rel) // 2 + 1]) / 2
                                                               if rel else None)
        out[axis] = (sum(rel) / len(rel) if rel else None, len(rel), rising, med)
    return out


def governing_axis(sens, x_name="ballast diameter", y_name="blade height", statistic=0):
    """Which axis moves the payload more per step: by the absolute mean relative change (statistic 0) or the
    absolute median (statistic 3, the index in axis_sensitivity's tuples)."""
    mx, my = sens["x"][statistic], sens["y"][statistic]
    if mx is None or my is None:
        return "n/a"
    return y_name if abs(my) > abs(mx) else x_name


def parse_range(text):
    """'13.7 to 75.0' -> (13.7, 75.0); '40' -> (40.0, 40.0); None when there is no number."""
    nums = re.findall(r"[-+]?\d+(?:\.\d+)?", str(text))
    if not nums:
        return None
    return float(nums[0]), float(nums[-1]) if "to" in str(text) else float(nums[0])


GEOMETRY_KEYS = ("ballast_diameter", "blade_height", "pitch", "length")


def entry_usability(entry):
    """What one published entry gives the model: the drive geometry keys it states, whether it states a vehicle
    mass, and its speed/power/torque measurements. Usable for a comparison only with the whole geometry, a mass and
    at least one such measurement."""
    drive = entry.get("drive") or {}
    geometry = [k for k in GEOMETRY_KEYS if any(key.startswith(k) for key in drive)]
    measured = [m for m in entry.get("measurements") or []
                if re.search(r"speed|velocity|power|torque", str(m.get("quantity", "")), re.I)]
    has_mass = "vehicle_mass" in entry
    usable = len(geometry) == len(GEOMETRY_KEYS) and has_mass and bool(measured)
    return {"geometry": geometry, "mass": has_mass, "measured": measured, "usable": usable}


def drive_length(problem_path):
    """drive.length of a problem file in m (the CLI's JSON does not print it): '0.319 m' or '319 mm'."""
    with open(problem_path) as f:
        text = str(yaml.safe_load(f)["drive"]["length"])
    m = re.fullmatch(r"\s*([-+0-9.eE]+)\s*(mm|m)?\s*", text)
    if not m:
        raise ValueError(f"drive.length '{text}': not a length in m or mm")
    return float(m.group(1)) * (1e-3 if m.group(2) == "mm" else 1.0)


def finite_or_none(x):
    """For JSON: inf / nan -> None, recursively."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: finite_or_none(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [finite_or_none(v) for v in x]
    return x


def fmt(x, digits=2):
    return "n/a" if x is None else f"{x:.{digits}f}"


# ---------------------------------------------------------------------------------------------- model calls
def split_args(args):
    """['--set', 'K=V', '--substrate', 'S', ...] -> (['K=V', ...], ['S', ...])"""
    sets, subs = [], []
    it = iter(args)
    for a in it:
        if a == "--set":
            sets.append(next(it))
        elif a == "--substrate":
            subs.append(next(it))
        else:
            raise ValueError(f"validation_study: unexpected argument {a!r}")
    return sets, subs


class Cli:
    """`check` and `payload` through the Python module (the per-substrate dicts of `screwprop CMD --json`, to the
    last bit: tests/python/test_cli_agreement.py), in this process; `sweep` through `screwprop sweep`, whose CSV
    folders are results of the study. Arguments as the CLI's (--set K=V, --substrate S, the sweep's flags)."""

    def __init__(self, binary, problem, jobs=2):
        global screwprop
        import screwprop  # noqa: F401 (the module-level name)
        self.binary, self.problem, self.calls, self.processes, self.jobs = binary, problem, 0, 0, jobs
        self.lock = threading.Lock()

    def run(self, command, *args):
        if command == "sweep":
            cmd = [self.binary, command, self.problem, "--json", *args]
            p = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
            with self.lock:
                self.processes += 1
            if p.returncode != 0:
                sys.exit(f"validation_study: {' '.join(cmd)} failed ({p.returncode}):\n{p.stderr}")
            return json.loads(p.stdout)
        sets, subs = split_args(args)
        p = screwprop.load(os.path.join(ROOT, self.problem), sets)
        fn = {"check": screwprop.check, "payload": screwprop.payload}[command]
        with self.lock:
            self.calls += 1
        # The envelope fields of `--json` that the study reads: the file's payload, the options, the revision.
        return {"results": fn(p, subs or None), "payload_kg": p.get("rover.payload"), "options": p.options,
                "git_revision": screwprop.git_revision}

    def by_substrate(self, command, *args):
        return {r["substrate"]: r for r in self.run(command, *args)["results"]}

    def many(self, command, arg_lists):
        """by_substrate for each argument list; `sweep` processes at most `jobs` at a time (the machine is shared)."""
        if command != "sweep":
            return [self.by_substrate(command, *a) for a in arg_lists]
        with concurrent.futures.ThreadPoolExecutor(self.jobs) as pool:
            return list(pool.map(lambda a: self.by_substrate(command, *a), arg_lists))


def sinkage_of(r):
    """The sinkage of a check result [m], inf when buried."""
    return math.inf if r.get("status") == "buried" else r["sinkage_m"]


# ----------------------------------------------------------------------------------------------------- study
def part_a(cli, s_paper, drive_mass, file_payload, masses):
    """Bekker sinkage over rover mass; the last mass before the drive is buried; the mass where z = s."""
    bek = model_sets({"sinkage": "bekker"})
    at_file = cli.by_substrate("check", *bek)
    scan = cli.many("check", [[*bek, *mass_sets(m, drive_mass)] for m in masses])
    out = {"at_file": at_file, "agree": {}, "buried": {}, "z": {}, "file_payload": file_payload}
    for sub in ORDER:
        z = [sinkage_of(r[sub]) for r in scan]
        out["z"][sub] = z
        one = lambda m, sub=sub: cli.by_substrate("check", *bek, *mass_sets(m, drive_mass), "--substrate", sub)[sub]
        # The drive is buried above a mass (a status, so bisection); z is continuous below it.
        j = first_crossing(masses, [0.0 if math.isfinite(v) else 1.0 for v in z], 0.5)
        burial = None
        if j is not None:
            lo, hi = bisect(lambda m: one(m).get("status") == "buried", masses[j], masses[j + 1], rtol=1e-6)
            r = one(lo)
            burial = (lo, r)
            out["buried"][sub] = {"rover_mass_kg": r["rover_mass_kg"], "sinkage_m": r["sinkage_m"],
                                  "payload_kg": r["rover_mass_kg"] - 2 * drive_mass,
                                  "two_r_m": 2 * r["bearing_radius_m"], "width_kg": hi - lo}
        else:
            out["buried"][sub] = None
        i = first_crossing(masses, z, s_paper)
        if i is None:
            out["agree"][sub] = None
            continue
        a, b = masses[i], masses[i + 1]
        fb = z[i + 1] - s_paper
        if not math.isfinite(fb):  # the scan's next mass buries it: the bracket ends just below the burial
            b, fb = burial[0], burial[1]["sinkage_m"] - s_paper
        m, _ = illinois(lambda m: one(m)["sinkage_m"] - s_paper, a, b, z[i] - s_paper, fb)
        r = one(m)
        out["agree"][sub] = {"rover_mass_kg": r["rover_mass_kg"], "sinkage_m": r["sinkage_m"],
                             "payload_kg": r["rover_mass_kg"] - 2 * drive_mass}
    out["scan_max"] = {sub: (masses[-1], out["z"][sub][-1]) for sub in ORDER}
    out["scan_min"] = {sub: (masses[0], out["z"][sub][0]) for sub in ORDER}
    return out


def part_b(cli, drive_mass, payloads):
    """Bearing utilisation against the element check over payload, fixed s and Bekker z; maximum payloads."""
    out = {"core": cli.by_substrate("payload"),
           "bearing_only": cli.by_substrate("payload", *model_sets({"bearing_check": "on"})),
           "tier": cli.by_substrate("payload", *model_sets(TIER)),
           "bekker_bearing": cli.by_substrate("payload", *model_sets({"sinkage": "bekker", "bearing_check": "on"}))}
    for name, opts in (("fixed", {"bearing_check": "on"}), ("bekker", {"sinkage": "bekker", "bearing_check": "on"})):
        sets = model_sets(opts)
        scan = cli.many("check", [[*sets, "--set", f"rover.payload={m!r}kg"] for m in payloads])
        out[f"scan_{name}"] = scan
        out[f"ub1_{name}"] = {}
        for sub in ORDER:
            ub = [None if r[sub].get("status") == "buried" else r[sub]["bearing_utilization"] for r in scan]
            i = first_crossing(payloads, ub, 1.0)
            if i is None:
                out[f"ub1_{name}"][sub] = None
                continue
            one = lambda m, sub=sub: cli.by_substrate("check", *sets, "--set", f"rover.payload={m!r}kg",
                                                      "--substrate", sub)[sub]
            a, b, fb = payloads[i], payloads[i + 1], None if ub[i + 1] is None else ub[i + 1] - 1
            if fb is None:  # buried at the scan's next payload: is U_b = 1 reached before the burial?
                lo, _ = bisect(lambda m: one(m).get("status") == "buried", a, b, rtol=1e-9, log=False)
                r = one(lo)
                if r["bearing_utilization"] < 1:
                    out[f"ub1_{name}"][sub] = {"payload_kg": r["rover_mass_kg"] - 2 * drive_mass, "buried": True,
                                               "ub": r["bearing_utilization"]}
                    continue
                b, fb = lo, r["bearing_utilization"] - 1
            m, _ = illinois(lambda m: one(m)["bearing_utilization"] - 1, a, b, ub[i] - 1, fb)
            r = one(m)
            out[f"ub1_{name}"][sub] = {"payload_kg": r["rover_mass_kg"] - 2 * drive_mass, "buried": False,
                                       "ub": r["bearing_utilization"], "q_ult": r["bearing_capacity_pa"],
                                       "width": r["contact_width_m"], "sinkage": r["sinkage_m"],
                                       "element_u": r["utilization"]}
    return out


def read_sweep(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    cells = {}
    for r in rows:
        key = (round(float(r["x_factor"]), 6), round(float(r["y_factor"]), 6))
        cells[key] = {"status": r["status"], "payload": float(r["max_payload_kg"]) if r["status"] == "ok" else None,
                      "limit": r.get("limit", "") or ("element" if r["status"] in ("ok", "infeasible") else ""),
                      "x": float(r[list(r.keys())[0]]), "y": float(r[list(r.keys())[1]]),
                      "sinkage": float(r["sinkage_m"]) if r.get("sinkage_m") else None}
    return cells


def part_c(cli, study, out_root, n):
    x_axis = re.sub(r":\d+$", f":{n}", study["x"])
    y_axis = re.sub(r":\d+$", f":{n}", study["y"])
    res = {"x_axis": x_axis, "y_axis": y_axis, "variants": {}}
    folders = {name: os.path.join(out_root, f"sweep_{name}") for name, _ in VARIANTS}
    cli.many("sweep", [["--x", x_axis, "--y", y_axis, "--out", folders[name], *model_sets(opts)] for name, opts in VARIANTS])
    for name, opts in VARIANTS:
        folder = folders[name]
        grids = {s: read_sweep(os.path.join(ROOT, folder, f"{s}.csv")) for s in ORDER}
        xs = sorted({k[0] for k in grids["dry_sand"]})
        ys = sorted({k[1] for k in grids["dry_sand"]})
        sens = {s: axis_sensitivity({k: c["payload"] for k, c in g.items()}, xs, ys) for s, g in grids.items()}
        res["variants"][name] = {"opts": opts, "grids": grids, "sens": sens, "folder": folder}
        res["xs"], res["ys"] = xs, ys
    return res


def part_d(cli, published, payloads):
    with open(published) as f:
        entries = yaml.safe_load(f)
    usability = [(e, entry_usability(e)) for e in entries]
    rates = None
    for e in entries:
        for m in e.get("measurements") or []:
            if "rotation rate" in str(m.get("quantity", "")):
                rates = (parse_range(m["value"]), m.get("unit"), e["id"])
    tier_at_file = cli.by_substrate("check", *model_sets(TIER))
    core_at_file = cli.by_substrate("check")
    scan = cli.many("check", [[*model_sets(TIER), "--set", f"rover.payload={m!r}kg"] for m in payloads])
    return {"entries": usability, "rates": rates, "tier": tier_at_file, "core": core_at_file, "scan": scan}


# --------------------------------------------------------------------------------------------------- figures
def plt_module():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def figure_a(a, masses, s_paper, path):
    plt = plt_module()
    fig, ax = plt.subplots(figsize=(8, 5.2))
    two_r = None
    for sub in ORDER:
        z = a["z"][sub]
        pts = [(m, v * 1e3) for m, v in zip(masses, z) if math.isfinite(v)]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "-", color=COLOURS[sub], label=sub.replace("_", " "))
        bur = a["buried"][sub]
        if bur:
            ax.plot(bur["rover_mass_kg"], bur["sinkage_m"] * 1e3, "x", color=COLOURS[sub], ms=9, mew=2)
            two_r = bur["two_r_m"]
        ag = a["agree"][sub]
        if ag:
            ax.plot(ag["rover_mass_kg"], ag["sinkage_m"] * 1e3, "o", color=COLOURS[sub], mfc="none", ms=8)
    ax.axhline(s_paper * 1e3, color="k", ls="--", lw=1, label=f"paper's s = {s_paper * 1e3:g} mm")
    if two_r:
        ax.axhline(two_r * 1e3, color="grey", ls=":", lw=1, label=f"2R = {two_r * 1e3:g} mm: buried (x)")
    file_mass = a["at_file"]["dry_sand"]["rover_mass_kg"]
    ax.axvline(file_mass, color="grey", lw=0.8)
    ax.text(file_mass, 1.0, f" file's rover\n {file_mass:g} kg", fontsize=8, color="grey", va="bottom")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("rover mass m = m_cc + 2 m_HD [kg]")
    ax.set_ylabel("Bekker sinkage z of the ballast [mm]")
    ax.set_title("Paper rover (D = 48 mm, L = 0.319 m): Bekker sinkage vs rover mass\n"
                 "o: z = s, x: last mass before the drive is buried")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def figure_b(b, a, payloads, path):
    plt = plt_module()
    fig, axes = plt.subplots(2, 2, figsize=(11, 8), sharex=True)
    for ax, sub in zip(axes.flat, ORDER):
        for name, ls, lab in (("fixed", "--", "fixed s"), ("bekker", "-", "Bekker z")):
            scan = b[f"scan_{name}"]
            ub = [(m, r[sub]["bearing_utilization"]) for m, r in zip(payloads, scan) if r[sub].get("status") != "buried"]
            ue = [(m, r[sub]["utilization"]) for m, r in zip(payloads, scan) if r[sub].get("status") != "buried"]
            ax.plot([p[0] for p in ub], [p[1] for p in ub], ls, color="tab:blue", label=f"U_b bearing, {lab}")
            ax.plot([p[0] for p in ue], [p[1] for p in ue], ls, color="tab:red", label=f"U element, {lab}")
        ax.axhline(1.0, color="k", lw=0.8)
        core = b["core"][sub]
        if core["status"] == "ok":
            ax.axvline(core["max_payload_kg"], color="tab:red", lw=0.8, ls=":")
            ax.text(core["max_payload_kg"], 2.6, f" core max\n {core['max_payload_kg']:.1f} kg", fontsize=7,
                    color="tab:red", va="top")
        for name, mk in (("fixed", "s"), ("bekker", "o")):
            u = b[f"ub1_{name}"][sub]
            if u and not u["buried"]:
                ax.plot(u["payload_kg"], 1.0, mk, color="tab:blue", mfc="none", ms=8)
        bu = a["buried"][sub]
        if bu and bu["payload_kg"] >= 0:
            ax.axvline(bu["payload_kg"], color="grey", lw=0.8, ls=":")
            ax.text(bu["payload_kg"], 0.05, f" Bekker: buried\n above {bu['payload_kg']:.1f} kg", fontsize=7,
                    color="grey", va="bottom")
        t = b["tier"][sub]
        ttl = sub.replace("_", " ")
        ttl += f" -- whole tier: {fmt(t['max_payload_kg'], 1)} kg ({t.get('limit')})" if t["status"] == "ok" else \
            f" -- whole tier: {t['status']} ({t.get('limit')})"
        ax.set_title(ttl, fontsize=9)
        ax.set_ylim(0, 3)
        ax.grid(True, alpha=0.3)
        ax.set_xlabel("payload m_cc [kg]")
        ax.set_ylabel("utilisation [-]")
    axes.flat[0].legend(fontsize=7, loc="upper right")
    fig.suptitle("Bearing utilisation U_b (Terzaghi-Vesic) vs the element check U, paper rover\n"
                 "squares / circles: U_b = 1 with fixed s / Bekker z; lines end where the drive is buried", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def figure_c(c, name, path, title):
    import numpy as np
    plt = plt_module()
    v = c["variants"][name]
    xs, ys = c["xs"], c["ys"]
    fig, axes = plt.subplots(2, 2, figsize=(13, 10.5))
    for ax, sub in zip(axes.flat, ORDER):
        g = v["grids"][sub]
        grid = np.full((len(ys), len(xs)), np.nan)
        for (fx, fy), cell in g.items():
            if cell["payload"] is not None:
                grid[ys.index(fy), xs.index(fx)] = cell["payload"]
        finite = grid[np.isfinite(grid)]
        im = ax.imshow(grid, origin="lower", cmap="viridis", aspect="auto",
                       norm=None if not finite.size else __import__("matplotlib").colors.LogNorm(
                           vmin=max(finite.min(), 1e-2), vmax=finite.max()))
        mid = math.sqrt(max(finite.min(), 1e-2) * finite.max()) if finite.size else 0
        for (fx, fy), cell in g.items():
            i, j = ys.index(fy), xs.index(fx)
            mark = LIMIT_MARK.get(cell["limit"], cell["limit"])
            if cell["payload"] is not None:
                ax.text(j, i, f"{cell['payload']:.3g}\n{mark}", ha="center", va="center", fontsize=6,
                        color="white" if cell["payload"] < mid else "black")
            else:
                txt = {"infeasible": "fails\nempty", "buried": "buried\nempty", "immobile": "immob.\nempty"}.get(
                    cell["status"], cell["status"])
                ax.text(j, i, txt, ha="center", va="center", fontsize=5.5, color="crimson")
        xmm = {k[0]: c_["x"] for k, c_ in g.items()}
        ymm = {k[1]: c_["y"] for k, c_ in g.items()}
        ax.set_xticks(range(len(xs)), [f"{f:g}x\n{xmm[f] * 1e3:.0f}" for f in xs], fontsize=7)
        ax.set_yticks(range(len(ys)), [f"{f:g}x ({ymm[f] * 1e3:.1f})" for f in ys], fontsize=7)
        ax.set_xlabel("ballast diameter D: factor (mm)")
        ax.set_ylabel("blade height h: factor (mm)")
        s = v["sens"][sub]
        ax.set_title(f"{sub.replace('_', ' ')}: mean rel. change per step D {fmt(s['x'][0] and 100 * s['x'][0], 1)}%,"
                     f" h {fmt(s['y'][0] and 100 * s['y'][0], 1)}%", fontsize=9)
        fig.colorbar(im, ax=ax, label="max payload [kg] (log colour)")
    fig.suptitle(title + "\ncell: payload [kg] and the binding limit (E element, B bearing, S slip, Bu buried, "
                 "Im immobile)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def figure_c_sens(c, path):
    import numpy as np
    plt = plt_module()
    fig, ax = plt.subplots(figsize=(9, 4.8))
    names = [n for n, _ in VARIANTS]
    width = 0.8 / (2 * len(names))
    xpos = np.arange(len(ORDER))
    for k, name in enumerate(names):
        for a, (axis, hatch) in enumerate((("x", ""), ("y", "//"))):
            vals = [c["variants"][name]["sens"][s][axis][0] for s in ORDER]
            vals = [np.nan if v is None else 100 * v for v in vals]
            off = (2 * k + a - len(names) + 0.5) * width
            ax.bar(xpos + off, vals, width, color=f"C{k}", hatch=hatch, edgecolor="k", lw=0.4,
                   label=f"{name}: {'D' if axis == 'x' else 'h'}")
            med = [c["variants"][name]["sens"][s][axis][3] for s in ORDER]
            ax.plot(xpos + off, [np.nan if v is None else 100 * v for v in med], "kD", ms=3.5,
                    label="median" if k == 0 and a == 0 else None)
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xticks(xpos, [s.replace("_", " ") for s in ORDER])
    ax.set_ylabel("relative change of max payload per 0.25x step [%]\n(bars: mean, diamonds: median)")
    ax.set_title("Which axis moves the payload: ballast diameter D (plain) vs blade height h (hatched)", fontsize=10)
    ax.legend(fontsize=7, ncol=4)
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def figure_d(d, payloads, path):
    plt = plt_module()
    (lo, hi), unit, src = d["rates"]
    omega = hi * 2 * math.pi / 60 if unit == "rev/min" else None
    fig, axes = plt.subplots(1, 2, figsize=(11.5, 4.6))
    for sub in ORDER:
        pts = [(m, r[sub]) for m, r in zip(payloads, d["scan"]) if r[sub].get("status") == "ok"]
        if not pts:
            continue
        # the whole curve dotted, the part where every limit holds solid over it
        some_fail = any(not r["limits_hold"] for _, r in pts)
        for seg, ls, lab in ((pts, ":", f"{sub.replace('_', ' ')}, limits do not hold" if some_fail else None),
                             ([(m, r) for m, r in pts if r["limits_hold"]], "-", sub.replace("_", " "))):
            if not seg:
                continue
            axes[0].plot([m for m, _ in seg], [100 * r["slip"] for _, r in seg], ls, color=COLOURS[sub], label=lab)
            axes[1].plot([m for m, _ in seg], [2 * r["motor_torque_nm"] * omega for _, r in seg], ls,
                         color=COLOURS[sub], label=lab)
    axes[0].set_ylabel("operating slip i0 [%] (speed per rev = (1 - i0) P)")
    axes[1].set_ylabel(f"mechanical power 2 tau omega at {hi:g} {unit} [W]")
    for ax in axes:
        ax.set_xlabel("payload m_cc [kg]")
        ax.set_xscale("symlog", linthresh=1.0)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    axes[1].set_yscale("log")
    fig.suptitle(f"PREDICTION, not a validation: paper rover, whole tier, no drawbar pull; {hi:g} {unit} is the top "
                 f"rate of {src}\n(curves end where the drive is buried)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------------- report
def write_report(path, ctx):
    a, b, c, d = ctx["a"], ctx["b"], ctx["c"], ctx["d"]
    s_mm = ctx["s_paper"] * 1e3
    L = []
    L.append("# The terramechanics tier against the paper's rover and published helical-drive data\n")
    L.append(f"Made by `scripts/validation_study.py` on {datetime.date.today().isoformat()} at revision "
             f"`{ctx['rev'] or 'unknown'}` (screwprop `{ctx['git_revision']}`), from `{ctx['problem']}` and "
             f"`{ctx['published']}`. Every number below was read from the outputs of the {ctx['calls']} `check` and "
             f"`payload` calls (the Python module: the CLI's `--json` to the last bit) and the "
             f"{ctx['processes']} `screwprop sweep` runs (CSV) of this run, or from the two input files named (the drive "
             "length, which the CLI does not print, and in part (d) the published-data file); no result is typed in "
             f"by hand. The run took {ctx['seconds']:.1f} s.\n")
    L.append(f"The rover is the paper's MAARCO (D = {ctx['D'] * 1e3:g} mm, h = {ctx['h'] * 1e3:g} mm, "
             f"s = {s_mm:g} mm, drive length {ctx['length']:g} m, m_HD = {ctx['drive_mass']:g} kg per drive, file "
             f"payload {ctx['file_payload']:g} kg, so a rover of {ctx['file_rover']:g} kg). The tier options are those "
             "of the spec, section 7; 'whole tier' below means "
             + ", ".join(f"`model.{k}={v}`" for k, v in TIER.items())
             + f" with model.max_slip = {ctx['max_slip']:g} and no drawbar pull. The shear deformation moduli K "
             "of the substrate files are stated assumptions (problems/substrates/*.yaml); the slip numbers below "
             "inherit them.\n")

    # Summary, from the same results as the sections below.
    L.append("## Summary\n")
    zf = {x: a["at_file"][x] for x in ORDER}
    L.append(f"- (a) Bekker sinkage at the file's {ctx['file_rover']:g} kg rover: "
             + "; ".join(f"{x} {zf[x]['sinkage_m'] * 1e3:.2f} mm" if zf[x].get("status") != "buried" else f"{x} buried"
                         for x in ORDER)
             + f"; the paper fixes s = {s_mm:g} mm. z = s at rover masses "
             + "; ".join(f"{x} {a['agree'][x]['rover_mass_kg']:.2f} kg" for x in ORDER if a["agree"][x]) + ".")
    L.append("- (b) With s fixed the element check binds before the bearing capacity on "
             f"{sum(b['bearing_only'][x].get('limit') == 'element' for x in ORDER)} of 4 substrates; U_b = 1 needs "
             + "; ".join(f"{x} {b['ub1_fixed'][x]['payload_kg']:.1f} kg" for x in ORDER
                         if b["ub1_fixed"][x] and not b["ub1_fixed"][x]["buried"])
             + " of payload (core maxima "
             + "; ".join(f"{b['core'][x]['max_payload_kg']:.1f}" for x in ORDER) + " kg). Whole tier: "
             + "; ".join(f"{x} {b['tier'][x]['max_payload_kg']:.2f} kg ({b['tier'][x]['limit']})"
                         if b["tier"][x]["status"] == "ok" else f"{x} {b['tier'][x]['status']}" for x in ORDER) + ".")
    both = lambda sn: (f"{governing_axis(sn)}" + ("" if governing_axis(sn) == governing_axis(sn, statistic=3)
                                                  else f" by the mean, {governing_axis(sn, statistic=3)} by the median"))
    L.append("- (c) Under the whole tier the axis with the larger relative payload change per step is "
             + "; ".join(f"{x}: {both(c['variants']['tier']['sens'][x])}" for x in ORDER)
             + " (core model: " + "; ".join(f"{x}: {both(c['variants']['core']['sens'][x])}" for x in ORDER)
             + "). Where burial binds (" + ", ".join(
                 x for x in ORDER if any(cl["status"] == "ok" and cl["limit"] == "buried"
                                         for cl in c["variants"]["tier"]["grids"][x].values()))
             + "), the payload does not change with h.")
    L.append(f"- (d) {sum(u['usable'] for _, u in d['entries'])} of {len(d['entries'])} published entries give "
             "enough to compare speed or power with the model; only predictions are shown.\n")

    # (a)
    L.append("## (a) Bekker sinkage of the paper's rover against its s = 16.5 mm\n")
    L.append(f"`check --json --set model.sinkage=bekker` at the file's payload and over a scan of "
             f"{len(ctx['masses'])} rover masses ({ctx['masses'][0]:g} to {ctx['masses'][-1]:g} kg, log-spaced); from "
             f"the scan's brackets, the rover mass at which the Bekker balance gives z = s = {s_mm:g} mm (regula falsi "
             "on z(m) - s, relative width 1e-10) and the last mass before the ballast cylinder is buried (z = 2R; "
             "bisection on the status, relative width 1e-6). The rover mass is m_cc + 2 m_HD; below "
             f"the empty rover ({2 * ctx['drive_mass']:g} kg) the scan keeps m_cc = 0 and lightens the drives "
             "(a hypothetical lighter rover; the sinkage depends only on the drive load).\n")
    L.append(f"| substrate | z at {ctx['file_rover']:g} kg [mm] | z / s | rover mass for z = s [kg] | payload for z = s "
             f"[kg] | buried above rover mass [kg] | element U, fixed s | element U, Bekker z |")
    L.append("|---|---|---|---|---|---|---|---|")
    for sub in ORDER:
        r = a["at_file"][sub]
        core = d["core"][sub]
        ag, bu = a["agree"][sub], a["buried"][sub]
        if r.get("status") == "buried":
            zc, ratio, ue = "buried", "-", "-"
        else:
            zc, ratio, ue = f"{r['sinkage_m'] * 1e3:.3f}", f"{r['sinkage_m'] / ctx['s_paper']:.3f}", f"{r['utilization']:.3f}"
        if ag is None:
            (m0, z0), (m1, z1) = a["scan_min"][sub], a["scan_max"][sub]
            if math.isfinite(z0) and z0 >= ctx["s_paper"]:
                agm = f"below {m0:g} (z = {z0 * 1e3:.2f} mm there)"
            else:
                agm = f"above {m1:g} (z = {z1 * 1e3:.2f} mm there)"
        else:
            agm = f"{ag['rover_mass_kg']:.3f}"
        agp = "-" if ag is None else (f"{ag['payload_kg']:.3f}" if ag["payload_kg"] >= 0 else
                                      f"below the empty rover ({ag['payload_kg']:.3f})")
        bum = f"not up to {a['scan_max'][sub][0]:g}" if bu is None else f"{bu['rover_mass_kg']:.3f}"
        L.append(f"| {sub} | {zc} | {ratio} | {agm} | {agp} | {bum} | {core['utilization']:.3f} | {ue} |")
    L.append("")
    L.append("![Bekker sinkage vs rover mass](sinkage_vs_mass.png)\n")
    buried_now = [s for s in ORDER if a["at_file"][s].get("status") == "buried"]
    shallower = [x for x in ORDER if a["at_file"][x].get("status") != "buried"
                 and a["at_file"][x]["sinkage_m"] < ctx["s_paper"]]
    deeper = [x for x in ORDER if x not in shallower]
    agree_txt = "; ".join(f"{s}: {a['agree'][s]['rover_mass_kg']:.2f} kg" for s in ORDER if a["agree"][s])
    L.append("Reading. " + (f"At the file's {ctx['file_rover']:g} kg rover, Bekker's law buries the drive on "
                           f"{', '.join(buried_now)} (status `buried`: even z = 2R = "
                           f"{a['buried'][buried_now[0]]['two_r_m'] * 1e3:g} mm cannot carry the drive load, "
                           f"reason printed by the CLI: \"{a['at_file'][buried_now[0]]['reason']}\"). "
                           if buried_now else "No substrate buries the drive at the file's payload. ")
             + f"The paper's s = {s_mm:g} mm is the Bekker sinkage at rover masses {agree_txt}"
             + "".join(f"; on {sub} only outside the scan" for sub in ORDER if a["agree"][sub] is None) + ". "
             f"At the file's rover the fixed s is deeper than the Bekker sinkage on {', '.join(shallower) or 'none'} "
             f"and shallower on {', '.join(deeper) or 'none'}: one fixed s stands for rovers of very different mass "
             "on the four substrates. "
             + ("On clayey soil the ballast sinks about "
                f"{a['at_file']['clayey_soil']['sinkage_m'] * 1e3:.2f} mm at the file's payload, the element's areas "
                f"shrink with it and the element check fails (U = {a['at_file']['clayey_soil']['utilization']:.2f} "
                f"against {d['core']['clayey_soil']['utilization']:.2f} with s fixed). That is the known limit of the "
                "spec's section 7.1 (the blades' own bearing is neglected): a property of the model, not of the soil."
                if a["at_file"]["clayey_soil"].get("status") != "buried" else ""))
    L.append("")

    # (b)
    L.append("## (b) Bearing capacity against the element check\n")
    L.append("Maximum payloads (`payload --json`): the core model; only `model.bearing_check=on` (s fixed); the "
             "bearing check with Bekker sinkage; and the whole tier, each with the limit that binds and U_b at the "
             "maximum. Then the payload at which U_b = 1 itself, bisected with `check --json` (element check "
             "ignored), with s fixed and with Bekker z.\n")
    L.append("| substrate | core max [kg] | bearing on, s fixed: max [kg] (limit, U_b) | bearing on, Bekker z: max [kg] "
             "(limit, U_b) | whole tier: max [kg] (limit, U_b) |")
    L.append("|---|---|---|---|---|")

    def cell(r):
        if r["status"] != "ok":
            return f"{r['status']} ({r.get('limit')})"
        return f"{r['max_payload_kg']:.3f} ({r.get('limit')}, {r['limits']['bearing']:.3f})"
    for sub in ORDER:
        core = b["core"][sub]
        L.append(f"| {sub} | {fmt(core['max_payload_kg'], 3)} | {cell(b['bearing_only'][sub])} | "
                 f"{cell(b['bekker_bearing'][sub])} | {cell(b['tier'][sub])} |")
    L.append("")
    L.append("| substrate | s fixed: payload at U_b = 1 [kg] | q_ult there [kPa] | contact width b [mm] | element U "
             "there | Bekker z: payload at U_b = 1 [kg] | q_ult there [kPa] | b [mm] | z [mm] | ratio of the s-fixed "
             "U_b = 1 payload to the core max |")
    L.append("|---|---|---|---|---|---|---|---|---|---|")
    for sub in ORDER:
        f, k = b["ub1_fixed"][sub], b["ub1_bekker"][sub]
        core = b["core"][sub]["max_payload_kg"]

        def part(u):
            if u is None:
                return [f"not reached up to {ctx['payloads'][-1]:g}", "-", "-", "-", "-"]
            if u["buried"]:
                return [f"buried first, above {u['payload_kg']:.2f} (U_b = {u['ub']:.3f} there)", "-", "-", "-", "-"]
            return [f"{u['payload_kg']:.3f}", f"{u['q_ult'] / 1e3:.2f}", f"{u['width'] * 1e3:.2f}",
                    f"{u['element_u']:.2f}", f"{u['sinkage'] * 1e3:.2f}"]
        pf, pk = part(f), part(k)
        ratio = f"{f['payload_kg'] / core:.2f}" if f and not f["buried"] and core else "-"
        L.append(f"| {sub} | {pf[0]} | {pf[1]} | {pf[2]} | {pf[3]} | {pk[0]} | {pk[1]} | {pk[2]} | {pk[4]} | {ratio} |")
    L.append("")
    L.append(f"Payload scan: {ctx['payloads'][0]:g} to {ctx['payloads'][-1]:g} kg, {len(ctx['payloads'])} points.\n")
    L.append("![U_b and U vs payload](bearing_vs_element.png)\n")
    ratios = [b["ub1_fixed"][s]["payload_kg"] / b["core"][s]["max_payload_kg"] for s in ORDER
              if b["ub1_fixed"][s] and not b["ub1_fixed"][s]["buried"]]
    binds_b = [s for s in ORDER if b["bearing_only"][s].get("limit") == "bearing"]
    same = [x for x in ORDER if b["bearing_only"][x]["max_payload_kg"] == b["core"][x]["max_payload_kg"]]
    L.append(f"Reading. With the paper's fixed s, only the bearing check on, the bearing limit binds on "
             f"{len(binds_b)} of 4 substrates ({', '.join(binds_b) or 'none'}), and the maximum payload equals the core "
             f"model's on {len(same)} of 4; with s fixed, U_b reaches 1 at {fmt(min(ratios))} to {fmt(max(ratios))} "
             "times the core model's maximum payload"
             + (", so for this drive the paper's element criterion is the stricter of the two and the bearing check "
                "alone leaves the paper's payloads as they were. " if not binds_b else ". ")
             + "With Bekker sinkage the contact width and the surcharge follow the load: U_b = 1 is reached at "
             + "; ".join(f"{x} {b['ub1_bekker'][x]['payload_kg']:.2f} kg (s fixed: {b['ub1_fixed'][x]['payload_kg']:.2f} kg,"
                         f" b = {b['ub1_bekker'][x]['width'] * 1e3:.1f} against {b['ub1_fixed'][x]['width'] * 1e3:.1f} mm)"
                         for x in ORDER if b["ub1_bekker"][x] and not b["ub1_bekker"][x]["buried"] and b["ub1_fixed"][x])
             + "; " + ", ".join(x for x in ORDER if b["ub1_bekker"][x] and b["ub1_bekker"][x]["buried"])
             + " are buried before U_b reaches 1. Under the whole tier the binding limits are: "
             + "; ".join(f"{s} {b['tier'][s]['status']}" + (f" at {b['tier'][s]['max_payload_kg']:.2f} kg by "
                                                            f"`{b['tier'][s]['limit']}`" if b['tier'][s]['status'] == 'ok'
                                                            else f" (`{b['tier'][s]['limit']}`)") for s in ORDER)
             + ".\n")

    # (c)
    xs, ys = c["xs"], c["ys"]
    L.append("## (c) The paper's D x h payload maps under the tier\n")
    L.append(f"`screwprop sweep` over `{c['x_axis']}` by `{c['y_axis']}` (the grid of problems/paper/study.yaml at "
             f"{len(xs)} x {len(ys)} points, steps of {xs[1] - xs[0]:g}x of the baseline), for four variants: `core` "
             "(the paper's model), `bearing` (only the bearing check), `bekker` (only Bekker sinkage) and `tier` (the "
             "whole tier). CSV grids: `sweep_<variant>/<substrate>.csv`.\n")
    L.append("![whole tier maps](payload_maps_tier.png)\n")
    L.append("![Bekker-only maps](payload_maps_bekker.png)\n")
    L.append("What binds, whole tier (cells of each map, by the CSV's `limit` column; `no result` = status not ok):\n")
    limits = ["element", "bearing", "slip", "buried", "immobile"]
    L.append("| substrate | " + " | ".join(limits) + " | no result (status) |")
    L.append("|---|" + "---|" * (len(limits) + 1))
    for sub in ORDER:
        g = c["variants"]["tier"]["grids"][sub]
        cnt = {l: sum(1 for x in g.values() if x["status"] == "ok" and x["limit"] == l) for l in limits}
        bad = {}
        for x in g.values():
            if x["status"] != "ok":
                bad[x["status"]] = bad.get(x["status"], 0) + 1
        L.append(f"| {sub} | " + " | ".join(str(cnt[l]) for l in limits) + " | "
                 + (", ".join(f"{v} {k}" for k, v in bad.items()) or "0") + " |")
    L.append("")
    L.append("Which axis governs: the mean relative change of the maximum payload per grid step along D (rows of "
             "fixed h) and along h (columns of fixed D), over neighbouring cells that both have a payload; 'governs' "
             "is the axis with the larger magnitude.\n")
    L.append("| substrate | variant | mean per D step | mean per h step | median per D step | median per h step | "
             "steps counted (D, h) | rising steps (D, h) | governs (mean) |")
    L.append("|---|---|---|---|---|---|---|---|---|")
    for sub in ORDER:
        for name, _ in VARIANTS:
            s = c["variants"][name]["sens"][sub]
            pct = lambda v: "n/a" if v is None else f"{100 * v:+.1f}%"
            L.append(f"| {sub} | `{name}` | {pct(s['x'][0])} | {pct(s['y'][0])} | {pct(s['x'][3])} | {pct(s['y'][3])} | "
                     f"{s['x'][1]}, {s['y'][1]} | "
                     f"{s['x'][2]}, {s['y'][2]} | {governing_axis(s)} |")
    L.append("")
    L.append("![axis sensitivity](axis_sensitivity.png)\n")
    gov = {name: {s: governing_axis(c["variants"][name]["sens"][s]) for s in ORDER} for name, _ in VARIANTS}
    ds_core, ds_tier = c["variants"]["core"]["sens"]["dry_sand"], c["variants"]["tier"]["sens"]["dry_sand"]
    # Cells where burial binds: does h move them at all? (The bearing cylinder is the ballast.)
    flat = {}
    for sub in ORDER:
        g = c["variants"]["tier"]["grids"][sub]
        n_pairs = n_flat = 0
        for fx in xs:
            for y0, y1 in zip(ys, ys[1:]):
                p0, p1 = g[(fx, y0)], g[(fx, y1)]
                if p0["limit"] == p1["limit"] == "buried" and p0["payload"] and p1["payload"]:
                    n_pairs += 1
                    n_flat += abs(p1["payload"] - p0["payload"]) <= 1e-6 * p0["payload"]
        flat[sub] = (n_flat, n_pairs)
    disagree = [f"{sub} `{name}`" for sub in ORDER for name, _ in VARIANTS
                if governing_axis(c["variants"][name]["sens"][sub], statistic=3) !=
                governing_axis(c["variants"][name]["sens"][sub])]
    L.append("Where burial binds, the payload does not depend on h: of the pairs of h-neighbours that are both "
             "burial-limited, " + "; ".join(f"{sub} {f[0]} of {f[1]}" for sub, f in flat.items() if f[1])
             + " have the same payload (to 1e-6), because the burial limit is the ballast cylinder's (R = D/2 with "
             "`sinkage_reference: ballast`). There ballast diameter governs by construction. "
             + (f"The median step names the other axis than the mean for: {', '.join(disagree)} (the mean is pulled "
                "by the few large relative steps next to the cells that fail empty or are buried)."
                if disagree else "The median step names the same axis as the mean everywhere.") + "\n")
    L.append("Reading, and Chen et al. 2025. " + "Under the whole tier, "
             + "; ".join(f"{s}: {gov['tier'][s]}" for s in ORDER) + " governs (core model: "
             + "; ".join(f"{s}: {gov['core'][s]}" for s in ORDER) + "). "
             f"On dry sand, the one medium this study shares with Chen et al. (arXiv 2511.11958), the payload changes "
             f"by {100 * ds_core['x'][0]:+.1f}% per D step and {100 * ds_core['y'][0]:+.1f}% per h step in the core "
             f"model and by {100 * ds_tier['x'][0]:+.1f}% and {100 * ds_tier['y'][0]:+.1f}% under the whole tier "
             f"(medians {100 * ds_core['x'][3]:+.1f}% / {100 * ds_core['y'][3]:+.1f}% and "
             f"{100 * ds_tier['x'][3]:+.1f}% / {100 * ds_tier['y'][3]:+.1f}%). "
             "Chen et al. report (abstract; the paper body was not readable, problems/validation/"
             "published_helical_drives.yaml) that blade height governs propulsion in granular media. That is a "
             "statement about measured thrust and speed of screws in sand; ours is about the maximum payload before "
             "the soil element, the bearing or the slip limit gives or the drive is buried, from a model whose soil constants (K in "
             "particular) are assumptions. The two are not the same quantity, so "
             + ("agreement on the governing axis on dry sand is" if gov["tier"]["dry_sand"] == "blade height" else
                "disagreement on the governing axis on dry sand is")
             + " suggestive at most, not a validation.\n")

    # (d)
    L.append("## (d) Steady power and speed against published helical-drive measurements\n")
    L.append(f"The entries of `{ctx['published']}`, and what each gives the model (a comparison needs the drive "
             f"geometry {', '.join(GEOMETRY_KEYS)}, a vehicle mass and a measured speed, power or torque of the same "
             "vehicle):\n")
    L.append("| entry | geometry stated | mass stated | speed/power/torque items (any kind) | usable |")
    L.append("|---|---|---|---|---|")
    for e, u in d["entries"]:
        L.append(f"| `{e['id']}` | {', '.join(u['geometry']) or 'none'} | {'yes' if u['mass'] else 'no'} | "
                 f"{len(u['measured'])} | {'yes' if u['usable'] else 'no'} |")
    L.append("")
    n_usable = sum(u["usable"] for _, u in d["entries"])
    L.append(f"{n_usable} of {len(d['entries'])} entries can be compared with the model. "
             + ("No source read gives a drive geometry together with a mass and a measured speed or power of the same "
                "vehicle on a substrate with known soil values: the full-scale Chrysler vehicles (Marsh Screw, RUC) "
                "give speeds and an engine power but no rotor geometry beyond one diameter, and no rotation rate or "
                "soil values; the laboratory studies (Thoesen et al.; Chen et al.) were readable only as abstracts "
                "without geometries or absolute numbers; the ARCSnake page gives torques without a screw geometry or "
                "medium. **No validation of the tier's speed or power is possible with this data.**"
                if n_usable == 0 else "See the table.") + "\n")
    (lo, hi), unit, src = d["rates"]
    L.append(f"What can be shown instead is a **prediction, not a validation**: the paper's rover at the file's "
             f"payload under the whole tier, at the rotation rates of `{src}` ({lo:g} to {hi:g} {unit}; that entry "
             "gives no geometry, so its vehicle is not this one). Speed v = (speed per revolution) x n, mechanical "
             "power of both drives 2 tau omega, both from `check --json` (speed_per_rev_m, motor_torque_nm).\n")
    L.append(f"| substrate | status | limits hold | slip i0 | speed per rev [mm] | tau per drive [N m] | v at {lo:g} / "
             f"{hi:g} {unit} [mm/s] | power at {lo:g} / {hi:g} {unit} [W] | cost of transport | core: tau [N m] |")
    L.append("|---|---|---|---|---|---|---|---|---|---|")
    for sub in ORDER:
        r, core = d["tier"][sub], d["core"][sub]
        if r.get("status") != "ok":
            L.append(f"| {sub} | {r.get('status')} | - | - | - | - | - | - | - | {core['motor_torque_nm']:.3f} |")
            continue
        w = [x * 2 * math.pi / 60 for x in (lo, hi)]
        L.append(f"| {sub} | ok | {'yes' if r['limits_hold'] else 'no'} | {r['slip']:.4f} | "
                 f"{r['speed_per_rev_m'] * 1e3:.2f} | {r['motor_torque_nm']:.3f} | "
                 f"{r['speed_per_rev_m'] * lo / 60 * 1e3:.1f} / {r['speed_per_rev_m'] * hi / 60 * 1e3:.1f} | "
                 f"{2 * r['motor_torque_nm'] * w[0]:.2f} / {2 * r['motor_torque_nm'] * w[1]:.2f} | "
                 f"{r['cost_of_transport']:.2f} | {core['motor_torque_nm']:.3f} |")
    L.append("")
    L.append("![predicted slip and power](predicted_speed_power.png)\n")
    worst = {}
    for sub in ORDER:
        ok = [(m, r[sub]) for m, r in zip(ctx["payloads"], d["scan"]) if r[sub].get("status") == "ok"
              and r[sub]["limits_hold"]]
        if ok:
            m, r = max(ok, key=lambda t: t[1]["slip"])
            worst[sub] = (m, r["slip"], r["speed_per_rev_m"], r["pitch_length_m"])
    L.append("Over the payload scan, where every limit of the tier holds, the largest operating slip is "
             + "; ".join(f"{sub} {100 * w[1]:.2f}% (at {w[0]:g} kg: {w[2] * 1e3:.2f} mm per revolution against "
                         f"P = {w[3] * 1e3:.2f} mm)" for sub, w in worst.items())
             + ". Without a drawbar pull the tier's speed prediction is the pitch times the rotation rate to within "
             "that slip, so a measured speed would test mainly the no-slip kinematics and the assumed K; the power "
             "prediction rests on the friction coefficients of eq 50-51 and the compaction resistance.\n")
    L.append("What is needed for a validation: one vehicle with its screw geometry (D, h, pitch, length), its mass, "
             "the rotation rate and the measured speed (or slip) and torque or power, on a soil with Bekker and "
             "shear values. The full texts of Thoesen et al. 2019/2020 are the most likely source.\n")
    L.append("## Files\n")
    L.append("`sinkage_vs_mass.png`, `bearing_vs_element.png`, `payload_maps_tier.png`, `payload_maps_bekker.png`, "
             "`axis_sensitivity.png`, `predicted_speed_power.png`; `sweep_<variant>/` (the sweep CSVs and "
             "sweep.json); `data.json` (the scans of parts (a) and (b) and the bisection results).\n")
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(L))
    os.replace(tmp, path)


FIGURES = []  # (function, arguments) of the report's figures, filled by main()


def draw_figure(i):
    fn, fargs = FIGURES[i]
    fn(*fargs)


def main():
    t0 = time.monotonic()
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--screwprop", default=os.path.join(ROOT, "build", "release", "bin", "screwprop"))
    ap.add_argument("--problem", default=os.path.join(ROOT, "problems", "paper_maarco.yaml"))
    ap.add_argument("--study", default=os.path.join(ROOT, "problems", "paper", "study.yaml"))
    ap.add_argument("--published", default=os.path.join(ROOT, "problems", "validation", "published_helical_drives.yaml"))
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "validation"))
    ap.add_argument("--grid", type=int, default=11, help="points per axis of the D x h maps (the paper's: 6)")
    ap.add_argument("--jobs", type=int, default=2, help="sweeps and figures at a time (default 2)")
    args = ap.parse_args()
    rel = lambda p: os.path.relpath(os.path.abspath(p), ROOT)
    problem, out_root = rel(args.problem), rel(args.out)
    os.makedirs(args.out, exist_ok=True)
    with open(args.study) as f:
        study = yaml.safe_load(f)
    cli = Cli(os.path.abspath(args.screwprop), problem, jobs=max(1, args.jobs))

    base = cli.run("check", *model_sets({"sinkage": "bekker"}))
    r0 = base["results"][0]
    file_payload = base["payload_kg"]
    drive_mass = r0["drive_mass_kg"]
    # s of the file: reported as sinkage_m once any tier option is on (here the bearing check, s stays fixed).
    fixed = cli.by_substrate("check", *model_sets({"bearing_check": "on"}))["dry_sand"]
    s_paper = fixed["sinkage_m"]
    ctx = {"problem": problem, "published": rel(args.published), "s_paper": s_paper, "drive_mass": drive_mass,
           "file_payload": file_payload, "file_rover": r0["rover_mass_kg"], "git_revision": base["git_revision"],
           "max_slip": cli.run("check", *model_sets(TIER))["options"]["max_slip"],
           "D": 2 * fixed["bearing_radius_m"], "h": fixed["effective_radius_m"] - fixed["bearing_radius_m"],
           "length": drive_length(args.problem)}

    import numpy as np
    masses = [float(m) for m in np.geomspace(0.1, 300.0, 45)]
    # Denser below 5 kg, where the soft substrates bury the drive under Bekker sinkage.
    payloads = sorted({round(float(m), 9) for m in (*np.linspace(0.0, 160.0, 33), *np.linspace(0.0, 5.0, 11))})
    ctx["a"] = part_a(cli, s_paper, drive_mass, file_payload, masses)
    print("validation_study: (a) sinkage done", file=sys.stderr)
    ctx["b"] = part_b(cli, drive_mass, payloads)
    print("validation_study: (b) bearing done", file=sys.stderr)
    ctx["c"] = part_c(cli, study, out_root, args.grid)
    print("validation_study: (c) sweeps done", file=sys.stderr)
    ctx["d"] = part_d(cli, args.published, payloads)
    ctx["payloads"], ctx["masses"] = payloads, masses

    # The six figures on forked workers (scripts/workers.py), which inherit FIGURES: nothing is sent but an index.
    FIGURES[:] = [
        (figure_a, (ctx["a"], masses, s_paper, os.path.join(args.out, "sinkage_vs_mass.png"))),
        (figure_b, (ctx["b"], ctx["a"], payloads, os.path.join(args.out, "bearing_vs_element.png"))),
        (figure_c, (ctx["c"], "tier", os.path.join(args.out, "payload_maps_tier.png"),
                    "Paper rover, maximum payload under the whole terramechanics tier")),
        (figure_c, (ctx["c"], "bekker", os.path.join(args.out, "payload_maps_bekker.png"),
                    "Paper rover, maximum payload with Bekker sinkage only (model.sinkage=bekker)")),
        (figure_c_sens, (ctx["c"], os.path.join(args.out, "axis_sensitivity.png"))),
        (figure_d, (ctx["d"], payloads, os.path.join(args.out, "predicted_speed_power.png"))),
    ]
    list(workers.map_ordered(draw_figure, range(len(FIGURES)), args.jobs))

    with open(os.path.join(args.out, "data.json"), "w") as f:
        json.dump(finite_or_none({"masses_kg": masses, "payloads_kg": payloads,
                                  "a": {k: ctx["a"][k] for k in ("agree", "buried", "z")},
                                  "b": {k: ctx["b"][k] for k in ("ub1_fixed", "ub1_bekker")}}), f, indent=1)
    ctx["rev"] = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short=12", "HEAD"], capture_output=True,
                                text=True).stdout.strip()
    ctx["calls"], ctx["processes"] = cli.calls, cli.processes
    ctx["seconds"] = time.monotonic() - t0
    write_report(os.path.join(args.out, "REPORT.md"), ctx)
    print(f"validation_study: wrote {os.path.join(out_root, 'REPORT.md')} ({cli.calls} module calls, {cli.processes} sweeps, "
          f"{ctx['seconds']:.1f} s)", file=sys.stderr)


if __name__ == "__main__":
    main()
