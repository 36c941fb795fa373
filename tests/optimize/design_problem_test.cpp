#include "screwprop/optimize/design_problem.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>

#include "../test_support.hpp"
#include "gradient_check.hpp"
#include "screwprop/config/optimize_section.hpp"
#include "screwprop/config/problem_file.hpp"
#include "screwprop/model/payload.hpp"
#include "screwprop/optimize/design_optimizer.hpp"

using namespace screwprop;

namespace {
const std::string kSource = SCREWPROP_SOURCE_DIR;

struct Loaded {
  Problem problem;
  OptimizeSpec spec;
};
Loaded load(const std::string& name, const std::vector<std::string>& sets = {}) {
  Problem p = load_problem(kSource + "/problems/" + name, sets);
  OptimizeSpec spec = read_optimize_section(p).spec;
  return {std::move(p), std::move(spec)};
}

// A reported sensitivity's step in SI: sensitivities are per mm for lengths and per degree for angles.
double si_step(const Sensitivity& sens, double h) {
  if (sens.unit == "mm") return h * 1e-3;
  if (sens.unit == "deg") return h * std::numbers::pi / 180;
  return h;
}

// The optimum with the named parameter, limit or bound of a sensitivity moved by `delta` (SI).
double reoptimised_payload(Vehicle v, Substrate t, OptimizeSpec sp, const std::string& name, double delta) {
  if (name == t.name + ".cohesion") t.cohesion += delta;
  if (name == t.name + ".friction_angle") t.friction_angle += delta;
  if (name == t.name + ".density") t.density += delta;
  if (name == t.name + ".bekker_n") *t.bekker_n += delta;
  if (name == t.name + ".bekker_k_c") *t.bekker_k_c += delta;
  if (name == t.name + ".bekker_k_phi") *t.bekker_k_phi += delta;
  if (name == t.name + ".shear_deformation_modulus") *t.shear_deformation_modulus += delta;
  if (name == "rover.drawbar_pull") v.rover.drawbar_pull += delta;
  if (name == "contact.mu_drive") v.contact.mu_drive += delta;
  if (name == "contact.mu_substrate") v.contact.mu_substrate += delta;
  if (name == "drive.sinkage") v.drive.sinkage += delta;
  if (name == "optimize.safety_factor") sp.safety_factor += delta;
  if (name == "optimize.motor_torque_max") *sp.motor_torque_max += delta;
  if (name == "optimize.motor_power_max") *sp.motor_power_max += delta;
  if (name == "optimize.target_speed") sp.target_speed += delta;
  if (name == "optimize.flotation_reserve") *sp.flotation_reserve += delta;
  if (name == "optimize.water_density") sp.water_density += delta;
  if (name == "optimize.envelope_max") *sp.envelope_max += delta;
  for (auto& dv : sp.variables) {
    if (name == "bound " + dv.key + " (lower)") dv.lower += delta;
    if (name == "bound " + dv.key + " (upper)") dv.upper += delta;
  }
  if (name == "bound rover.payload (lower)") sp.payload_lower += delta;
  if (name == "bound rover.payload (upper)") sp.payload_upper += delta;
  SolveOptions o;
  o.tolerance = 1e-12;
  return optimize_design(v, {t}, sp, SolverKind::ipopt, o).max_payload;
}

// Calls f(problem, file) for both example problems in both formulations.
template <class F>
void for_each_example_problem(F&& f) {
  for (const char* file : {"paper_maarco.yaml", "maarco_design.yaml"}) {
    const Loaded l = load(file);
    for (auto form : {Formulation::simultaneous, Formulation::reduced}) {
      OptimizeSpec spec = l.spec;
      spec.formulation = form;
      f(DesignProblem(l.problem.vehicle, l.problem.substrates, spec), std::string(file));
    }
  }
}
}  // namespace

TEST(DesignProblem, ExactGradientsMatchCentralDifferences) {
  for_each_example_problem([](const DesignProblem& p, const std::string& file) {
    Eigen::VectorXd lo, hi;
    p.bounds(lo, hi);
    Eigen::VectorXd z = p.start();
    for (int i = 0; i < z.size(); ++i)  // a point inside the box, away from the start
      if (hi[i] < kNoBound) z[i] = lo[i] + 0.37 * (hi[i] - lo[i]);
    const fixtures::DerivativeCheck inside = fixtures::check_gradient(p, z), at_start = fixtures::check_gradient(p, p.start());
    EXPECT_LT(inside.error, 1e-6) << file << ": " << inside;
    EXPECT_LT(at_start.error, 1e-6) << file << ": " << at_start;
    // The checker catches a 1 % error in the first substrate row, and names the entry.
    const int row = p.row(ConstraintKind::substrate, 0), col = p.column(VariableKind::geometry);
    const fixtures::WrongJacobian wrong(p, row, col, 0.01);
    const fixtures::DerivativeCheck caught = fixtures::check_gradient(wrong, z);
    EXPECT_GT(caught.error, 1e-3);
    EXPECT_EQ(caught.row_name, p.rows()[row].name) << caught;
    EXPECT_EQ(caught.column_name, p.columns()[col].name) << caught;
  });
}

TEST(DesignProblem, ExactHessianMatchesCentralDifferencesOfTheGradient) {
  for_each_example_problem([](const DesignProblem& p, const std::string& file) {
    Eigen::VectorXd lambda(p.num_constraints());
    for (int j = 0; j < lambda.size(); ++j) lambda[j] = 0.3 + 0.17 * j;  // any multipliers
    const fixtures::DerivativeCheck good = fixtures::check_hessian(p, p.start(), 1.0, lambda);
    EXPECT_LT(good.error, 1e-5) << file << ": " << good;
    const fixtures::WrongJacobian wrong(p, -1, 0, 0.01);
    const fixtures::DerivativeCheck caught = fixtures::check_hessian(wrong, p.start(), 1.0, lambda);
    EXPECT_GT(caught.error, 1e-3) << file;
    EXPECT_EQ(caught.row_name, p.columns()[0].name) << caught;
    EXPECT_EQ(caught.column_name, p.columns()[0].name) << caught;
  });
}

TEST(DesignOptimizer, IpoptExactHessianAgreesWithLbfgs) {
  for (const char* file : {"paper_maarco.yaml", "maarco_design.yaml"}) {
    const Loaded l = load(file);
    for (const auto& s : l.problem.substrates) {
      SolveOptions exact;
      exact.exact_hessian = true;
      const DesignResult a = optimize_design(l.problem.vehicle, {s}, l.spec, SolverKind::ipopt, exact);
      const DesignResult b = optimize_design(l.problem.vehicle, {s}, l.spec, SolverKind::ipopt);
      ASSERT_EQ(a.solve.status, SolveStatus::converged) << file << " " << s.name << ": " << a.solve.message;
      EXPECT_NEAR(a.max_payload, b.max_payload, 1e-6 * b.max_payload) << file << " " << s.name;
    }
  }
}

