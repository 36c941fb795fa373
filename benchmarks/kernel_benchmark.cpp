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

auto payload_points = [](const DesignBatch& b, std::size_t first, std::size_t n, PayloadPoint* out, BatchStats* st) {
  payload_batch(b, first, n, out, st);
};
auto check_points = [](const DesignBatch& b, std::size_t first, std::size_t n, CheckPoint* out, BatchStats* st) {
  check_batch(b, first, n, out, st);
};

void BM_PayloadBatchKernel(benchmark::State& state) { run<PayloadPoint>(state, true, payload_points); }
void BM_PayloadBatchScalar(benchmark::State& state) { run<PayloadPoint>(state, false, payload_points); }
void BM_CheckBatchKernel(benchmark::State& state) { run<CheckPoint>(state, true, check_points); }
void BM_CheckBatchScalar(benchmark::State& state) { run<CheckPoint>(state, false, check_points); }

// The column forms (design_batch.hpp): what a sweep reads of payload (state, m*, U), and of check the state
// and U only, or every column.
struct Columns {
  std::vector<unsigned char> state;
  std::vector<double> c[7];
  std::vector<int> evaluations;
  explicit Columns(std::size_t n) : state(n), evaluations(n) {
    for (auto& x : c) x.resize(n);
  }
};

template <class Call>
void run_columns(benchmark::State& state, Call call) {
  const PaperGrid& g = grid();
  const std::size_t n = g.d.size();
  Columns out(n);
  BatchStats stats;
  for (auto _ : state) {
    for (std::size_t s = 0; s < g.problem.substrates.size(); ++s) {
      call(g.batch(s, true), n, out, &stats);
      benchmark::DoNotOptimize(out.state.data());
      benchmark::DoNotOptimize(out.c[0].data());
    }
  }
  const std::size_t per_iteration = n * g.problem.substrates.size();
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * per_iteration));
  state.counters["time_per_design"] = benchmark::Counter(
      static_cast<double>(state.iterations() * per_iteration), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["kernel_share"] = stats.kernel + stats.scalar ? double(stats.kernel) / double(stats.kernel + stats.scalar) : 0;
  state.SetLabel(batch_kernel_target());
}

void BM_PayloadColumnsKernel(benchmark::State& state) {
  run_columns(state, [](const DesignBatch& b, std::size_t n, Columns& o, BatchStats* st) {
    PayloadColumns cols;
    cols.state = o.state.data();
    cols.max_payload = o.c[0].data();
    cols.utilization = o.c[1].data();
    payload_batch(b, 0, n, cols, st);
  });
}
void BM_CheckColumnsKernel(benchmark::State& state) {
  run_columns(state, [](const DesignBatch& b, std::size_t n, Columns& o, BatchStats* st) {
    CheckColumns cols;
    cols.state = o.state.data();
    cols.utilization = o.c[0].data();
    check_batch(b, 0, n, cols, st);
  });
}
void BM_CheckColumnsAllKernel(benchmark::State& state) {
  run_columns(state, [](const DesignBatch& b, std::size_t n, Columns& o, BatchStats* st) {
    check_batch(b, 0, n,
                CheckColumns{o.state.data(), o.c[0].data(), o.c[1].data(), o.c[2].data(), o.c[3].data(),
                             o.c[4].data(), o.c[5].data(), o.c[6].data(), nullptr},
                st);
  });
}

}  // namespace

BENCHMARK(BM_PayloadBatchKernel)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PayloadBatchScalar)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CheckBatchKernel)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CheckBatchScalar)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PayloadColumnsKernel)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CheckColumnsKernel)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CheckColumnsAllKernel)->Unit(benchmark::kMicrosecond);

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
    benchmark::RegisterBenchmark(("BM_CheckColumnsKernel/" + name).c_str(), pinned(BM_CheckColumnsKernel))
        ->Unit(benchmark::kMicrosecond);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
