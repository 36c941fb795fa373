#!/usr/bin/python3
"""docs/benchmarks.md's tables, and those of docs/batch.md "Speed" and docs/performance.md "Measured", written
from a stored benchmark run (results/benchmarks/), never typed.

usage: /usr/bin/python3 scripts/benchmark_report.py --run [--repetitions 3] [--build build/release]
           run every Google Benchmark program and the peers' comparison, store their JSON under
           results/benchmarks/, then rewrite the tables (the one command to refresh the page; minutes)
       /usr/bin/python3 scripts/benchmark_report.py --write    rewrite the tables from the stored JSON
       /usr/bin/python3 scripts/benchmark_report.py --check    exit 1 when a table differs from the stored JSON (a test)

Stored: results/benchmarks/NAME.json (`build/release/bin/NAME_benchmark --benchmark_format=json
--benchmark_repetitions=R --benchmark_report_aggregates_only=true`, the single-thread programs pinned to one
core with taskset), results/benchmarks/peers.json (benchmarks/peers/compare.py --json) and
results/benchmarks/batch_vs_sweep.json (benchmarks/batch_vs_sweep.py --json: the batch target on whole processes),
results/benchmarks/machine.json (lscpu's model, cores, memory, the compiler, the load average before and after
the run, the date and the git revision). The solver survey's table is rendered from
results/solver_survey/survey.json (scripts/solver_survey.py makes it).
"""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

from generated_blocks import ROOT, arguments, update

STORE = os.path.join(ROOT, "results", "benchmarks")
DOC = "docs/benchmarks.md"
# (program, pinned to one core): the batch program runs -j 1 and -j 2 and takes both cores.
PROGRAMS = [("model", True), ("optimize", True), ("replay", True), ("kernel", True), ("batch", False)]
# Benchmarks left out of a program's run, with why (program: a --benchmark_filter); none at present.
FILTERS = {}

# What each benchmark does and the target it was given (None: no target). Keys are regular expressions on
# the benchmark's name (without the aggregate suffix); the first that matches is used.
WHAT = [
    (r"BM_CheckDesign$", "one `check`: geometry, steady state, tensor, eigenvalues, strength", 200e-9),
    (r"BM_MaxPayload$", "one maximum payload", 5e-6),
    (r"BM_PaperStudy$", "the paper's 144-point study", 1e-3),
    (r"BM_BladeForceWindow$", "both edges of N_fail(W)", None),
    (r"BM_TierMaxPayload$", "one tier `payload` (docs/model.md §9.5): maarco_terramechanics.yaml, dry sand", 20e-6),
    (r"BM_OptimizeTwoVariables/0/0$", "paper problem (D, h), dry sand, Ipopt L-BFGS", 20e-3),
    (r"BM_OptimizeTwoVariables/0/1$", "the same, Ipopt exact Hessian (Ipopt's default)", 20e-3),
    (r"BM_OptimizeTwoVariables/1/0$", "the same, SLSQP", 5e-3),
    (r"BM_OptimizeTwoVariables/", "the same, MMA (inside AUGLAG)", None),
    (r"BM_Hs071/", "HS071", None),
    (r"BM_DesignJacobian$", "AutoDiff Jacobian of the design constraints", None),
    (r"BM_DesignParameterJacobian$", "the same chain seeded with the parameters (sensitivities)", None),
    (r"BM_DesignHessian$", "exact Hessian of the Lagrangian, nested AutoDiff", None),
    (r"BM_OptimizeTier/0$", "maarco_terramechanics.yaml on dry sand, Ipopt (L-BFGS): construction, solve, "
                            "verification, sensitivities", 30e-3),
    (r"BM_OptimizeTier/", "the same with SLSQP", None),
    (r"BM_TierDesignJacobian$", "the tier's AutoDiff Jacobian (Bekker integral and its partials)", None),
    (r"BM_TierDesignConstraints$", "the tier's rows once (one Bekker quadrature)", None),
    (r"BM_TierDesignProblemConstruction$", "the tier problem alone: start payload searches, feasible start", None),
    (r"BM_Replay30sStraight$", "30 s straight under speed control", 50e-3),
    (r"BM_Replay30sTurn$", "30 s turn", 200e-3),
    (r"BM_Replay1000sStraightHeading$", "1 000 s straight at the snow optimum under heading control", None),
    (r"BM_Replay30sStraightTerramechanics$", "30 s straight under the terramechanics tier (Janosi slip)", None),
    (r"BM_Payload10000/", "a 10 000-case `payload` batch, every case file written", 1.0),
    (r"BM_Sweep10000", "the same 10 000 designs through `run_sweep` (no CSV), the floor of the line above", None),
    (r"BM_Payload100000/", "a 100 000-case `payload` batch", None),
    (r"BM_Optimize1000/", "a 1 000-case `optimize` batch", 10.0),
    (r"BM_PayloadBatch", "the batch kernel's maximum payloads (docs/performance.md)", None),
    (r"BM_CheckBatch", "the batch kernel's checks", None),
    (r"BM_PayloadColumns", "maximum payloads into columns", None),
    (r"BM_CheckColumnsAll", "checks into every column", None),
    (r"BM_CheckColumns", "checks into the utilisation column", None),
]
UNIT = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def run_program(build, name, pinned, repetitions):
    exe = os.path.join(build, "bin", f"{name}_benchmark")
    argv = [exe, "--benchmark_format=json", f"--benchmark_repetitions={repetitions}",
            "--benchmark_report_aggregates_only=true"] + ([f"--benchmark_filter={FILTERS[name]}"] if name in FILTERS else [])
    if pinned and shutil.which("taskset"):
        argv = ["taskset", "-c", str(os.cpu_count() - 1)] + argv
    print(f"benchmark_report: {' '.join(os.path.relpath(a, ROOT) if a == exe else a for a in argv)}", flush=True)
    # A private TMPDIR: batch_benchmark writes its batches under the temporary folder, which other runs share.
    with tempfile.TemporaryDirectory(prefix="screwprop-bench-") as tmp:
        data = json.loads(subprocess.run(argv, check=True, stdout=subprocess.PIPE, text=True,
                                         env=dict(os.environ, TMPDIR=tmp)).stdout)
    data["context"]["executable"] = os.path.relpath(exe, ROOT)  # no machine's absolute path in results/
    data["context"].pop("host_name", None)
    data["context"]["pinned"] = pinned
    return data


