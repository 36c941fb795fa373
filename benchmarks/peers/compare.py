#!/usr/bin/python3
"""screwprop against its vectorised NumPy peer, side by side in one run, per point (docs/benchmarks.md "Peers").

    PYTHONPATH=build/release/python /usr/bin/python3 benchmarks/peers/compare.py [--build build/release]
        [--sizes 10000 1000000] [--repeat 3] [--json results/peers/compare.json]

Three pairs, each at every size n (random designs in the paper's box for the in-process pair, a sqrt(n) x
sqrt(n) grid for the whole-process pair, dry sand, the paper's problem):
  1. in-process: the peer's max_payload() against the C++ batch `screwprop.payload_points(threads=1)`;
  2. whole process, CSV written: `screwprop sweep` against `peer_sweep.py` with the same axes.
Times are CPU seconds (user + system; the machine is shared, so CPU time is what one core spends) and wall
seconds, the best of `--repeat` runs; the ratios are peer / screwprop, so > 1 means screwprop is faster.
"""
import argparse
import json
import math
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import peer_model as pm  # noqa: E402

PROBLEM = os.path.join(ROOT, "problems", "paper_maarco.yaml")
SUBSTRATE = "dry_sand"
BOX = {"drive.ballast_diameter": (0.024, 0.144), "drive.blade_height": (0.0045, 0.027)}  # the paper's 0.5x-3x


def best_of(repeat, fn):
    """(CPU seconds, wall seconds, result) of the fastest of `repeat` calls of fn() in this process."""
    best = None
    for _ in range(repeat):
        c0, w0 = time.process_time(), time.perf_counter()
        out = fn()
        c, w = time.process_time() - c0, time.perf_counter() - w0
        if best is None or c < best[0]:
            best = (c, w, out)
    return best


def child_best_of(repeat, argv):
    """(CPU seconds, wall seconds) of the fastest of `repeat` runs of a whole process (its children too)."""
    best = None
    for _ in range(repeat):
        r0, w0 = resource.getrusage(resource.RUSAGE_CHILDREN), time.perf_counter()
        subprocess.run(argv, check=True, stdout=subprocess.DEVNULL)
        r1, w = resource.getrusage(resource.RUSAGE_CHILDREN), time.perf_counter() - w0
        c = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
        if best is None or c < best[0]:
            best = (c, w)
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--sizes", type=int, nargs="+", default=[10_000, 1_000_000])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", default=os.path.join(ROOT, "results", "peers", "compare.json"))
    a = ap.parse_args()
    sys.path.insert(0, os.path.join(a.build, "python"))
    import screwprop  # noqa: E402  (build/release/python)

    exe = os.path.join(a.build, "bin", "screwprop")
    peer = pm.Problem(PROBLEM)
    problem = screwprop.load(PROBLEM)
    rng = np.random.default_rng(12)
    rows = []
    for n in a.sizes:
        designs = {k: rng.uniform(lo, hi, n) for k, (lo, hi) in BOX.items()}
        pc, pw, (pm_m, pm_s, _) = best_of(a.repeat, lambda: pm.max_payload(peer, SUBSTRATE, designs))
        kc, kw, k = best_of(a.repeat, lambda: screwprop.payload_points(problem, SUBSTRATE, designs, threads=1))
        ok = pm_s == pm.OK
        agree = float(np.max(np.abs(pm_m[ok] - k["max_payload_kg"][ok]) / k["max_payload_kg"][ok]))
        side = int(round(math.sqrt(n)))
        axes = ["--x", f"drive.ballast_diameter=0.5x:3x:{side}", "--y", f"drive.blade_height=0.5x:3x:{side}",
                "--substrate", SUBSTRATE]
        with tempfile.TemporaryDirectory() as tmp:
            sc, sw = child_best_of(a.repeat, [exe, "sweep", PROBLEM, *axes, "--out", os.path.join(tmp, "cpp")])
            qc, qw = child_best_of(a.repeat, [sys.executable, os.path.join(HERE, "peer_sweep.py"), PROBLEM, *axes,
                                              "--out", os.path.join(tmp, "peer"), "--quiet"])
        row = {
            "designs": n, "grid_points": side * side,
            "in_process": {"peer_cpu_s": pc, "peer_wall_s": pw, "kernel_cpu_s": kc, "kernel_wall_s": kw,
                           "peer_ns_per_design": 1e9 * pc / n, "kernel_ns_per_design": 1e9 * kc / n,
                           "ratio_cpu": pc / kc, "max_relative_difference": agree},
            "whole_process": {"peer_script_cpu_s": qc, "peer_script_wall_s": qw, "sweep_cpu_s": sc, "sweep_wall_s": sw,
                              "peer_ns_per_point": 1e9 * qc / side ** 2, "sweep_ns_per_point": 1e9 * sc / side ** 2,
                              "ratio_cpu": qc / sc, "ratio_wall": qw / sw},
        }
        rows.append(row)
        ip, wp = row["in_process"], row["whole_process"]
        print(f"n = {n:>9,}  in-process: peer {ip['peer_ns_per_design']:8.0f} ns, kernel {ip['kernel_ns_per_design']:8.0f} ns"
              f" per design, ratio {ip['ratio_cpu']:5.2f}x (CPU; payloads agree to {agree:.1e})")
        print(f"{'':14s}whole process ({side}x{side} grid, CSV): peer script {qc:7.3f} s, sweep {sc:7.3f} s CPU,"
              f" ratio {wp['ratio_cpu']:5.2f}x CPU, {wp['ratio_wall']:5.2f}x wall")
    load = os.getloadavg()
    out = {"machine": {"cpus": os.cpu_count(), "processor": platform.processor() or platform.machine(),
                       "python": platform.python_version(), "numpy": np.__version__, "load_average": load},
           "date": time.strftime("%Y-%m-%d %H:%M"), "substrate": SUBSTRATE, "repeat": a.repeat, "rows": rows}
    os.makedirs(os.path.dirname(os.path.abspath(a.json)), exist_ok=True)
    with open(a.json, "w") as f:
        json.dump(out, f, indent=2)
    print(f"load average {load[0]:.1f} {load[1]:.1f} {load[2]:.1f}; wrote {os.path.relpath(a.json)}")


if __name__ == "__main__":
    main()