TEST(DesignProblem, ParameterJacobianMatchesCentralDifferences) {
  const Loaded l = load("maarco_design.yaml");
  const DesignProblem p(l.problem.vehicle, l.problem.substrates, l.spec);
  const Eigen::VectorXd z = p.start();
  const Eigen::MatrixXd J = p.constraint_parameter_jacobian(z);
  const auto& params = p.parameters();
  for (std::size_t k = 0; k < params.size(); ++k) {
    const double h = 1e-6 * std::max(1.0, std::abs(params[k].value));
    auto with = [&](double delta) {
      DesignParametersT<double> q = p.parameter_values();
      parameter_entry(q, params[k]) += delta;
      return Eigen::VectorXd(p.evaluate<double>(z, q).tail(p.num_constraints()));
    };
    const Eigen::VectorXd fd = (with(h) - with(-h)) / (2 * h);
    for (int j = 0; j < fd.size(); ++j)
      EXPECT_NEAR(J(j, k), fd[j], 1e-6 * std::max(1.0, std::abs(fd[j]))) << "d " << p.rows()[j].name << " / d " << params[k].name;
  }
}

TEST(DesignProblem, ConstraintsAgreeWithTheCoreModel) {
  // At any point, the substrate row is (SF tau_max - strength)/scale of the core check at that design.
  const Loaded l = load("paper_maarco.yaml", {"optimize.safety_factor=1.5"});
  const DesignProblem p(l.problem.vehicle, l.problem.substrates, l.spec);
  Eigen::VectorXd z = p.start();
  const Eigen::VectorXd g = p.constraints(z);
  const Vehicle v = p.vehicle_at(z);
  for (std::size_t k = 0; k < l.problem.substrates.size(); ++k) {
    const auto& s = l.problem.substrates[k];
    const CheckResult c = check_design(v, s);
    const int row = p.row(ConstraintKind::substrate, static_cast<int>(k));
    EXPECT_EQ(p.rows()[row].name, "substrate." + s.name);
    EXPECT_NEAR(g[row] * p.rows()[row].scale, 1.5 * c.tau_max - c.strength, 1e-8 * c.strength) << s.name;
  }
  EXPECT_NEAR(g[p.row(ConstraintKind::thrust_balance)], 0, 1e-12);  // eq 51 holds at the start (closed-form N)
  EXPECT_NEAR(g[p.row(ConstraintKind::torque_balance)], 0, 1e-12);  // eq 50
}

class RoverProblems : public ::testing::TestWithParam<const char*> {};

TEST_P(RoverProblems, IpoptAndSlsqpAgreeAndBeatTheGrid) {
  const Loaded l = load(GetParam());
  for (const auto& s : l.problem.substrates) {
    const DesignResult a = optimize_design(l.problem.vehicle, {s}, l.spec, SolverKind::ipopt);
    const DesignResult b = optimize_design(l.problem.vehicle, {s}, l.spec, SolverKind::slsqp);
    ASSERT_EQ(a.solve.status, SolveStatus::converged) << s.name << ": " << a.solve.message;
    ASSERT_EQ(b.solve.status, SolveStatus::converged) << s.name << ": " << b.solve.message;
    EXPECT_NEAR(a.max_payload, b.max_payload, 1e-6 * a.max_payload) << s.name;
    // Feasible: in the solver's scaled rows (the payload column is scaled by a reference mass of the start
    // design, so 1e-7 there is ~1e-8 of the payload), and in physical units by the independent verification.
    EXPECT_LT(a.solve.max_violation, 1e-6);
    for (const auto& r : {a, b})
      for (const auto& v : r.verification) EXPECT_TRUE(v.holds) << s.name << " " << v.name << " = " << v.value;
    // The optimum is at least the best feasible point of a dense grid over the design variables.
    OptimizeSpec reduced = l.spec;
    reduced.formulation = Formulation::reduced;  // N and tau from the closed forms: z = (geometry, payload)
    const DesignProblem p(l.problem.vehicle, {s}, reduced);
    const int nv = static_cast<int>(l.spec.variables.size());
    const int per_axis = nv == 2 ? 41 : 13;
    double best = 0;
    std::vector<int> idx(nv, 0);
    for (bool done = false; !done;) {
      Vehicle v = l.problem.vehicle;
      for (int i = 0; i < nv; ++i) {
        const auto& var = l.spec.variables[i];
        set_value(v, var.key, var.lower + (var.upper - var.lower) * idx[i] / (per_axis - 1));
      }
      // The most payload this design carries under every constraint: search the payload variable by bisection.
      Eigen::VectorXd z = p.start();
      for (int i = 0; i < p.num_variables(); ++i)
        if (p.columns()[i].kind == VariableKind::geometry) z[i] = get_value(v, p.columns()[i].name) / p.columns()[i].scale;
      auto feasible = [&](double m) {
        z[p.column(VariableKind::payload)] = m / p.payload_scale();
        const Eigen::VectorXd g2 = p.constraints(z);
        for (int j = 0; j < g2.size(); ++j)
          if (!p.rows()[j].equality() && g2[j] > 0) return false;
        return true;
      };
      if (feasible(l.spec.payload_lower)) {
        double a0 = l.spec.payload_lower, b0 = l.spec.payload_upper;
        if (feasible(b0)) a0 = b0;
        for (int it = 0; it < 60 && b0 - a0 > 1e-9; ++it) (feasible((a0 + b0) / 2) ? a0 : b0) = (a0 + b0) / 2;
        best = std::max(best, a0);
      }
      for (int i = 0; i <= nv; ++i) {
        if (i == nv) {
          done = true;
          break;
        }
        if (++idx[i] < per_axis) break;
        idx[i] = 0;
      }
    }
    EXPECT_GE(a.max_payload, best - 1e-6 * best) << s.name << ": grid best " << best;
  }
}

INSTANTIATE_TEST_SUITE_P(Examples, RoverProblems, ::testing::Values("paper_maarco.yaml", "maarco_design.yaml"),
                         [](const auto& info) {
                           std::string n = info.param;
                           return n.substr(0, n.find('.'));
                         });

TEST(DesignOptimizer, PayloadRecomputedAtTheOptimumAgrees) {
  // On the paper problem the substrate constraint is what binds, so `payload` at the optimum design must give
  // the optimiser's payload back.
  const Loaded l = load("paper_maarco.yaml");
  for (const auto& s : l.problem.substrates) {
    const DesignResult r = optimize_design(l.problem.vehicle, {s}, l.spec, SolverKind::ipopt);
    ASSERT_EQ(r.payload_check[0].status, PayloadStatus::ok);
    EXPECT_NEAR(r.payload_check[0].max_payload, r.max_payload, 1e-6 * r.max_payload) << s.name;
  }
}

TEST(DesignOptimizer, NoFeasibleImprovementBySmallPerturbation) {
  const Loaded l = load("maarco_design.yaml");
  const auto& s = l.problem.substrates[3];  // snow
  const DesignResult r = optimize_design(l.problem.vehicle, {s}, l.spec, SolverKind::ipopt);
  ASSERT_EQ(r.solve.status, SolveStatus::converged);
  // Move each geometry variable by +-0.1 % (inside its bounds) and give the design the most payload it can carry:
  // never more than the optimum.
  for (const auto& var : l.spec.variables) {
    for (double f : {0.999, 1.001}) {
      Vehicle v = r.design;
      const double x = std::clamp(get_value(v, var.key) * f, var.lower, var.upper);
      set_value(v, var.key, x);
      const PayloadResult pr = max_payload(v, s);
      // Substrate alone (SF = 1.2 applied to U): the payload with U = 1/SF is below the one with U = 1.
      if (pr.status != PayloadStatus::ok) continue;
      // Feasible payloads of the perturbed design are bounded by flotation, envelope and torque too; check the
      // optimiser's payload is infeasible there or no larger.
      Vehicle w = v;
      w.rover.payload = r.max_payload * (1 + 1e-6);
      const Geometry g = compute_geometry(w.drive, w.options);
      const double mass = rover_mass(w.rover.payload, drive_mass(g, w.drive.length, w.drive));
      const double displaced = displaced_water_mass(g, w.drive.length, l.spec.water_density);
      const bool floats = displaced >= *l.spec.flotation_reserve * mass;
      const bool fits = outer_diameter(w.drive.ballast_diameter, w.drive.blade_height) <= *l.spec.envelope_max;
      const CheckResult c = check_design(g, w, s);
      const bool holds = 1.2 * c.tau_max <= c.strength;
      EXPECT_FALSE(floats && fits && holds && c.steady.motor_torque <= *l.spec.motor_torque_max)
          << var.key << " x" << f << " improves on the optimum";
    }
  }
}