def lscpu():
    out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout if shutil.which("lscpu") else ""
    fields = dict(re.findall(r"^([^:\n]+):\s*(.*)$", out, re.M))
    return {k: fields.get(k) for k in ["Model name", "CPU(s)", "Thread(s) per core", "Hypervisor vendor"]}


def machine(build, load_before):
    mem = 0
    if os.path.exists("/proc/meminfo"):
        mem = int(re.search(r"MemTotal:\s+(\d+)", open("/proc/meminfo").read()).group(1)) * 1024
    cache = os.path.join(build, "CMakeCache.txt")
    compiler = ""
    if os.path.exists(cache):
        m = re.search(r"^CMAKE_CXX_COMPILER:\w+=(.*)$", open(cache).read(), re.M)
        if m:
            compiler = subprocess.run([m.group(1), "--version"], capture_output=True, text=True).stdout.split("\n")[0]
    revision = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True).stdout.strip()
    os_name = ""
    if os.path.exists("/etc/os-release"):
        m = re.search(r'^PRETTY_NAME="?([^"\n]*)', open("/etc/os-release").read(), re.M)
        os_name = m.group(1) if m else ""
    return {"cpu": lscpu(), "cores": os.cpu_count(), "memory_gib": round(mem / 2 ** 30, 1), "os": os_name,
            "compiler": compiler, "build_type": "Release (CMake preset release)", "revision": revision,
            "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "load_average_before": load_before,
            "load_average_after": list(os.getloadavg())}


def run_all(build, repetitions, only):
    os.makedirs(STORE, exist_ok=True)
    load_before = list(os.getloadavg())
    for name, pinned in PROGRAMS:
        if only and name not in only:
            continue
        data = run_program(build, name, pinned, repetitions)
        with open(os.path.join(STORE, f"{name}.json"), "w") as f:
            json.dump(data, f, indent=1)
    if not only or "peers" in only:
        subprocess.run([sys.executable, os.path.join(ROOT, "benchmarks", "peers", "compare.py"), "--build", build,
                        "--repeat", str(repetitions), "--json", os.path.join(STORE, "peers.json")], check=True,
                       env=dict(os.environ, PYTHONPATH=os.path.join(build, "python"), PYTHONDONTWRITEBYTECODE="1"))
    if not only or "batch_vs_sweep" in only:
        subprocess.run([sys.executable, os.path.join(ROOT, "benchmarks", "batch_vs_sweep.py"), "--build", build,
                        "--pairs", str(7 * repetitions), "--json", os.path.join(STORE, "batch_vs_sweep.json")], check=True)
    with open(os.path.join(STORE, "machine.json"), "w") as f:
        json.dump(machine(build, load_before), f, indent=1)


