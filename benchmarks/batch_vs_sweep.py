#!/usr/bin/python3
"""Issue 12's batch target on whole processes: a 10^4-case payload batch (100 x 100 designs of the paper's
problem on snow, one case each) against `screwprop sweep` over the same designs, CSV written. The two run in
turn, pair by pair, so that a drift of the machine's speed falls on both; the CPU of each process (user +
system, from the kernel's accounting of the finished child) gives a ratio per pair, and the median ratio is
the figure (target: within 2x).

usage: /usr/bin/python3 benchmarks/batch_vs_sweep.py [--build build/release] [--pairs 11] [--json FILE]
"""
import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PROBLEM = os.path.join(ROOT, "problems", "paper_maarco.yaml")
X, Y = ("drive.ballast_diameter", "24 mm", "144 mm", 100), ("drive.blade_height", "4.5 mm", "27 mm", 100)


def manifest(path):
    with open(path, "w") as f:
        f.write("name: grid10k\nstudies:\n  - name: grid\n    kind: payload\n"
                f"    problems: [{PROBLEM}]\n    substrates: [snow]\n    parameters:\n"
                f"      {X[0]}: {{range: [{X[1]}, {X[2]}, {X[3]}]}}\n"
                f"      {Y[0]}: {{range: [{Y[1]}, {Y[2]}, {Y[3]}]}}\n")


def cpu_of(argv):
    """(CPU seconds, wall seconds) of one run of `argv` as a child process; fails loudly on a non-zero exit."""
    before, t0 = resource.getrusage(resource.RUSAGE_CHILDREN), time.perf_counter()
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), wall


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--pairs", type=int, default=11)
    ap.add_argument("--json", help="write the pairs and the medians here")
    args = ap.parse_args()
    exe = os.path.join(args.build, "bin", "screwprop")
    if not os.path.exists(exe):
        sys.exit(f"batch_vs_sweep: no {exe}: build first (cmake --build --preset release)")
    pairs = []
    with tempfile.TemporaryDirectory(prefix="screwprop-batch-vs-sweep-") as tmp:
        m = os.path.join(tmp, "grid.batch.yaml")
        manifest(m)
        batch = lambda out: [exe, "batch", m, "--out", out, "--quiet", "-j", "1"]
        sweep = lambda out: [exe, "sweep", PROBLEM, "--substrate", "snow",
                             "--x", f"{X[0]}={X[1].replace(' ', '')}:{X[2].replace(' ', '')}:{X[3]}",
                             "--y", f"{Y[0]}={Y[1].replace(' ', '')}:{Y[2].replace(' ', '')}:{Y[3]}", "--out", out]
        for k in range(args.pairs + 1):  # the first pair warms the page cache and is not counted
            outs = os.path.join(tmp, f"b{k}"), os.path.join(tmp, f"s{k}")
            b, s = cpu_of(batch(outs[0])), cpu_of(sweep(outs[1]))
            rows = sum(1 for _ in open(os.path.join(outs[0], "results.csv"))) - 1
            points = sum(1 for _ in open(os.path.join(outs[1], "snow.csv"))) - 1
            if rows != 10_000 or points != 10_000:
                sys.exit(f"batch_vs_sweep: {rows} batch rows and {points} sweep points, not 10 000 each")
            for o in outs:
                shutil.rmtree(o)
            if k:
                pairs.append({"batch_cpu_s": b[0], "batch_wall_s": b[1], "sweep_cpu_s": s[0], "sweep_wall_s": s[1],
                              "ratio_cpu": b[0] / s[0] if s[0] > 0 else None})
    ratios = [p["ratio_cpu"] for p in pairs if p["ratio_cpu"] is not None]
    result = {"cases": 10_000, "pairs": pairs, "load_average": list(os.getloadavg()),
              "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
              "median_ratio_cpu": statistics.median(ratios), "min_ratio_cpu": min(ratios), "max_ratio_cpu": max(ratios),
              "median_batch_cpu_s": statistics.median(p["batch_cpu_s"] for p in pairs),
              "median_sweep_cpu_s": statistics.median(p["sweep_cpu_s"] for p in pairs)}
    print(f"batch_vs_sweep: {len(pairs)} pairs, CPU batch {result['median_batch_cpu_s']:.3f} s, sweep "
          f"{result['median_sweep_cpu_s']:.3f} s (medians); batch/sweep {result['median_ratio_cpu']:.2f}x median "
          f"({result['min_ratio_cpu']:.2f}-{result['max_ratio_cpu']:.2f}), target 2x")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=1)


if __name__ == "__main__":
    main()
