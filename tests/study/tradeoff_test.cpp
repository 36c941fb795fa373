#include "screwprop/study/tradeoff.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "screwprop/model/check.hpp"
#include "screwprop/optimize/design_problem.hpp"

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

// The '+'-joined names of `binding`.
std::vector<std::string> binding_names(const std::string& binding) {
  std::vector<std::string> out;
  for (std::size_t at = 0; at <= binding.size();) {
    const std::size_t plus = std::min(binding.find('+', at), binding.size());
    out.push_back(binding.substr(at, plus - at));
    at = plus + 1;
  }
  return out;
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

// A Pareto front by the epsilon-constraint method: payload non-decreasing in epsilon, each point the optimum
// a fresh run finds with that bound (to 1e-6), objective2 <= epsilon, no point dominated, and the ends the two
// single-objective optima.
TEST(Pareto, FrontsAreMonotoneFreshOptimaAndNonDominated) {
  const Problem p = load_problem(kDesign);
  const OptimizeSection section = read_optimize_section(p);
  for (const DesignObjective objective : {DesignObjective::drive_mass, DesignObjective::cost_of_transport}) {
    TradeoffRequest req;
    req.problem = kDesign;
    req.substrates = {"snow"};
    ParetoSpec spec;
    spec.objective = objective;
    spec.points = 6;
    const auto fronts = run_pareto(req, spec);
    ASSERT_EQ(fronts.size(), 1u);
    const ParetoFront& f = fronts[0];
    ASSERT_TRUE(f.payload_optimum && f.objective_optimum);
    const double hi = objective_value(*f.payload_optimum, objective), lo = objective_value(*f.objective_optimum, objective);
    ASSERT_LT(lo, hi * (1 - 1e-3)) << objective_name(objective) << ": no trade-off to draw";
    ASSERT_EQ(f.points.size(), 6u);
    EXPECT_DOUBLE_EQ(f.points.front().epsilon, lo + kParetoEndOffset * (hi - lo));
    EXPECT_DOUBLE_EQ(f.points.back().epsilon, hi + kParetoEndOffset * (hi - lo));
    double previous = 0;
    for (const auto& pt : f.points) {
      const std::string at = objective_name(objective) + " eps " + std::to_string(pt.epsilon);
      ASSERT_EQ(pt.result.solve.status, SolveStatus::converged) << at << ": " << pt.result.solve.message;
      EXPECT_LE(pt.objective, pt.epsilon * (1 + 1e-6)) << at;
      EXPECT_GE(pt.result.max_payload, previous * (1 - 1e-7)) << at;
      previous = pt.result.max_payload;
      EXPECT_FALSE(pt.dominated) << at;
      OptimizeSpec bounded = section.spec;
      (objective == DesignObjective::drive_mass ? bounded.drive_mass_max : bounded.cost_of_transport_max) = pt.epsilon;
      const DesignResult fresh = optimize_design(p.vehicle, select_substrates(p, {"snow"}), bounded, SolverKind::slsqp);
      ASSERT_EQ(fresh.solve.status, SolveStatus::converged) << at;
      // To 1e-6 of the payload, and of 1 kg at the low end, where the payload is near 0.
      EXPECT_NEAR(pt.result.max_payload, fresh.max_payload, 1e-6 * std::max(1.0, fresh.max_payload)) << at;
    }
    // The top end is the payload optimum; the front falls from it towards objective2's own minimum.
    EXPECT_NEAR(f.points.back().result.max_payload, f.payload_optimum->max_payload, 1e-6 * f.payload_optimum->max_payload);
    EXPECT_LT(f.points.front().result.max_payload, f.points.back().result.max_payload);
    // Where epsilon is below the payload optimum's value, the epsilon row binds.
    EXPECT_NE(binding_constraint(f.points[1].result).find(objective_name(objective) + "_max"), std::string::npos)
        << binding_constraint(f.points[1].result);
    // The CSV has a row per point, flags and the epsilon column.
    const std::string csv = pareto_csv(objective, fronts, section.spec.variables);
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);
    EXPECT_EQ(csv.rfind("front,epsilon", 0), 0u) << csv.substr(0, 80);
  }
}

// A user range: with epsilon beyond the payload optimum's value every point is the
// same optimum (none dominated: equal in both objectives), and a user range below objective2's minimum is
// infeasible and says so.
TEST(Pareto, UserRangesAndBadObjectives) {
  TradeoffRequest req;
  req.problem = kDesign;
  req.substrates = {"snow"};
  ParetoSpec spec;
  spec.objective = DesignObjective::drive_mass;
  spec.eps = std::pair{100.0, 200.0};
  spec.points = 3;
  const auto flat = run_pareto(req, spec);
  ASSERT_EQ(flat[0].points.size(), 3u);
  EXPECT_FALSE(flat[0].payload_optimum);
  for (const auto& pt : flat[0].points) {
    EXPECT_EQ(pt.result.solve.status, SolveStatus::converged);
    EXPECT_NEAR(pt.result.max_payload, flat[0].points[0].result.max_payload, 1e-6 * pt.result.max_payload);
    EXPECT_FALSE(pt.dominated);
    EXPECT_EQ(binding_constraint(pt.result).find("drive_mass_max"), std::string::npos);
  }
  spec.eps = std::pair{1e-3, 2e-3};
  spec.points = 2;
  const auto below = run_pareto(req, spec);
  for (const auto& pt : below[0].points) {
    EXPECT_EQ(pt.result.solve.status, SolveStatus::infeasible);
    // The deletion filter names the bound as the limit that cannot hold.
    EXPECT_EQ(pt.result.conflicting_limits, std::vector<std::string>{"optimize.drive_mass_max"});
  }
  EXPECT_EQ(parse_objectives("payload,drive_mass", "--objectives"), DesignObjective::drive_mass);
  EXPECT_EQ(parse_objectives("payload,cost_of_transport", "--objectives"), DesignObjective::cost_of_transport);
  EXPECT_THROW(parse_objectives("payload,mass", "--objectives"), ConfigError);
  EXPECT_THROW(parse_objectives("drive_mass,payload", "--objectives"), ConfigError);
  // paper_maarco's drive mass is fixed (drive.mass_model: fixed): no front, and the message says why.
  req.problem = std::string(SCREWPROP_SOURCE_DIR) + "/problems/paper_maarco.yaml";
  spec.eps.reset();
  try {
    run_pareto(req, spec);
    ADD_FAILURE() << "a fixed drive mass gave a front";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no front to draw"), std::string::npos) << e.what();
  }
}