def load(name):
    with open(os.path.join(STORE, f"{name}.json")) as f:
        return json.load(f)


def seconds(text):
    """A time in seconds as text with three significant figures and its unit."""
    for unit, scale in [("s", 1.0), ("ms", 1e-3), ("µs", 1e-6), ("ns", 1e-9)]:
        if text >= scale:
            return f"{text / scale:.3g} {unit}"
    return f"{text / 1e-9:.3g} ns"


def describe(name):
    for pattern, what, target in WHAT:
        if re.search(pattern, name):
            return what, target
    return "", None


def medians(data):
    """Per benchmark (its run name), the median over the repetitions (or the one run)."""
    out = {}
    for b in data["benchmarks"]:
        if b.get("aggregate_name") == "median" or b.get("run_type") == "iteration":
            out.setdefault(b["run_name"], b)
    return out


def run_started(data):
    c = data["context"]
    return f"started {c['date']}, load average {' '.join(f'{x:.1f}' for x in c.get('load_avg', []))}"


def benchmark_table(data):
    """One row per benchmark: median CPU and wall time over the repetitions, and the target's verdict."""
    rows = []
    for name, b in medians(data).items():
        scale = UNIT[b.get("time_unit", "ns")]
        cpu, wall = b["cpu_time"] * scale, b["real_time"] * scale
        what, target = describe(name)
        extra = [f"{k} {b[k]:.0f}" for k in ["evaluations", "steps", "rhs", "cases"] if k in b]
        extra += [f"{k.replace('_', ' ')} {seconds(b[k])}" for k in ["time_per_design", "per_case"] if k in b]
        extra += [f"peak RSS {b['peak_rss_mb']:.0f} MB"] if "peak_rss_mb" in b else []
        label = f"{b['label']}" if b.get("label") else ""
        detail = "; ".join(filter(None, [what, label, ", ".join(extra)]))
        verdict = "–" if target is None else f"≤ {seconds(target)}: " + ("met" if cpu <= target else "**missed**")
        rows.append(f"| {name} | {detail} | {seconds(cpu)} | {seconds(wall)} | {verdict} |")
    c = data["context"]
    return (f"`{c['executable']}`{', pinned to one core' if c.get('pinned') else ''}, {run_started(data)}:\n\n"
            "| benchmark | what | CPU, median | wall, median | target (CPU) |\n|---|---|---|---|---|\n"
            + "\n".join(rows))


def named(data, prefix):
    """The median of the first benchmark whose run name starts with `prefix`, or None."""
    return next((b for n, b in medians(data).items() if n.startswith(prefix)), None)


def verdict(ok):
    return "met" if ok else "**missed**"


