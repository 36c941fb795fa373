// The batched kernel of model/design_batch against the scalar loop, per design, in one run (issue 12 targets
// on one core: check <= 20 ns, maximum payload <= 250 ns per design). The designs: the paper's grid of
// ballast diameter x blade height (0.5x to 3x, 24 x 24) on each of the four substrates of the paper problem.
// Run with --benchmark_repetitions=5; items/s is designs per second. docs/performance.md has the figures.
#include <benchmark/benchmark.h>

#include <hwy/highway.h>
#include <hwy/targets.h>

#include <filesystem>
#include <string>
#include <type_traits>
#include <vector>

#include "screwprop/config/problem_file.hpp"
#include "screwprop/model/design_batch.hpp"

using namespace screwprop;

namespace {

struct PaperGrid {
  Problem problem;
  std::vector<BatchKey> keys;
  std::vector<double> d, h;
  std::vector<const double*> values;
  PaperGrid() {
    // (found from this source's path: this program has no source-directory define)
    const auto file = std::filesystem::path(__FILE__).parent_path().parent_path() / "problems" / "paper_maarco.yaml";
    problem = load_problem(file.string());
    keys = {*batch_key("drive.ballast_diameter"), *batch_key("drive.blade_height")};
    const double D = problem.vehicle.drive.ballast_diameter, H = problem.vehicle.drive.blade_height;
    for (int j = 0; j < 24; ++j)
      for (int i = 0; i < 24; ++i) {
        d.push_back(D * (0.5 + 2.5 * i / 23.0));
        h.push_back(H * (0.5 + 2.5 * j / 23.0));
      }
    values = {d.data(), h.data()};
  }
  DesignBatch batch(std::size_t substrate, bool kernel) const {
    return DesignBatch{&problem.vehicle, &problem.substrates.at(substrate), keys, values, d.size(), kernel};
  }
};

const PaperGrid& grid() {
  static const PaperGrid g;
  return g;
}

template <class Point, class Call>
void run(benchmark::State& state, bool kernel, Call call) {
  const PaperGrid& g = grid();
  const std::size_t n = g.d.size();
  std::vector<Point> out(n);
  BatchStats stats;
  for (auto _ : state) {
    for (std::size_t s = 0; s < g.problem.substrates.size(); ++s) {
      call(g.batch(s, kernel), 0, n, out.data(), &stats);
      benchmark::DoNotOptimize(out.data());
    }
  }
  const std::size_t per_iteration = n * g.problem.substrates.size();
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * per_iteration));
  state.counters["time_per_design"] = benchmark::Counter(
      static_cast<double>(state.iterations() * per_iteration), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["kernel_share"] = stats.kernel + stats.scalar ? double(stats.kernel) / double(stats.kernel + stats.scalar) : 0;
  if constexpr (std::is_same_v<Point, PayloadPoint>) {
    double evaluations = 0;
    for (const auto& p : out) evaluations += p.payload.evaluations;
    state.counters["evaluations"] = evaluations / double(n);
  }
  if (kernel) state.SetLabel(batch_kernel_target());
}

void BM_PayloadBatchKernel(benchmark::State& state) { run<PayloadPoint>(state, true, payload_batch); }
void BM_PayloadBatchScalar(benchmark::State& state) { run<PayloadPoint>(state, false, payload_batch); }
void BM_CheckBatchKernel(benchmark::State& state) { run<CheckPoint>(state, true, check_batch); }
void BM_CheckBatchScalar(benchmark::State& state) { run<CheckPoint>(state, false, check_batch); }

}  // namespace

BENCHMARK(BM_PayloadBatchKernel)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PayloadBatchScalar)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CheckBatchKernel)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CheckBatchScalar)->Unit(benchmark::kMicrosecond);

// The kernel pinned to each instruction set this CPU runs (the dispatch picks the best of them).
int main(int argc, char** argv) {
  for (const int64_t t : hwy::SupportedAndGeneratedTargets()) {
    const std::string name = hwy::TargetName(t);
    auto pinned = [t](auto body) {
      return [t, body](benchmark::State& state) {
        hwy::SetSupportedTargetsForTest(t);
        body(state);
        hwy::SetSupportedTargetsForTest(0);
      };
    };
    benchmark::RegisterBenchmark(("BM_PayloadBatchKernel/" + name).c_str(), pinned(BM_PayloadBatchKernel))
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_CheckBatchKernel/" + name).c_str(), pinned(BM_CheckBatchKernel))
        ->Unit(benchmark::kMicrosecond);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