TEST(DesignOptimizer, SensitivitiesMatchReoptimisedFiniteDifferences) {
  // SF = 1.5 so that the central difference in SF stays above 1.
  const Loaded l = load("paper_maarco.yaml", {"optimize.safety_factor=1.5"});
  // An interior optimum needs a trade-off: an envelope on D + 2h that the bounds do not reach.
  OptimizeSpec spec = l.spec;
  spec.variables[0].upper = 0.1;
  spec.envelope_max = 0.12;
  const Substrate s = l.problem.substrates[0];
  const DesignResult r = optimize_design(l.problem.vehicle, {s}, spec, SolverKind::ipopt);
  ASSERT_EQ(r.solve.status, SolveStatus::converged) << r.solve.message;
  ASSERT_FALSE(r.sensitivities.empty());
  for (const auto& sens : r.sensitivities) {
    if (sens.parameter.rfind("bound rover.payload", 0) == 0) continue;  // inactive (0): a payload bound of 0 kg
    const double h = 1e-4 * std::max(std::abs(sens.value), 1e-2);
    const double fd = (reoptimised_payload(l.problem.vehicle, s, spec, sens.parameter, si_step(sens, h)) -
                       reoptimised_payload(l.problem.vehicle, s, spec, sens.parameter, -si_step(sens, h))) / (2 * h);
    EXPECT_NEAR(sens.derivative, fd, 2e-3 * std::max(std::abs(fd), 1e-3 * r.max_payload / std::abs(sens.value)))
        << sens.parameter;
  }
}

// The limits' and bounds' sensitivities in physical units (kg per N m, per mm, per degree) equal central
// differences of re-optimised payloads to 1e-3: on maarco_design's snow optimum with a 3 N m motor (the
// torque and flotation bind, blade height and helix angle at their lower bounds) and with its 5 N m motor
// (the soil, flotation and envelope bind).
TEST(DesignOptimizer, LimitAndBoundSensitivitiesMatchReoptimisedPayloads) {
  for (const char* torque : {"3 N m", "5 N m"}) {
    const Loaded l = load("maarco_design.yaml", {std::string("optimize.motor_torque_max=") + torque});
    const Substrate s = select_substrates(l.problem, {"snow"}).front();
    SolveOptions o;
    o.tolerance = 1e-12;
    const DesignResult r = optimize_design(l.problem.vehicle, {s}, l.spec, SolverKind::ipopt, o);
    ASSERT_EQ(r.solve.status, SolveStatus::converged) << r.solve.message;
    int nonzero = 0;
    for (const auto& sens : r.sensitivities) {
      if (sens.parameter.rfind("optimize.", 0) != 0 && sens.parameter.rfind("bound ", 0) != 0) continue;
      if (sens.parameter == "optimize.safety_factor") continue;  // checked by the test above
      if (sens.derivative == 0) EXPECT_FALSE(std::signbit(sens.derivative)) << sens.parameter << " is -0";
      if (sens.derivative == 0 && sens.parameter.rfind("bound ", 0) == 0) continue;  // an inactive bound
      // One-sided where a bound is active (the payload's slope changes there): the side away from it.
      const double h = 1e-5 * std::max(std::abs(sens.value), 1.0);
      const double plus = reoptimised_payload(l.problem.vehicle, s, l.spec, sens.parameter, si_step(sens, h));
      const double minus = reoptimised_payload(l.problem.vehicle, s, l.spec, sens.parameter, -si_step(sens, h));
      const double fd = (plus - minus) / (2 * h);
      std::cout << "[limit sensitivity, " << torque << "] " << sens.parameter << ": " << sens.derivative << " kg/"
                << sens.unit << ", re-optimised " << fd << "\n";
      EXPECT_NEAR(sens.derivative, fd, 1e-3 * std::abs(fd) + 1e-6 * r.max_payload / std::max(std::abs(sens.value), 1e-3))
          << torque << " " << sens.parameter;
      nonzero += sens.derivative != 0;
    }
    EXPECT_GE(nonzero, 4) << torque;
  }
}

TEST(DesignProblem, BadInputIsRejected) {
  const Loaded l = load("paper_maarco.yaml");
  OptimizeSpec bad = l.spec;
  bad.variables[0].key = "rover.half_track";
  EXPECT_THROW(DesignProblem(l.problem.vehicle, l.problem.substrates, bad), DesignError);
  bad = l.spec;
  bad.variables[1].upper = 0.03;  // h up to 30 mm with blade_tip (s = 16.5 mm) leaves the domain
  Vehicle tip = l.problem.vehicle;
  tip.options.sinkage_reference = SinkageReference::blade_tip;
  EXPECT_THROW(DesignProblem(tip, l.problem.substrates, bad), DesignError);
  bad = l.spec;
  bad.safety_factor = 0.5;
  EXPECT_THROW(DesignProblem(l.problem.vehicle, l.problem.substrates, bad), DesignError);
  Vehicle nan = l.problem.vehicle;
  nan.contact.mu_substrate = std::nan("");
  EXPECT_THROW(DesignProblem(nan, l.problem.substrates, l.spec), DesignError);
  std::vector<Substrate> subs = l.problem.substrates;
  subs[1].cohesion = std::nan("");
  EXPECT_THROW(DesignProblem(l.problem.vehicle, subs, l.spec), DesignError);
}

TEST(DesignOptimizer, MotorPowerLimitBindsWhenTight) {
  // tau omega <= P_max at v = 0.3 m/s, with omega = 2 pi v / P; a limit below the unconstrained optimum's power.
  const Loaded l = load("paper_maarco.yaml");
  const Substrate& s = l.problem.substrates[3];
  const DesignResult free = optimize_design(l.problem.vehicle, {s}, l.spec, SolverKind::slsqp);
  const double omega = 2 * std::numbers::pi * 0.3 / free.design.drive.pitch_length;
  OptimizeSpec spec = l.spec;
  spec.motor_power_max = 0.5 * free.motor_torque * omega;
  spec.target_speed = 0.3;
  for (auto solver : {SolverKind::ipopt, SolverKind::slsqp}) {
    const DesignResult r = optimize_design(l.problem.vehicle, {s}, spec, solver);
    ASSERT_EQ(r.solve.status, SolveStatus::converged) << r.solve.message;
    const double power = r.motor_torque * 2 * std::numbers::pi * 0.3 / r.design.drive.pitch_length;
    EXPECT_NEAR(power, *spec.motor_power_max, 1e-6 * *spec.motor_power_max);
    EXPECT_LT(r.max_payload, free.max_payload);
    bool active = false;
    for (const auto& a : r.active) active = active || a.name == "motor_power_max";
    EXPECT_TRUE(active);
  }
}

