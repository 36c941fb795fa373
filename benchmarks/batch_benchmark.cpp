// Benchmarks of batch runs through the same runner as `screwprop batch`, journal and tables written; payload
// and sweep runs count the CPU time of the whole process, all threads, and per_case from it (issue 12 targets:
// a 10^4-case payload batch within 2x the CPU of a sweep of the same designs, a 10^5-case payload batch under
// 60 MB RSS, a 1 000-case Ipopt batch with -j 2 at least 1.7x faster than with -j 1): the in-process parts,
// compared within one run; docs/batch.md#speed shows the stored run (scripts/benchmark_report.py).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <filesystem>
#include <fstream>

#include "screwprop/batch/batch_runner.hpp"
#include "screwprop/config/problem_file.hpp"
#include "screwprop/study/sweep.hpp"

using namespace screwprop;
namespace fs = std::filesystem;

namespace {
std::string manifest(const std::string& name, const std::string& body) {
  const fs::path dir = fs::temp_directory_path() / "screwprop_batch_bench";
  fs::create_directories(dir);
  const fs::path p = dir / (name + ".yaml");
  std::ofstream(p) << "name: " << name << "\nstudies:\n" << body;
  return p.string();
}

double peak_rss_mb() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

void run(benchmark::State& state, const std::string& path) {
  const Manifest m = prepare_manifest(path);
  BatchOptions o;
  o.jobs = static_cast<int>(state.range(0));
  o.quiet = true;
  o.out = (fs::temp_directory_path() / "screwprop_batch_bench" / ("out_" + m.name)).string();
  for (auto _ : state) {
    state.PauseTiming();
    fs::remove_all(o.out);
    state.ResumeTiming();
    const BatchSummary s = run_batch(m, o);
    benchmark::DoNotOptimize(s.ok);
  }
  state.counters["cases"] = static_cast<double>(m.cases.size());
  state.counters["per_case"] = benchmark::Counter(static_cast<double>(m.cases.size()), benchmark::Counter::kIsIterationInvariantRate |
                                                                                       benchmark::Counter::kInvert);
  state.counters["peak_rss_mb"] = peak_rss_mb();
}
const std::string kProblem = std::string(SCREWPROP_SOURCE_DIR) + "/problems/paper_maarco.yaml";

std::string payload_grid(int nx, int ny) {
  return "  - name: grid\n    kind: payload\n    problems: [" + kProblem + "]\n    substrates: [snow]\n    parameters:\n" +
         "      drive.ballast_diameter: {range: [24 mm, 144 mm, " + std::to_string(nx) + "]}\n" +
         "      drive.blade_height: {range: [4.5 mm, 27 mm, " + std::to_string(ny) + "]}\n";
}
}  // namespace

// A 10^4-case payload batch (100 x 100 designs on snow), against the sweep of the same designs below.
static void BM_Payload10000(benchmark::State& state) { run(state, manifest("payload10k", payload_grid(100, 100))); }
BENCHMARK(BM_Payload10000)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(5)->MeasureProcessCPUTime();

// The same 10^4 designs as one sweep (run_sweep, no CSV): the floor a payload batch is measured against.
static void BM_Sweep10000(benchmark::State& state) {
  const Problem p = load_problem(kProblem);
  const Substrate s = select_substrates(p, {"snow"}).front();
  const SweepAxis x = parse_axis("drive.ballast_diameter=24mm:144mm:100", p.vehicle, "x");
  const SweepAxis y = parse_axis("drive.blade_height=4.5mm:27mm:100", p.vehicle, "y");
  for (auto _ : state) benchmark::DoNotOptimize(run_sweep(p.vehicle, s, x, y).size());
  state.counters["per_case"] = benchmark::Counter(1e4, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Sweep10000)->Unit(benchmark::kMillisecond)->Iterations(5)->MeasureProcessCPUTime();

// 10^5 cases: the per-case cost and the peak RSS of the whole benchmark process (the largest run decides it;
// run it alone, --benchmark_filter=Payload100000, for the batch's own figure).
static void BM_Payload100000(benchmark::State& state) { run(state, manifest("payload100k", payload_grid(400, 250))); }
BENCHMARK(BM_Payload100000)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1)->MeasureProcessCPUTime();

// A 1 000-case optimize batch; range(0) -j, range(1): 0 SLSQP, 1 Ipopt with L-BFGS, 2 Ipopt with the exact
// Hessian. Ipopt with -j 2 runs in two worker processes: compare -j 1 and -j 2 within one run.
static void BM_Optimize1000(benchmark::State& state) {
  const std::string solver = state.range(1) == 0 ? "slsqp" : "ipopt";
  const std::string hessian = state.range(1) == 2 ? "exact" : "lbfgs";
  run(state, manifest("optimize1000_" + solver + hessian,
                      "  - name: opt\n    kind: optimize\n    problems: [" + kProblem + "]\n    solvers: [" + solver +
                          "]\n    parameters: {optimize.hessian: " + hessian +
                          "}\n    samples: {count: 250, seed: 5, keys: {contact.mu_drive: [0.25, 0.45], "
                          "contact.mu_substrate: [0.1, 0.3]}}\n"));
  state.SetLabel(solver + (solver == "ipopt" ? " " + hessian : ""));
}
BENCHMARK(BM_Optimize1000)->Args({2, 0})->Args({1, 2})->Args({2, 2})->Args({2, 1})->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

BENCHMARK_MAIN();
