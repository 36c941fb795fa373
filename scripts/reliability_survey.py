#!/usr/bin/env python3
"""How far the reliability-based optimum's true reliability falls from its target, over seeds of its sample.

usage: /usr/bin/python3 scripts/reliability_survey.py [--bin build/release/bin/screwprop] [--seeds 30]
           [--problem problems/maarco_design_reliability.yaml] [--substrate snow]

For each sampling (monte_carlo, lhs) and seed 1..S it runs `screwprop optimize --json` and reads the optimum's
payload and its fresh 10^4-draw Monte Carlo reliability; it prints their mean and spread beside the fixed
sample's binomial standard error sqrt(R (1 - R) / N) (docs/optimize.md "Reliability-based design").
"""
import argparse
import json
import math
import statistics
import subprocess


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default="build/release/bin/screwprop")
    ap.add_argument("--seeds", type=int, default=30)
    ap.add_argument("--problem", default="problems/maarco_design_reliability.yaml")
    ap.add_argument("--substrate", default="snow")
    args = ap.parse_args()
    print(f"{args.problem}, {args.substrate}: the optimum over {args.seeds} seeds of the fixed sample")
    print("| sampling | N | target | payload [kg] mean (sd) | fresh reliability mean (sd) | sqrt(R(1-R)/N) | within 3 se |")
    print("|---|---|---|---|---|---|---|")
    for sampling in ("monte_carlo", "lhs"):
        payloads, fresh, inside = [], [], 0
        target = samples = None
        for seed in range(1, args.seeds + 1):
            out = subprocess.run([args.bin, "optimize", args.problem, "--substrate", args.substrate, "--json",
                                  "--set", f"optimize.reliability.sampling={sampling}",
                                  "--set", f"optimize.reliability.seed={seed}"],
                                 capture_output=True, text=True, check=True)
            r = json.loads(out.stdout)["results"][0]
            rel = r["reliability"][args.substrate]
            target, samples = rel["target"], rel["samples"]
            payloads.append(r["max_payload_kg"])
            fresh.append(rel["fresh_reliability"])
            inside += rel["within_sampling_error"]
        se = math.sqrt(target * (1 - target) / samples)
        print(f"| {sampling} | {samples} | {target} | {statistics.mean(payloads):.3f} ({statistics.stdev(payloads):.3f}) | "
              f"{statistics.mean(fresh):.4f} ({statistics.stdev(fresh):.4f}) | {se:.4f} | {inside}/{args.seeds} |")


if __name__ == "__main__":
    main()
