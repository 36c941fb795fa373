#include "screwprop/study/tradeoff.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace screwprop;

namespace {
const std::string kDesign = std::string(SCREWPROP_SOURCE_DIR) + "/problems/maarco_design.yaml";

std::string error_key(const std::string& vary) {
  try {
    parse_tradeoff_axis(vary, load_problem(kDesign), "--vary");
  } catch (const ConfigError& e) {
    return e.key();
  }
  return "(no error)";
}
}  // namespace

// Every point of a warm-started front is the optimum a fresh run finds at that value (to 1e-6), and more motor
// torque never buys less payload (to 1e-7: on the plateau where the soil binds, two optima differ by the
// solver's tolerance).
TEST(Tradeoff, EachPointIsAFreshOptimumAndThePayloadGrowsWithTheTorqueLimit) {
  const Problem p = load_problem(kDesign);
  const TradeoffAxis axis = parse_tradeoff_axis("optimize.motor_torque_max=2 N m:6 N m:7", p, "--vary");
  ASSERT_EQ(axis.values.size(), 7u);
  EXPECT_DOUBLE_EQ(axis.values[1], 2 + 4.0 / 6);
  TradeoffRequest req;
  req.problem = kDesign;
  req.substrates = {"snow"};
  const auto fronts = run_tradeoff(req, axis);
  ASSERT_EQ(fronts.size(), 1u);
  ASSERT_EQ(fronts[0].points.size(), 7u);
  double previous = 0;
  int warm = 0;
  for (std::size_t i = 0; i < axis.values.size(); ++i) {
    const auto& pt = fronts[0].points[i];
    ASSERT_EQ(pt.result.solve.status, SolveStatus::converged) << i;
    warm += pt.warm;
    const Problem at = load_problem(kDesign, {"optimize.motor_torque_max=" + axis.settings[i]});
    const DesignResult fresh = optimize_design(at.vehicle, select_substrates(at, {"snow"}),
                                               read_optimize_section(at).spec, SolverKind::ipopt);
    ASSERT_EQ(fresh.solve.status, SolveStatus::converged);
    EXPECT_NEAR(pt.result.max_payload, fresh.max_payload, 1e-6 * fresh.max_payload) << "tau_max " << axis.values[i];
    EXPECT_GE(pt.result.max_payload, previous * (1 - 1e-7)) << "tau_max " << axis.values[i];
    previous = pt.result.max_payload;
    // The torque limit binds at the low end (the motor sets the payload) and not once the soil does.
    const std::string binding = binding_constraint(pt.result);
    if (i == 0) EXPECT_NE(binding.find("motor_torque_max"), std::string::npos) << binding;
    if (i + 1 == axis.values.size()) EXPECT_EQ(binding.find("motor_torque_max"), std::string::npos) << binding;
  }
  EXPECT_GE(warm, 5);  // the front is warm-started after its first point
}

TEST(Tradeoff, FactorAxesAndSubstrateKeys) {
  const Problem p = load_problem(kDesign);
  const TradeoffAxis a = parse_tradeoff_axis("snow.cohesion=0.5x:1.5x:3", p, "--vary");
  EXPECT_EQ(a.unit, "x");
  EXPECT_EQ(a.settings[1], "1x");
  TradeoffRequest req;
  req.problem = kDesign;
  req.substrates = {"snow"};
  const auto fronts = run_tradeoff(req, a);
  // A stronger snow holds at least as much.
  for (std::size_t i = 1; i < 3; ++i)
    EXPECT_GE(fronts[0].points[i].result.max_payload, fronts[0].points[i - 1].result.max_payload * (1 - 1e-7));
  const TradeoffAxis deg = parse_tradeoff_axis("drive.pitch_angle=6 deg:12 deg:4", p, "--vary");
  EXPECT_NEAR(deg.values[3], 12, 1e-12);
  EXPECT_EQ(deg.unit, "deg");
}

TEST(Tradeoff, BadAxesNameTheKey) {
  EXPECT_EQ(error_key("optimize.motor_torque=2:6:5"), "optimize.motor_torque");
  EXPECT_EQ(error_key("optimize.motor_torque_max=0.5x:2x:5"), "optimize.motor_torque_max");  // no file factor there
  EXPECT_EQ(error_key("snw.cohesion=0.5x:2x:5"), "snw.cohesion");
  EXPECT_EQ(error_key("drive.length=1 kg:2 kg:3"), "drive.length");
  EXPECT_EQ(error_key("drive.length=0.5x:2x:1"), "drive.length");
  EXPECT_EQ(error_key("drive.length"), "drive.length");
}