def batch_speed():
    """docs/batch.md "Speed": the stored batch run in process, with the batch targets it measures."""
    data = load("batch")
    rows = []
    for name, b in medians(data).items():
        scale = UNIT[b.get("time_unit", "ns")]
        per = seconds(b["per_case"]) if "per_case" in b else "–"
        rss = f"{b['peak_rss_mb']:.0f} MB" if "peak_rss_mb" in b else "–"
        label = f" ({b['label']})" if b.get("label") else ""
        rows.append(f"| {name.split('/iterations')[0]}{label} | {describe(name)[0]} | {seconds(b['cpu_time'] * scale)} | "
                    f"{seconds(b['real_time'] * scale)} | {per} | {rss} |")
    text = (f"`batch_benchmark` in the stored run (results/benchmarks/batch.json, {run_started(data)}), medians; "
            "CPU of all threads of the process, the manifest already read, journal and tables written; per case "
            "of the CPU, or of the wall time for `BM_Optimize1000`, whose Ipopt cases run in worker processes "
            "that the CPU column does not count:\n\n"
            "| benchmark (/-j) | what | CPU | wall | per case | peak RSS of the process so far |\n"
            "|---|---|---|---|---|---|\n" + "\n".join(rows))
    batch, sweep = named(data, "BM_Payload10000/1/"), named(data, "BM_Sweep10000")
    notes = []
    if batch and sweep:
        notes.append(f"In process a payload case costs {batch['per_case'] / sweep['per_case']:.1f}x a point of the "
                     "sweep over the same designs (the journal record, the table rows and the bookkeeping; the target "
                     "of 2x is on whole processes, which share the start-up).")
    if os.path.exists(os.path.join(STORE, "batch_vs_sweep.json")):
        w = load("batch_vs_sweep")
        notes.append(f"On whole processes (benchmarks/batch_vs_sweep.py, {w['date']}, load average "
                     f"{w['load_average'][0]:.1f}): the 10^4-case payload batch takes {w['median_batch_cpu_s'] * 1e3:.0f} ms "
                     f"of CPU and `screwprop sweep` over the same designs, CSV written, {w['median_sweep_cpu_s'] * 1e3:.0f} ms; "
                     f"batch/sweep {w['median_ratio_cpu']:.2f}x, the median of {len(w['pairs'])} pairs run in turn "
                     f"({w['min_ratio_cpu']:.2f}-{w['max_ratio_cpu']:.2f}; target 2x: {verdict(w['median_ratio_cpu'] <= 2)}).")
    big = named(data, "BM_Payload100000/")
    if big:
        notes.append(f"The 10^5-case batch's process peaks at {big['peak_rss_mb']:.0f} MB, all benchmarks before it "
                     f"included (target 60 MB: {verdict(big['peak_rss_mb'] <= 60)}).")
    one, two = named(data, "BM_Optimize1000/1/2/"), named(data, "BM_Optimize1000/2/2/")
    if one and two:
        ratio = one["real_time"] / two["real_time"]
        notes.append(f"The 1 000-case Ipopt batch runs {ratio:.2f}x faster in wall time with -j 2 than with -j 1 "
                     f"(target 1.7x: {verdict(ratio >= 1.7)}; it needs a free second core).")
    else:
        notes.append("The 1 000-case Ipopt batch (`BM_Optimize1000`) is not in the stored run.")
    return text + "\n\n" + " ".join(notes)


def kernel_speed():
    """docs/performance.md "Measured": the kernel's time per design per target, its share and evaluations."""
    data = load("kernel")
    med = medians(data)
    names = ["BM_PayloadBatch", "BM_PayloadColumns", "BM_CheckBatch", "BM_CheckColumns", "BM_CheckColumnsAll"]
    targets = sorted({n.split("/")[1] for n in med if "/" in n and n.startswith("BM_PayloadBatchKernel/")},
                     key=lambda t: -named(data, f"BM_PayloadBatchKernel/{t}")["time_per_design"])
    def cell(name):
        b = med.get(name)
        return seconds(b["time_per_design"]) if b else "–"
    head = ["scalar loop", "kernel (dispatched)"] + [f"kernel on {t}" for t in targets]
    rows = []
    for n in names:
        rows.append(f"| {n[3:]} | {cell(n + 'Scalar')} | {cell(n + 'Kernel')} | "
                    + " | ".join(cell(f"{n}Kernel/{t}") for t in targets) + " |")
    kernel, scalar = med["BM_PayloadBatchKernel"], med["BM_PayloadBatchScalar"]
    check = med["BM_CheckColumnsKernel"]
    payload = med["BM_PayloadColumnsKernel"]
    return (f"`kernel_benchmark` in the stored run (results/benchmarks/kernel.json, {run_started(data)}), CPU per "
            "design, medians; a column form's name says which columns (`CheckColumns`: the state and U):\n\n"
            "| per design | " + " | ".join(head) + " |\n|---|" + "---|" * len(head) + "\n" + "\n".join(rows) +
            f"\n\nOn the paper grid the kernel answers {100 * kernel['kernel_share']:.2f} % of the payloads itself "
            f"(the rest fall back), and a lane makes {kernel['evaluations']:.1f} margin evaluations per design "
            f"against the scalar search's {scalar['evaluations']:.1f}. Targets of issue 12, one core: check "
            f"{seconds(check['time_per_design'])} through the columns (≤ 20 ns: {verdict(check['time_per_design'] <= 20e-9)}), "
            f"max payload {seconds(payload['time_per_design'])} (≤ 250 ns: {verdict(payload['time_per_design'] <= 250e-9)}).")