TEST(DesignProblem, RowTableDrivesBoundsAndSparsity) {
  const Loaded l = load("maarco_design.yaml");
  const DesignProblem p(l.problem.vehicle, l.problem.substrates, l.spec);
  ASSERT_EQ(p.num_constraints(), static_cast<int>(p.rows().size()));
  for (std::size_t k = 0; k < l.problem.substrates.size(); ++k)
    EXPECT_EQ(p.row("substrate." + l.problem.substrates[k].name), p.row(ConstraintKind::substrate, static_cast<int>(k)));
  for (const char* name : {"eq51_thrust_balance", "eq50_torque_balance", "motor_torque_max", "flotation", "envelope_max"})
    EXPECT_GE(p.row(name), 0) << name;
  EXPECT_EQ(p.row(ConstraintKind::motor_power_max), -1);  // not in this file
  Eigen::VectorXd gl, gu;
  p.constraint_bounds(gl, gu);
  for (int j = 0; j < p.num_constraints(); ++j) {
    EXPECT_EQ(gu[j], 0) << p.rows()[j].name;
    EXPECT_EQ(gl[j], p.rows()[j].equality() ? 0 : -kNoBound) << p.rows()[j].name;
  }
  // Only eq 50 and the motor limits see tau; the envelope sees the geometry alone.
  const int tau = p.column(VariableKind::motor_torque);
  ASSERT_GE(tau, 0);
  for (const auto& [j, i] : p.jacobian_structure()) {
    const ConstraintRow& r = p.rows()[j];
    if (i == tau)
      EXPECT_TRUE(r.kind == ConstraintKind::torque_balance || r.kind == ConstraintKind::motor_torque_max) << r.name;
    if (r.kind == ConstraintKind::envelope_max) EXPECT_EQ(p.columns()[i].kind, VariableKind::geometry) << p.columns()[i].name;
  }
  // And the zeros the structure leaves out are zeros of the Jacobian.
  const Eigen::MatrixXd J = p.jacobian(p.start());
  Eigen::MatrixXd mask = Eigen::MatrixXd::Zero(J.rows(), J.cols());
  for (const auto& [j, i] : p.jacobian_structure()) mask(j, i) = 1;
  for (int j = 0; j < J.rows(); ++j)
    for (int i = 0; i < J.cols(); ++i)
      if (mask(j, i) == 0) EXPECT_EQ(J(j, i), 0) << p.rows()[j].name << " / " << p.columns()[i].name;
}

TEST(DesignProblem, VariableTableNamesEveryColumn) {
  const Loaded l = load("maarco_design.yaml");
  const DesignProblem p(l.problem.vehicle, l.problem.substrates, l.spec);
  ASSERT_EQ(p.num_variables(), static_cast<int>(l.spec.variables.size()) + 3);  // geometry, payload, N, tau
  for (const auto& v : l.spec.variables) {
    const int i = p.column(v.key);
    ASSERT_GE(i, 0) << v.key;
    EXPECT_EQ(p.columns()[i].kind, VariableKind::geometry);
    EXPECT_EQ(p.columns()[i].scale, v.upper);
  }
  EXPECT_EQ(p.column("rover.payload"), p.payload_index());
  EXPECT_EQ(p.column(VariableKind::payload), p.payload_index());
  // The vehicle at the start reads each geometry column back.
  const Vehicle v = p.vehicle_at(p.start());
  for (int i = 0; i < p.num_variables(); ++i)
    if (p.columns()[i].kind == VariableKind::geometry)
      EXPECT_DOUBLE_EQ(get_value(v, p.columns()[i].name), p.start()[i] * p.columns()[i].scale) << p.columns()[i].name;
  OptimizeSpec reduced = l.spec;
  reduced.formulation = Formulation::reduced;
  const DesignProblem r(l.problem.vehicle, l.problem.substrates, reduced);
  EXPECT_EQ(r.column(VariableKind::normal_force), -1);
  EXPECT_EQ(r.row(ConstraintKind::thrust_balance), -1);
}

TEST(DesignProblem, ParameterTableNamesEveryEntry) {
  const Loaded l = load("paper_maarco.yaml");
  const DesignProblem p(l.problem.vehicle, l.problem.substrates, l.spec);
  DesignParametersT<double> q = p.parameter_values();
  for (const auto& e : p.parameters()) {
    EXPECT_EQ(parameter_entry(q, e), e.value) << e.name;
    if (e.substrate >= 0) EXPECT_EQ(e.name.substr(0, e.name.find('.')), l.problem.substrates[e.substrate].name);
  }
  const auto& s = l.problem.substrates[1];
  EXPECT_EQ(q.substrates[1].cohesion, s.cohesion);
  EXPECT_EQ(q.contact.mu_drive, l.problem.vehicle.contact.mu_drive);
  EXPECT_EQ(q.safety_factor, l.spec.safety_factor);
  // The row of substrate k depends on that substrate's soil alone.
  const Eigen::MatrixXd J = p.constraint_parameter_jacobian(p.start());
  for (std::size_t a = 0; a < p.parameters().size(); ++a) {
    const SensitivityParameter& e = p.parameters()[a];
    if (e.substrate < 0) continue;
    for (int k = 0; k < static_cast<int>(l.problem.substrates.size()); ++k)
      if (k != e.substrate) EXPECT_EQ(J(p.row(ConstraintKind::substrate, k), a), 0) << e.name;
  }
}

// ---- The terramechanics tier in the design problem (docs/model.md §9.6, docs/optimize.md) ----

namespace {
const char* kTier = "maarco_terramechanics.yaml";

// The tier's problem per substrate, then all-terrain.
template <class F>
void for_each_tier_problem(F&& f) {
  const Loaded l = load(kTier);
  for (const auto& s : l.problem.substrates) f(DesignProblem(l.problem.vehicle, {s}, l.spec), s.name);
  f(DesignProblem(l.problem.vehicle, l.problem.substrates, l.spec), std::string("all_terrain"));
}
}  // namespace

TEST(DesignProblemTier, StateColumnsAndRowsArePerSubstrate) {
  const Loaded l = load(kTier);
  const DesignProblem p(l.problem.vehicle, l.problem.substrates, l.spec);
  ASSERT_TRUE(p.tier());
  EXPECT_FALSE(p.has_exact_hessian());
  for (std::size_t k = 0; k < l.problem.substrates.size(); ++k) {
    const std::string& n = l.problem.substrates[k].name;
    for (const std::string c : {"sinkage.", "slip.", "normal_force.", "motor_torque."}) {
      const int i = p.column(c + n);
      ASSERT_GE(i, 0) << c << n;
      EXPECT_EQ(p.columns()[i].substrate, static_cast<int>(k));
    }
    for (const std::string r : {"eq51_thrust_balance.", "eq50_torque_balance.", "bekker_balance.", "janosi_thrust.",
                                "bearing.", "max_slip.", "buried.", "motor_torque_max."})
      EXPECT_GE(p.row(r + n), 0) << r << n;
    EXPECT_TRUE(p.rows()[p.row("bekker_balance." + n)].equality());
    EXPECT_TRUE(p.rows()[p.row("janosi_thrust." + n)].equality());
    EXPECT_FALSE(p.rows()[p.row("bearing." + n)].equality());
  }
  EXPECT_EQ(p.row("eq51_thrust_balance"), -1);  // the tier-off rows are not there
  // A substrate's state columns are seen by its own rows alone, and the structure's zeros are zeros.
  const Eigen::MatrixXd J = p.jacobian(p.start());
  Eigen::MatrixXd mask = Eigen::MatrixXd::Zero(J.rows(), J.cols());
  for (const auto& [j, i] : p.jacobian_structure()) {
    mask(j, i) = 1;
    if (p.columns()[i].substrate >= 0) EXPECT_EQ(p.rows()[j].substrate, p.columns()[i].substrate) << p.rows()[j].name;
  }
  for (int j = 0; j < J.rows(); ++j)
    for (int i = 0; i < J.cols(); ++i)
      if (mask(j, i) == 0) EXPECT_EQ(J(j, i), 0) << p.rows()[j].name << " / " << p.columns()[i].name;
}

