// Benchmarks of the transient replay (issue targets: 30 s of straight-line motion <= 50 ms, a 30 s turn
// <= 200 ms), on the paper's rover under speed control, outputs every 0.05 s; and 1000 s straight under heading
// control, outputs every 10 s; and 30 s straight under the smooth slip law of model.traction = janosi (the whole
// terramechanics tier on, docs/replay.md "Smooth slip"), on the tier's dry sand with a 5 N drawbar pull.
#include <benchmark/benchmark.h>

#include "../tests/test_support.hpp"
#include "screwprop/simulate/replay.hpp"

using namespace screwprop;

namespace {
ReplayInput input(double left_speed, double right_speed) {
  ReplayInput in;
  in.vehicle = fixtures::paper_vehicle(10);
  in.substrate = fixtures::dry_sand();
  for (int i = 0; i < 2; ++i) {
    auto& m = in.motors[i];
    m.mode = MotorCommand::Mode::speed;
    m.target_speed = i == 0 ? left_speed : right_speed;
    m.kp = 0.5;
    m.ki = 2;
    m.torque_limit = 5;
    m.ramp_time = 3;
    m.feedforward_steady = true;
  }
  in.settings.duration = 30;
  in.settings.output_interval = 0.05;
  return in;
}

void run(benchmark::State& state, const ReplayInput& in) {
  long steps = 0, rhs = 0;  // totals over every re-initialisation of CVODE
  std::size_t events = 0;
  for (auto _ : state) {
    const ReplayResult r = run_replay(in);
    steps = r.steps;
    rhs = r.rhs_evaluations;
    events = r.events.size();
    benchmark::DoNotOptimize(r.samples.back().state);
  }
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["rhs"] = static_cast<double>(rhs);
  state.counters["events"] = static_cast<double>(events);
}
}  // namespace

static void BM_Replay30sStraight(benchmark::State& state) { run(state, input(0.15, 0.15)); }
BENCHMARK(BM_Replay30sStraight)->Unit(benchmark::kMillisecond);

static void BM_Replay30sTurn(benchmark::State& state) { run(state, input(0.12, 0.18)); }
BENCHMARK(BM_Replay30sTurn)->Unit(benchmark::kMillisecond);

static void BM_Replay1000sStraightHeading(benchmark::State& state) {
  ReplayInput in = input(0.15, 0.15);
  in.heading = {true, 0.5, 0.1, 0.0};  // kp 0.5 m/s, kd 0.1 m, beta_ref 0
  in.settings.duration = 1000;
  in.settings.output_interval = 10;
  run(state, in);
}
BENCHMARK(BM_Replay1000sStraightHeading)->Unit(benchmark::kMillisecond);

static void BM_Replay30sStraightTerramechanics(benchmark::State& state) {
  ReplayInput in = input(0.15, 0.15);
  in.vehicle.options.sinkage = SinkageModel::bekker;
  in.vehicle.options.bearing_check = BearingCheck::on;
  in.vehicle.options.motion_resistance = MotionResistance::compaction;
  in.vehicle.options.traction = TractionModel::janosi;
  in.vehicle.rover.drawbar_pull = 5;
  in.substrate = fixtures::tier_substrates()[0];
  in.heading = {true, 0.5, 0.1, 0.0};
  run(state, in);
}
BENCHMARK(BM_Replay30sStraightTerramechanics)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
