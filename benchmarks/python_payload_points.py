#!/usr/bin/env python3
"""The Python module's payload_points against the C++ library's own time for the same points (issue 13:
within 2x), in one run so that the machine's load hits both alike. A measurement, not a test: prints the
ratios, asserts only that both sides computed the same payloads.

usage: PYTHONPATH=build/release/python /usr/bin/python3 benchmarks/python_payload_points.py
           [--timing build/release/bin/payload_points_timing] [--points 10000] [--repeats 7] [--rounds 3]

Per substrate of problems/paper_maarco.yaml: N random (D, h) points (seeded), written to a CSV at full
precision; payload_points(threads=1) timed in this process (best of --repeats), and the C++ program
benchmarks/payload_points_timing.cpp on the same file (the batch call the module makes, and a plain loop of
max_payload; best of --repeats). --rounds repeats the pair to show the noise.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.append(os.path.join(ROOT, "build", "release", "python"))
import screwprop  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--timing", default=os.path.join(ROOT, "build", "release", "bin", "payload_points_timing"))
    ap.add_argument("--problem", default=os.path.join(ROOT, "problems", "paper_maarco.yaml"))
    ap.add_argument("--points", type=int, default=10_000)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    p = screwprop.load(args.problem)
    rng = np.random.default_rng(2026)
    d = rng.uniform(0.024, 0.144, args.points)
    h = rng.uniform(0.0045, 0.027, args.points)
    keys = {"drive.ballast_diameter": d, "drive.blade_height": h}
    print(f"{args.points} points, {args.repeats} repeats (best), threads=1; "
          f"load average {os.getloadavg()[0]:.2f} at the start")
    print(f"{'substrate':12s} {'round':>5s} {'python ms':>10s} {'C++ batch ms':>13s} {'C++ loop ms':>12s} "
          f"{'py/batch':>9s} {'py/loop':>8s}")
    worst = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        csv_path = os.path.join(tmp, "points.csv")
        with open(csv_path, "w") as f:
            f.write(",".join(keys) + "\n")
            for row in zip(*keys.values()):
                f.write(",".join(f"{x!r}" for x in row) + "\n")
        for sub in p.substrates:
            for rnd in range(1, args.rounds + 1):
                best = float("inf")
                for _ in range(args.repeats):
                    t0 = time.perf_counter()
                    r = screwprop.payload_points(p, sub, keys, threads=1)
                    best = min(best, time.perf_counter() - t0)
                ok = r["status"] == 0
                py_sum = float(np.sum(r["max_payload_kg"][ok]))
                out = subprocess.run([args.timing, args.problem, sub, csv_path, str(args.repeats)], check=True,
                                     capture_output=True, text=True).stdout
                cpp = json.loads(out)
                # The same numbers: the module's payloads summed in the C++ order would be identical; NumPy's
                # pairwise sum differs in the last bits only.
                for k in ("sum_batch_kg", "sum_loop_kg"):
                    if abs(cpp[k] - py_sum) > 1e-9 * max(1.0, abs(py_sum)):
                        sys.exit(f"{sub}: the C++ {k} {cpp[k]!r} is not the module's {py_sum!r}")
                worst = max(worst, best / cpp["batch_s"])
                print(f"{sub:12s} {rnd:5d} {1e3 * best:10.2f} {1e3 * cpp['batch_s']:13.2f} {1e3 * cpp['loop_s']:12.2f} "
                      f"{best / cpp['batch_s']:9.3f} {best / cpp['loop_s']:8.3f}")
    print(f"largest ratio python / C++ batch: {worst:.3f} (target <= 2)")


if __name__ == "__main__":
    main()