TEST(DesignProblemTier, ConstraintsAgreeWithTheTiersCheck) {
  // At the start every state column holds the model's state, so the equalities vanish, and the substrate,
  // bearing and slip rows are the tier check's values.
  const Loaded l = load(kTier);
  const DesignProblem p(l.problem.vehicle, l.problem.substrates, l.spec);
  const Eigen::VectorXd z = p.start(), g = p.constraints(z);
  const Vehicle v = p.vehicle_at(z);
  const double SF = l.spec.safety_factor;
  for (std::size_t k = 0; k < l.problem.substrates.size(); ++k) {
    const Substrate& s = l.problem.substrates[k];
    const CheckResult c = check_design(v, s);
    ASSERT_TRUE(c.tier && c.tier->status == TierStatus::ok) << s.name;
    for (const std::string r : {"eq51_thrust_balance.", "eq50_torque_balance.", "bekker_balance.", "janosi_thrust."})
      EXPECT_NEAR(g[p.row(r + s.name)], 0, 1e-9) << r << s.name;
    const int sub = p.row(ConstraintKind::substrate, static_cast<int>(k));
    EXPECT_NEAR(g[sub] * p.rows()[sub].scale, SF * c.tau_max - c.strength, 1e-7 * c.strength) << s.name;
    EXPECT_NEAR(g[p.row("bearing." + s.name)], SF * c.tier->bearing.utilization - 1, 1e-9) << s.name;
    const int slip = p.row("max_slip." + s.name);
    EXPECT_NEAR(g[slip] * p.rows()[slip].scale, c.tier->slip - l.problem.vehicle.options.max_slip, 1e-9) << s.name;
    const auto x = p.state_at(z, static_cast<int>(k));
    EXPECT_NEAR(x.sinkage, c.tier->sinkage, 1e-9 * c.tier->sinkage) << s.name;
    EXPECT_NEAR(x.slip, c.tier->slip, 1e-9) << s.name;
  }
}

TEST(DesignProblemTier, ExactGradientsMatchCentralDifferences) {
  for_each_tier_problem([](const DesignProblem& p, const std::string& name) {
    Eigen::VectorXd lo, hi;
    p.bounds(lo, hi);
    Eigen::VectorXd z = p.start();
    for (int i = 0; i < z.size(); ++i)  // a point inside the box, away from the start (state columns stay)
      if (p.columns()[i].kind == VariableKind::geometry || p.columns()[i].kind == VariableKind::payload)
        z[i] = lo[i] + 0.37 * (hi[i] - lo[i]);
    const fixtures::DerivativeCheck inside = fixtures::check_gradient(p, z), at_start = fixtures::check_gradient(p, p.start());
    EXPECT_LT(inside.error, 1e-6) << name << ": " << inside;
    EXPECT_LT(at_start.error, 1e-6) << name << ": " << at_start;
    std::cout << "[tier gradient] " << name << ": inside " << inside.error << ", start " << at_start.error << "\n";
    // A 1 % error in d(Bekker balance)/dz and in d(F(i0) - T)/d i0 is caught, and named.
    const std::string sub = name == "all_terrain" ? p.substrates()[0].name : name;
    for (const auto& [row, col] : {std::pair{"bekker_balance." + sub, "sinkage." + sub}, std::pair{"janosi_thrust." + sub, "slip." + sub}}) {
      const fixtures::WrongJacobian wrong(p, p.row(row), p.column(col), 0.01);
      const fixtures::DerivativeCheck caught = fixtures::check_gradient(wrong, p.start());
      EXPECT_GT(caught.error, 1e-3) << name << " " << row;
      EXPECT_EQ(caught.row_name, row) << caught;
      EXPECT_EQ(caught.column_name, col) << caught;
    }
  });
}

TEST(DesignProblemTier, ParameterJacobianMatchesCentralDifferences) {
  const Loaded l = load(kTier);
  const DesignProblem p(l.problem.vehicle, l.problem.substrates, l.spec);
  const Eigen::VectorXd z = p.start();
  const Eigen::MatrixXd J = p.constraint_parameter_jacobian(z);
  double worst = 0;
  std::string worst_at;
  for (std::size_t k = 0; k < p.parameters().size(); ++k) {
    const SensitivityParameter& e = p.parameters()[k];
    const double h = 1e-6 * std::max(1.0, std::abs(e.value));
    auto with = [&](double delta) {
      DesignParametersT<double> q = p.parameter_values();
      parameter_entry(q, e) += delta;
      return Eigen::VectorXd(p.evaluate<double>(z, q).tail(p.num_constraints()));
    };
    const Eigen::VectorXd fd = (with(h) - with(-h)) / (2 * h);
    for (int j = 0; j < fd.size(); ++j) {
      const double err = std::abs(J(j, k) - fd[j]) / std::max(1.0, std::abs(fd[j]));
      if (err > worst) worst = err, worst_at = "d " + p.rows()[j].name + " / d " + e.name;
    }
  }
  std::cout << "[tier parameter jacobian] worst " << worst << " at " << worst_at << "\n";
  EXPECT_LT(worst, 1e-6) << worst_at;
}

TEST(DesignProblemTier, ParameterTableHasTheTiersValues) {
  const Loaded l = load(kTier);
  const DesignProblem p(l.problem.vehicle, l.problem.substrates, l.spec);
  DesignParametersT<double> q = p.parameter_values();
  auto has = [&](const std::string& name) {
    for (const auto& e : p.parameters())
      if (e.name == name) return true;
    return false;
  };
  for (const auto& s : l.problem.substrates) {
    for (const std::string key : {".bekker_n", ".bekker_k_c", ".bekker_k_phi", ".shear_deformation_modulus"})
      EXPECT_TRUE(has(s.name + key)) << s.name << key;
  }
  EXPECT_TRUE(has("rover.drawbar_pull"));
  for (const auto& e : p.parameters()) EXPECT_EQ(parameter_entry(q, e), e.value) << e.name;
  EXPECT_EQ(q.tier_soils[0].bekker.n, *l.problem.substrates[0].bekker_n);
  EXPECT_EQ(q.tier_soils[0].shear_deformation_modulus, *l.problem.substrates[0].shear_deformation_modulus);
  // Without the tier the table is today's: none of them.
  const Loaded d = load("maarco_design.yaml");
  const DesignProblem core(d.problem.vehicle, d.problem.substrates, d.spec);
  for (const auto& e : core.parameters()) {
    EXPECT_EQ(e.name.find("bekker"), std::string::npos) << e.name;
    EXPECT_NE(e.name, "rover.drawbar_pull");
  }
}

