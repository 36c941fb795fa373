#!/usr/bin/python3
"""Every solver on every example problem: success, optimum and time (docs/benchmarks.md "Solver survey").

    /usr/bin/python3 scripts/solver_survey.py [--exe build/release/bin/screwprop] [--starts 8] [--repeat 3]
        [--out results/solver_survey]

Cases: each problems/*.yaml with an `optimize:` section, per substrate it lists and --all-terrain; each from
the file's start (--starts 1) and from seeded multi-starts (--starts N, each of --seeds). A solver *succeeds* on a case when it
reports `converged` and its payload is within 1e-6 relative of the best converged payload of all solvers on
that case. Time: the CPU time of the whole `optimize` process (best of --repeat runs) divided by the optimisations it
ran (so it includes start-up and reading the files, ~10 ms), and the solver's own wall `seconds` of the
result JSON. Solvers a problem's formulation does not admit (exit 2) are left out of its cases.
"""
import argparse
import glob
import json
import os
import resource
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SOLVERS = [("ipopt", ["--solver", "ipopt", "--hessian", "exact"]),
           ("ipopt-lbfgs", ["--solver", "ipopt", "--hessian", "lbfgs"]),
           ("slsqp", ["--solver", "slsqp"]), ("mma", ["--solver", "mma"]),
           ("cobyla", ["--solver", "cobyla"]), ("isres", ["--solver", "isres"])]
TOL = 1e-6


def run(exe, args):
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    p = subprocess.run([exe, "optimize", *args, "--json"], capture_output=True, text=True)
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    try:
        return json.loads(p.stdout)["results"], cpu, p.returncode, p.stderr
    except (json.JSONDecodeError, KeyError):
        return None, cpu, p.returncode, p.stderr


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--exe", default=os.path.join(ROOT, "build", "release", "bin", "screwprop"))
    ap.add_argument("--starts", type=int, default=8)
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3], help="seeds of the multi-starts")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "solver_survey"))
    a = ap.parse_args()
    problems = [f for f in sorted(glob.glob(os.path.join(ROOT, "problems", "*.yaml")))
                if any(line.startswith("optimize:") for line in open(f))]
    records = []
    for path in problems:
        rel = os.path.relpath(path, ROOT)
        for mode in ["per_substrate", "all_terrain"]:
            for starts, seed in [(1, 1)] + [(a.starts, s) for s in a.seeds]:
                for name, flags in SOLVERS:
                    args = [path, *flags, "--starts", str(starts), "--seed", str(seed)]
                    if mode == "all_terrain":
                        args.append("--all-terrain")
                    best = None
                    for _ in range(a.repeat):
                        results, cpu, code, err = run(a.exe, args)
                        if best is None or cpu < best[1]:
                            best = (results, cpu, code, err)
                    results, cpu, code, err = best
                    # A solver the problem's formulation does not admit (the tier's simultaneous formulation
                    # needs equality constraints) is refused with exit 2: not applicable, not a failure.
                    refused = code == 2 and "formulation" in err
                    for r in results or [{"substrate": "all", "status": "n/a" if refused else f"exit {code}"}]:
                        sub = "all terrain" if mode == "all_terrain" else r.get("substrate", "?")
                        records.append({"problem": rel, "case": sub, "starts": starts, "seed": seed, "solver": name,
                                        "status": r.get("status"), "payload_kg": r.get("max_payload_kg"),
                                        "seconds": r.get("seconds"), "process_cpu_s": cpu,
                                        "cpu_s_per_optimisation": cpu / max(len(results or []), 1),
                                        "process_results": len(results or [])})
                    print(f"{rel} {mode} starts={starts} seed={seed} {name}: exit {code}, {cpu:.2f} s CPU", file=sys.stderr)
    # The reference optimum per case (problem, case, starts): the converged payload that most solvers agree on
    # to TOL (the larger on a tie), so that one solver a hair outside the feasible set does not set it.
    found = {}
    for r in records:
        if r["status"] == "converged" and r["payload_kg"] is not None:
            found.setdefault((r["problem"], r["case"], r["starts"], r["seed"]), []).append(r["payload_kg"])
    close = lambda u, v: abs(u - v) <= TOL * max(abs(v), 1e-12)
    best = {k: max(v, key=lambda x: (sum(close(y, x) for y in v), x)) for k, v in found.items()}
    records = [r for r in records if r["status"] != "n/a"]
    for r in records:
        b = best.get((r["problem"], r["case"], r["starts"], r["seed"]))
        r["reference_kg"] = b
        r["success"] = bool(r["status"] == "converged" and b is not None and r["payload_kg"] is not None
                            and abs(r["payload_kg"] - b) <= TOL * max(abs(b), 1e-12))
    # Per solver: successes over cases, median solve seconds, total process CPU (divided per result).
    summary = {}
    for name, _ in SOLVERS:
        mine = [r for r in records if r["solver"] == name]
        secs = sorted(r["cpu_s_per_optimisation"] for r in mine if r["seconds"] is not None)
        summary[name] = {
            "cases": len(mine),
            "successes": sum(r["success"] for r in mine),
            "successes_single_start": sum(r["success"] for r in mine if r["starts"] == 1),
            "successes_multi_start": sum(r["success"] for r in mine if r["starts"] != 1),
            "cases_single_start": sum(r["starts"] == 1 for r in mine),
            "median_seconds": secs[len(secs) // 2] if secs else None,
            "max_seconds": secs[-1] if secs else None,
            "failures": [f"{r['problem']} {r['case']} starts={r['starts']} seed={r['seed']}: {r['status']} {r['payload_kg']}"
                         for r in mine if not r["success"]],
        }
    os.makedirs(a.out, exist_ok=True)
    out = {"date": time.strftime("%Y-%m-%d %H:%M"), "load_average": os.getloadavg(), "tolerance": TOL,
           "multi_starts": a.starts, "repeat": a.repeat, "summary": summary, "records": records}
    with open(os.path.join(a.out, "survey.json"), "w") as f:
        json.dump(out, f, indent=2)
    print("| solver | success (of cases) | from the file's start | multi-start | CPU per optimisation, median | max |")
    print("|---|---|---|---|---|---|")
    for name, s in summary.items():
        half = s["cases_single_start"]
        med = f"{1e3 * s['median_seconds']:.2f} ms" if s["median_seconds"] is not None else "-"
        mx = f"{1e3 * s['max_seconds']:.1f} ms" if s["max_seconds"] is not None else "-"
        print(f"| {name} | {s['successes']}/{s['cases']} | {s['successes_single_start']}/{half} | "
              f"{s['successes_multi_start']}/{s['cases'] - half} | {med} | {mx} |")
    for name, s in summary.items():
        for f in s["failures"]:
            print(f"  {name}: {f}")
    print(f"wrote {os.path.relpath(os.path.join(a.out, 'survey.json'))}; load average {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