// Under the terramechanics tier the cost of transport has the slip in it and is bounded on every substrate:
// an all-terrain front with a given range holds the bound on each, by the tier's own check, and a
// one-substrate front is monotone and equals fresh optima.
TEST(Pareto, TierFrontsBoundTheCostOfTransportOnEverySubstrate) {
  const std::string tier = std::string(SCREWPROP_SOURCE_DIR) + "/problems/maarco_terramechanics.yaml";
  const Problem p = load_problem(tier);
  TradeoffRequest req;
  req.problem = tier;
  req.substrates = {"snow"};
  ParetoSpec spec;
  spec.objective = DesignObjective::cost_of_transport;
  spec.points = 4;
  const auto one = run_pareto(req, spec);
  double previous = 0;
  for (const auto& pt : one[0].points) {
    ASSERT_EQ(pt.result.solve.status, SolveStatus::converged) << pt.epsilon << ": " << pt.result.solve.message;
    EXPECT_GE(pt.result.max_payload, previous * (1 - 1e-7));
    previous = pt.result.max_payload;
    OptimizeSpec bounded = read_optimize_section(p).spec;
    bounded.cost_of_transport_max = pt.epsilon;
    const DesignResult fresh = optimize_design(p.vehicle, select_substrates(p, {"snow"}), bounded, SolverKind::slsqp);
    ASSERT_EQ(fresh.solve.status, SolveStatus::converged);
    EXPECT_NEAR(pt.result.max_payload, fresh.max_payload, 1e-6 * std::max(1.0, fresh.max_payload)) << pt.epsilon;
    EXPECT_FALSE(pt.dominated);
  }
  req.substrates = {};
  req.all_terrain = true;
  spec.eps = std::pair{2.0, 3.0};
  spec.points = 2;
  const auto all = run_pareto(req, spec);
  for (const auto& pt : all[0].points) {
    ASSERT_EQ(pt.result.solve.status, SolveStatus::converged) << pt.epsilon << ": " << pt.result.solve.message;
    double most = 0;
    for (const auto& s : p.substrates) most = std::max(most, check_design(pt.result.design, s).steady.cost_of_transport);
    EXPECT_LE(most, pt.epsilon * (1 + 1e-6));
    EXPECT_NEAR(pt.objective, most, 1e-9 * most);
  }
}

// What binds on a tier front is an active inequality row, never an equality: the rows' own kinds
// (ConstraintRow::equality(): eq 50-51, the Bekker and Janosi balances) say which rows those are, whatever
// their names ("janosi_thrust.snow" has no "balance" in it). The equalities are active at every point, so a
// binding set that let one through would show it here.
TEST(Tradeoff, NoEqualityRowBindsOnATierFront) {
  const std::string tier = std::string(SCREWPROP_SOURCE_DIR) + "/problems/maarco_terramechanics.yaml";
  const Problem p = load_problem(tier);
  const DesignProblem problem(p.vehicle, select_substrates(p, {"snow"}), read_optimize_section(p).spec);
  std::vector<std::string> equalities, inequalities;
  for (const auto& row : problem.rows()) (row.equality() ? equalities : inequalities).push_back(row.name);
  ASSERT_NE(std::find(equalities.begin(), equalities.end(), "janosi_thrust.snow"), equalities.end());
  TradeoffRequest req;
  req.problem = tier;
  req.substrates = {"snow"};
  const auto fronts = run_tradeoff(req, parse_tradeoff_axis("optimize.motor_torque_max=2 N m:5 N m:3", p, "--vary"));
  ASSERT_EQ(fronts.size(), 1u);
  int equalities_active = 0;
  for (const auto& pt : fronts[0].points) {
    ASSERT_EQ(pt.result.solve.status, SolveStatus::converged) << pt.value << ": " << pt.result.solve.message;
    for (const auto& a : pt.result.active)
      equalities_active += std::find(equalities.begin(), equalities.end(), a.name) != equalities.end();
    const std::string binding = binding_constraint(pt.result);
    ASSERT_NE(binding, "bounds") << pt.value;
    for (const auto& name : binding_names(binding)) {
      EXPECT_EQ(std::find(equalities.begin(), equalities.end(), name), equalities.end()) << name << " at " << pt.value;
      EXPECT_NE(std::find(inequalities.begin(), inequalities.end(), name), inequalities.end()) << name << " at " << pt.value;
    }
  }
  EXPECT_GT(equalities_active, 0);  // the check above had equalities to leave out
}