TEST(DesignOptimizerTier, IpoptAndSlsqpAgreeAndVerifyPerSubstrateAndAllTerrain) {
  const Loaded l = load(kTier);
  std::vector<std::vector<Substrate>> runs;
  for (const auto& s : l.problem.substrates) runs.push_back({s});
  runs.push_back(l.problem.substrates);
  for (const auto& subs : runs) {
    const std::string name = subs.size() == 1 ? subs[0].name : "all_terrain";
    const DesignResult a = optimize_design(l.problem.vehicle, subs, l.spec, SolverKind::ipopt);
    const DesignResult b = optimize_design(l.problem.vehicle, subs, l.spec, SolverKind::slsqp);
    ASSERT_EQ(a.solve.status, SolveStatus::converged) << name << ": " << a.solve.message;
    ASSERT_EQ(b.solve.status, SolveStatus::converged) << name << ": " << b.solve.message;
    EXPECT_NEAR(a.max_payload, b.max_payload, 1e-6 * a.max_payload) << name;
    std::cout << "[tier agreement] " << name << ": ipopt " << a.max_payload << " kg, slsqp " << b.max_payload
              << " kg, relative " << std::abs(a.max_payload - b.max_payload) / a.max_payload << "\n";
    for (const auto& r : {a, b}) {
      bool recheck = false, bekker = false;
      for (const auto& v : r.verification) {
        EXPECT_TRUE(v.holds) << name << " " << v.name << " = " << v.value << " in [" << v.lower << ", " << v.upper << "]";
        recheck = recheck || v.name.rfind("payload_recheck.", 0) == 0;
        bekker = bekker || v.name.rfind("bekker_balance.", 0) == 0;
      }
      EXPECT_TRUE(recheck && bekker) << name;
      // The tier's own payload search at the optimum design carries at least the optimum.
      for (const auto& pc : r.payload_check) {
        ASSERT_EQ(pc.status, PayloadStatus::ok) << name;
        EXPECT_TRUE(pc.tier);
        EXPECT_GE(pc.max_payload, r.max_payload * (1 - 1e-6)) << name;
      }
    }
  }
}

TEST(DesignOptimizerTier, ExactHessianFallsBackToLbfgsWithANote) {
  const Loaded l = load(kTier);
  const Substrate& s = l.problem.substrates[0];
  SolveOptions exact;
  exact.exact_hessian = true;
  const DesignResult a = optimize_design(l.problem.vehicle, {s}, l.spec, SolverKind::ipopt, exact);
  const DesignResult b = optimize_design(l.problem.vehicle, {s}, l.spec, SolverKind::ipopt);
  ASSERT_EQ(a.solve.status, SolveStatus::converged) << a.solve.message;
  EXPECT_NE(a.solve.message.find("--hessian exact"), std::string::npos) << a.solve.message;
  EXPECT_NE(a.solve.message.find("L-BFGS"), std::string::npos) << a.solve.message;
  EXPECT_EQ(b.solve.message.find("--hessian"), std::string::npos) << b.solve.message;  // not asked, no note
  EXPECT_EQ(a.max_payload, b.max_payload);  // the same L-BFGS run
  // Without the tier the exact Hessian is still there.
  const Loaded d = load("maarco_design.yaml");
  EXPECT_TRUE(DesignProblem(d.problem.vehicle, d.problem.substrates, d.spec).has_exact_hessian());
}

TEST(DesignOptimizerTier, SensitivitiesMatchReoptimisedFiniteDifferences) {
  const Loaded l = load(kTier);
  const Substrate s = l.problem.substrates[0];  // dry_sand
  SolveOptions o;
  o.tolerance = 1e-12;
  const DesignResult r = optimize_design(l.problem.vehicle, {s}, l.spec, SolverKind::ipopt, o);
  ASSERT_EQ(r.solve.status, SolveStatus::converged) << r.solve.message;
  auto reoptimised = [&](const std::string& name, double delta) {
    return reoptimised_payload(l.problem.vehicle, s, l.spec, name, delta);
  };
  int checked = 0;
  for (const auto& sens : r.sensitivities) {
    if (sens.parameter.find(".bekker_") == std::string::npos && sens.parameter != "rover.drawbar_pull" &&
        sens.parameter != s.name + ".shear_deformation_modulus" && sens.parameter != s.name + ".cohesion")
      continue;
    ++checked;
    const double h = 1e-4 * std::max(std::abs(sens.value), 1e-2);
    const double fd = (reoptimised(sens.parameter, si_step(sens, h)) - reoptimised(sens.parameter, -si_step(sens, h))) / (2 * h);
    std::cout << "[tier sensitivity] " << sens.parameter << ": envelope " << sens.derivative << ", re-optimised " << fd << "\n";
    EXPECT_NEAR(sens.derivative, fd, 2e-3 * std::max(std::abs(fd), 1e-3 * r.max_payload / std::abs(sens.value)))
        << sens.parameter;
  }
  EXPECT_EQ(checked, 6);
  for (const auto& sens : r.sensitivities) EXPECT_NE(sens.parameter, "drive.sinkage");  // Bekker gives it
}

TEST(DesignProblemTier, ReducedFormulationAndBekkerSinkageVariableAreRejected) {
  const Loaded l = load(kTier);
  OptimizeSpec reduced = l.spec;
  reduced.formulation = Formulation::reduced;
  try {
    DesignProblem(l.problem.vehicle, l.problem.substrates, reduced);
    ADD_FAILURE() << "the reduced formulation took the Bekker sinkage";
  } catch (const DesignError& e) {
    EXPECT_EQ(e.key(), "model.sinkage");
    EXPECT_NE(std::string(e.what()).find("--solver ipopt or slsqp"), std::string::npos) << e.what();
  }
  Vehicle janosi = l.problem.vehicle;
  janosi.options.sinkage = SinkageModel::fixed;
  try {
    DesignProblem(janosi, l.problem.substrates, reduced);
    ADD_FAILURE() << "the reduced formulation took the Janosi slip";
  } catch (const DesignError& e) {
    EXPECT_EQ(e.key(), "model.traction");
  }
  EXPECT_THROW(optimize_design(l.problem.vehicle, l.problem.substrates, l.spec, SolverKind::cobyla), DesignError);
  OptimizeSpec with_s = l.spec;
  with_s.variables.push_back({"drive.sinkage", 0.005, 0.03});
  EXPECT_THROW(DesignProblem(l.problem.vehicle, l.problem.substrates, with_s), DesignError);
  // Janosi without K: the config reader rejects it; the problem does too, naming the key.
  std::vector<Substrate> no_k = l.problem.substrates;
  no_k[0].shear_deformation_modulus.reset();
  try {
    DesignProblem(l.problem.vehicle, no_k, l.spec);
    ADD_FAILURE() << "janosi without K";
  } catch (const DesignError& e) {
    EXPECT_EQ(e.key(), "substrate.shear_deformation_modulus");
  }
}