def machine_text():
    m = load("machine")
    cpu = m["cpu"]
    reps = sorted({b.get("repetitions", 1) for name, _ in PROGRAMS for b in load(name)["benchmarks"]})
    before, after = m["load_average_before"], m["load_average_after"]
    return (f"The last `--run` ({m['date']}, revision {m['revision']}; each table says when its program started): "
            f"{cpu.get('Model name')} "
            f"({m['cores']} cores{', ' + cpu['Hypervisor vendor'] + ' guest' if cpu.get('Hypervisor vendor') else ''}), "
            f"{m['memory_gib']} GiB, {m['os']}, {m['compiler']}, {m['build_type']}. "
            f"Load average (1, 5, 15 min) {before[0]:.1f} {before[1]:.1f} {before[2]:.1f} before the run and "
            f"{after[0]:.1f} {after[1]:.1f} {after[2]:.1f} after it. Medians of "
            f"{'/'.join(map(str, reps))} repetitions; the single-thread programs pinned to one core (taskset).")


def peers_table():
    p = load("peers")
    rows = []
    for r in p["rows"]:
        ip, wp = r["in_process"], r["whole_process"]
        rows.append(f"| {r['designs']:,} | {ip['peer_ns_per_design']:.0f} ns | {ip['kernel_ns_per_design']:.0f} ns | "
                    f"{ip['ratio_cpu']:.2f} | {ip['max_relative_difference']:.1e} | {wp['peer_script_cpu_s']:.3g} s | "
                    f"{wp['sweep_cpu_s']:.3g} s | {wp['ratio_cpu']:.2f} | {wp['ratio_wall']:.2f} |")
    load_avg = p["machine"]["load_average"]
    return (f"`compare.py --repeat {p['repeat']}`, {p['date']}, load average {load_avg[0]:.1f} at its end; "
            f"CPU per design, best of {p['repeat']}:\n\n"
            "| n | in-process: peer | C++ via `payload_points` | ratio (target ≥ 10) | payloads differ by | "
            "whole process: peer script | `sweep` | ratio CPU (target ≥ 10 at 10⁶) | ratio wall |\n"
            "|---|---|---|---|---|---|---|---|---|\n" + "\n".join(rows))


def survey_table():
    with open(os.path.join(ROOT, "results", "solver_survey", "survey.json")) as f:
        s = json.load(f)
    rows = []
    for name, v in s["summary"].items():
        half = v["cases_single_start"]
        med = seconds(v["median_seconds"]) if v["median_seconds"] is not None else "-"
        mx = seconds(v["max_seconds"]) if v["max_seconds"] is not None else "-"
        rows.append(f"| {name} | {v['successes']}/{v['cases']} | {v['successes_single_start']}/{half} | "
                    f"{v['successes_multi_start']}/{v['cases'] - half} | {med} | {mx} |")
    return (f"Run {s['date']}, load average {s['load_average'][0]:.1f}, best of {s['repeat']} runs per case:\n\n"
            "| solver | success (of cases) | from the file's start | multi-start | CPU per optimisation, median | max |\n"
            "|---|---|---|---|---|---|\n" + "\n".join(rows))


def blocks():
    out = [(DOC, "benchmark_report: machine", machine_text())]
    out += [(DOC, f"benchmark_report: {name}", benchmark_table(load(name)) + (
        f"\n\nLeft out of this run: `{FILTERS[name].lstrip('-')}` (`FILTERS` in scripts/benchmark_report.py says why)."
        if name in FILTERS else "")) for name, _ in PROGRAMS]
    out += [(DOC, "benchmark_report: peers", peers_table()), (DOC, "benchmark_report: solver survey", survey_table())]
    out += [("docs/batch.md", "benchmark_report: batch speed", batch_speed()),
            ("docs/performance.md", "benchmark_report: kernel", kernel_speed()),
            ("docs/performance.md", "benchmark_report: peers", peers_table())]
    return out


def main():
    ap = arguments(__doc__, ("run", "write", "check"))
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--repetitions", type=int, default=3)
    ap.add_argument("--only", nargs="+", choices=[name for name, _ in PROGRAMS] + ["peers", "batch_vs_sweep"],
                    help="with --run: run only these (the others' stored JSON stays)")
    args = ap.parse_args()
    if args.run:
        run_all(os.path.abspath(args.build), args.repetitions, args.only)
    update(blocks(), not args.check, "benchmark_report")


if __name__ == "__main__":
    main()