TEST(DesignOptimizerTier, ReducedFormulationCarriesTheClosedFormTier) {
  // Fixed sinkage, bearing and compaction with a drawbar pull: no root search, so the reduced form (the one of
  // COBYLA, MMA and ISRES) carries it, and agrees with the simultaneous form (both by SLSQP here).
  const Loaded l = load(kTier);
  Vehicle v = l.problem.vehicle;
  v.options.sinkage = SinkageModel::fixed;
  v.options.traction = TractionModel::no_slip;
  const Substrate& s = l.problem.substrates[3];  // snow
  OptimizeSpec reduced = l.spec;
  reduced.formulation = Formulation::reduced;
  const DesignResult a = optimize_design(v, {s}, l.spec, SolverKind::slsqp);
  const DesignResult b = optimize_design(v, {s}, reduced, SolverKind::slsqp);
  ASSERT_EQ(a.solve.status, SolveStatus::converged) << a.solve.message;
  ASSERT_EQ(b.solve.status, SolveStatus::converged) << b.solve.message;
  EXPECT_EQ(b.formulation, Formulation::reduced);
  EXPECT_NEAR(a.max_payload, b.max_payload, 1e-6 * a.max_payload);
  EXPECT_EQ(a.formulation, Formulation::simultaneous);
  for (const auto& r : {a, b})
    for (const auto& row : r.verification) EXPECT_TRUE(row.holds) << row.name << " = " << row.value;
  // And the exact Hessian is available there? No: the tier's formulas are first order (L-BFGS, noted).
  SolveOptions exact;
  exact.exact_hessian = true;
  const DesignResult c = optimize_design(v, {s}, l.spec, SolverKind::ipopt, exact);
  EXPECT_NE(c.solve.message.find("L-BFGS"), std::string::npos);
}

TEST(DesignOptimizerTier, NoThrustNeededMeansNoSlipAndVerifies) {
  // No drawbar pull and no compaction resistance: T = 0, so i0 = 0 (F(0) = 0), at the slip's lower bound.
  const Loaded l = load(kTier);
  Vehicle v = l.problem.vehicle;
  v.rover.drawbar_pull = 0;
  v.options.motion_resistance = MotionResistance::none;
  const Substrate& s = l.problem.substrates[3];  // snow
  for (auto solver : {SolverKind::ipopt, SolverKind::slsqp}) {
    const DesignResult r = optimize_design(v, {s}, l.spec, solver);
    ASSERT_EQ(r.solve.status, SolveStatus::converged) << r.solve.message;
    EXPECT_NEAR(r.tier_check[0].tier->slip, 0.0, 1e-12);
  }
}

// An infeasible problem names a smallest set of its limits that cannot hold together, and each one of them is
// needed: dropping any one makes the problem feasible.
TEST(DesignOptimizer, InfeasibleProblemsNameTheLimitsThatConflict) {
  const Loaded weak_motor = load("maarco_design.yaml", {"optimize.motor_torque_max=0.05 N m"});
  const Substrate snow = select_substrates(weak_motor.problem, {"snow"}).front();
  const DesignResult a = optimize_design(weak_motor.problem.vehicle, {snow}, weak_motor.spec, SolverKind::slsqp);
  ASSERT_EQ(a.solve.status, SolveStatus::infeasible);
  EXPECT_EQ(a.conflicting_limits, std::vector<std::string>{"optimize.motor_torque_max"});
  EXPECT_NE(a.solve.message.find("motor_torque_max = "), std::string::npos) << a.solve.message;  // the violation

  const Loaded heavy = load("maarco_design.yaml", {"optimize.payload=[30 kg, 200 kg]"});
  const DesignResult b = optimize_design(heavy.problem.vehicle, {snow}, heavy.spec, SolverKind::slsqp);
  ASSERT_EQ(b.solve.status, SolveStatus::infeasible);
  ASSERT_FALSE(b.conflicting_limits.empty());
  // Irreducible: the conflicting limits alone (every other droppable limit gone) are infeasible, and without any
  // one of them the problem is feasible.
  auto drop = [](OptimizeSpec s, const std::string& name) {
    if (name == "optimize.envelope_max") s.envelope_max.reset();
    if (name == "optimize.flotation_reserve") s.flotation_reserve.reset();
    if (name == "optimize.motor_torque_max") s.motor_torque_max.reset();
    if (name == "optimize.motor_power_max") s.motor_power_max.reset();
    if (name == "optimize.payload (lower bound)") s.payload_lower = 0;
    return s;
  };
  OptimizeSpec core = heavy.spec;
  for (const char* name : {"optimize.envelope_max", "optimize.flotation_reserve", "optimize.motor_torque_max",
                           "optimize.motor_power_max", "optimize.payload (lower bound)"})
    if (std::find(b.conflicting_limits.begin(), b.conflicting_limits.end(), name) == b.conflicting_limits.end())
      core = drop(core, name);
  EXPECT_EQ(optimize_design(heavy.problem.vehicle, {snow}, core, SolverKind::slsqp).solve.status, SolveStatus::infeasible);
  for (const auto& name : b.conflicting_limits)
    EXPECT_EQ(optimize_design(heavy.problem.vehicle, {snow}, drop(core, name), SolverKind::slsqp).solve.status,
              SolveStatus::converged)
        << "without " << name;

  // A soil too weak for the empty rover: no limit of the section is to blame.
  const Loaded weak_soil = load("maarco_design.yaml", {"snow.cohesion=0.001x", "substrate.friction_angle=0.1x"});
  const DesignResult c = optimize_design(weak_soil.problem.vehicle, select_substrates(weak_soil.problem, {"snow"}),
                                         weak_soil.spec, SolverKind::slsqp);
  ASSERT_EQ(c.solve.status, SolveStatus::infeasible);
  EXPECT_TRUE(c.conflicting_limits.empty());
  EXPECT_NE(c.solve.message.find("no limit of the optimize: section is to blame"), std::string::npos) << c.solve.message;
}

// The epsilon rows of a Pareto front (docs/optimize.md#pareto-fronts): cost of transport <= eps and drive
// mass <= eps, in every formulation, with and without the tier, and the second objectives minimised.
namespace {
OptimizeSpec with_eps(OptimizeSpec s, DesignObjective objective = DesignObjective::payload) {
  s.cost_of_transport_max = 0.37;
  s.drive_mass_max = 2.1;
  s.objective = objective;
  return s;
}
}  // namespace

TEST(DesignProblemPareto, EpsilonRowsAgreeWithTheModel) {
  // The rows are (value - eps) / eps, the value from the model's own check at the point (its steady state,
  // 2 tau omega / (m g v)) and the drive mass of the mass model: an independent computation.
  for (const char* file : {"maarco_design.yaml", kTier}) {
    const Loaded l = load(file);
    const DesignProblem p(l.problem.vehicle, l.problem.substrates, with_eps(l.spec));
    const Eigen::VectorXd z = p.start(), g = p.constraints(z);
    const Vehicle v = p.vehicle_at(z);
    const Geometry geo = compute_geometry(v.drive, v.options);
    const double m_hd = drive_mass(geo, v.drive.length, v.drive);
    EXPECT_NEAR(g[p.row("drive_mass_max")], (m_hd - 2.1) / 2.1, 1e-12) << file;
    for (const auto& s : l.problem.substrates) {
      const CheckResult c = check_design(v, s);
      const int row = p.row(p.tier() ? "cost_of_transport_max." + s.name : "cost_of_transport_max");
      ASSERT_GE(row, 0) << file << " " << s.name;
      EXPECT_NEAR(g[row], (c.steady.cost_of_transport - 0.37) / 0.37, 1e-8) << file << " " << s.name;
      // And the closed form of docs/optimize.md: 4 pi tau / (m g (1 - i0) P).
      const double slip = c.tier ? c.tier->slip : 0.0;
      EXPECT_NEAR(c.steady.cost_of_transport,
                  4 * std::numbers::pi * c.steady.motor_torque / (c.steady.rover_mass * 9.81 * (1 - slip) * geo.pitch_length),
                  1e-12 * c.steady.cost_of_transport);
      // Without the tier, eq 50-51 make tau proportional to m and P = 2 pi r tan(phi): the cost of transport
      // is mu1 / ((cos phi - mu1 sin phi) tan phi), the helix angle's and mu1's alone.
      const double mu = v.contact.mu_drive, phi = geo.pitch_angle;
      if (!p.tier())
        EXPECT_NEAR(c.steady.cost_of_transport, mu / ((std::cos(phi) - mu * std::sin(phi)) * std::tan(phi)),
                    1e-12 * c.steady.cost_of_transport);
    }
    EXPECT_FALSE(p.rows()[p.row("drive_mass_max")].equality());
  }
}

TEST(DesignProblemPareto, ExactGradientsOfTheEpsilonRowsAndObjectivesMatchCentralDifferences) {
  for (const char* file : {"paper_maarco.yaml", "maarco_design.yaml", kTier}) {
    const Loaded l = load(file);
    for (auto objective : {DesignObjective::payload, DesignObjective::cost_of_transport, DesignObjective::drive_mass}) {
      for (auto form : {Formulation::simultaneous, Formulation::reduced}) {
        OptimizeSpec spec = with_eps(l.spec, objective);
        spec.formulation = form;
        const bool tier = std::string(file) == kTier;
        if (tier && form == Formulation::reduced) continue;  // the tier's Bekker sinkage needs the simultaneous form
        // One substrate: the cost of transport of several tier substrates is a maximum (not an objective).
        const DesignProblem p(l.problem.vehicle, {l.problem.substrates.front()}, spec);
        Eigen::VectorXd lo, hi;
        p.bounds(lo, hi);
        Eigen::VectorXd z = p.start();
        for (int i = 0; i < z.size(); ++i)
          if (p.columns()[i].kind == VariableKind::geometry || p.columns()[i].kind == VariableKind::payload)
            z[i] = lo[i] + 0.37 * (hi[i] - lo[i]);
        const std::string what = std::string(file) + " objective " + std::to_string(static_cast<int>(objective));
        const fixtures::DerivativeCheck inside = fixtures::check_gradient(p, z), at_start = fixtures::check_gradient(p, p.start());
        EXPECT_LT(inside.error, 1e-6) << what << ": " << inside;
        EXPECT_LT(at_start.error, 1e-6) << what << ": " << at_start;
        // A 1 % error in each epsilon row's largest derivative is caught and named. (Without the tier and in
        // the reduced form the cost of transport is mu1 / ((cos phi - mu1 sin phi) tan phi): the helix angle's
        // alone; the drive mass is the geometry's.)
        const Eigen::MatrixXd J = p.jacobian(z);
        for (const std::string row : {p.tier() ? "cost_of_transport_max." + p.substrates()[0].name : std::string("cost_of_transport_max"),
                                      std::string("drive_mass_max")}) {
          int col = 0;
          J.row(p.row(row)).cwiseAbs().maxCoeff(&col);
          // paper_maarco has neither: a fixed drive mass, and D and h as its only variables.
          if (std::string(file) == "paper_maarco.yaml") continue;
          EXPECT_GT(std::abs(J(p.row(row), col)), 1e-3) << what << " " << row;
          const fixtures::WrongJacobian wrong(p, p.row(row), col, 0.01);
          const fixtures::DerivativeCheck caught = fixtures::check_gradient(wrong, z);
          EXPECT_GT(caught.error, 1e-3) << what << " " << row;
          EXPECT_EQ(caught.row_name, row) << caught;
        }
        const bool constant = std::string(file) == "paper_maarco.yaml" && objective == DesignObjective::drive_mass;  // fixed mass
        if (objective != DesignObjective::payload && !constant) EXPECT_GT(p.objective_gradient(z).norm(), 0.0) << what;
        if (!p.has_exact_hessian()) continue;
        Eigen::VectorXd lambda(p.num_constraints());
        for (int j = 0; j < lambda.size(); ++j) lambda[j] = 0.3 + 0.17 * j;
        const fixtures::DerivativeCheck h = fixtures::check_hessian(p, z, 0.8, lambda);
        EXPECT_LT(h.error, 1e-5) << what << ": " << h;
      }
    }
  }
}

TEST(DesignOptimizerPareto, TheSecondObjectiveMinimisedIsNoMoreThanAtThePayloadOptimum) {
  // Minimising m_HD (or the cost of transport) gives at most the value of the payload optimum's design, and
  // with eps at the minimum the payload is at most the payload optimum's.
  const Loaded l = load("maarco_design.yaml");
  const Substrate snow = select_substrates(l.problem, {"snow"}).front();
  const DesignResult best = optimize_design(l.problem.vehicle, {snow}, l.spec, SolverKind::ipopt);
  ASSERT_EQ(best.solve.status, SolveStatus::converged) << best.solve.message;
  OptimizeSpec own = l.spec;
  own.objective = DesignObjective::drive_mass;
  const DesignResult light = optimize_design(l.problem.vehicle, {snow}, own, SolverKind::ipopt);
  ASSERT_EQ(light.solve.status, SolveStatus::converged) << light.solve.message;
  EXPECT_LT(light.drive_mass, best.drive_mass * (1 - 1e-3));
  OptimizeSpec eps = l.spec;
  eps.drive_mass_max = 0.5 * (light.drive_mass + best.drive_mass);
  const DesignResult mid = optimize_design(l.problem.vehicle, {snow}, eps, SolverKind::ipopt);
  ASSERT_EQ(mid.solve.status, SolveStatus::converged) << mid.solve.message;
  EXPECT_LE(mid.drive_mass, *eps.drive_mass_max * (1 + 1e-6));
  EXPECT_LT(mid.max_payload, best.max_payload);
  // The bound binds, and its sensitivity is the front's slope: positive kg of payload per kg of drive.
  bool binds = false;
  for (const auto& a : mid.active) binds = binds || a.name == "drive_mass_max";
  EXPECT_TRUE(binds);
  // ... and equals the central difference of re-optimised payloads (the envelope theorem on the new row).
  SolveOptions tight;
  tight.tolerance = 1e-12;
  auto payload_at = [&](double eps_kg) {
    OptimizeSpec e = l.spec;
    e.drive_mass_max = eps_kg;
    return optimize_design(l.problem.vehicle, {snow}, e, SolverKind::ipopt, tight).max_payload;
  };
  const double h = 1e-4, slope = (payload_at(*eps.drive_mass_max + h) - payload_at(*eps.drive_mass_max - h)) / (2 * h);
  int found = 0;
  for (const auto& s : mid.sensitivities)
    if (s.parameter == "optimize.drive_mass_max") {
      ++found;
      EXPECT_GT(s.derivative, 0) << s.derivative;
      EXPECT_NEAR(s.derivative, slope, 1e-4 * std::abs(slope)) << s.derivative << " vs " << slope;
    }
  EXPECT_EQ(found, 1);
}
