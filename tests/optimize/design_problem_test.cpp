#include "screwprop/optimize/design_problem.hpp"

#include <gtest/gtest.h>

#include <cmath>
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
    EXPECT_LT(fixtures::gradient_error(p, z), 1e-6) << file;
    EXPECT_LT(fixtures::gradient_error(p, p.start()), 1e-6) << file;
    // The checker catches a 1 % error in the substrate row.
    const fixtures::WrongJacobian wrong(p, 0, 0, 0.01);
    EXPECT_GT(fixtures::gradient_error(wrong, z), 1e-3);
  });
}

TEST(DesignProblem, ExactHessianMatchesCentralDifferencesOfTheGradient) {
  for_each_example_problem([](const DesignProblem& p, const std::string& file) {
    Eigen::VectorXd lambda(p.num_constraints());
    for (int j = 0; j < lambda.size(); ++j) lambda[j] = 0.3 + 0.17 * j;  // any multipliers
    EXPECT_LT(fixtures::hessian_error(p, p.start(), 1.0, lambda), 1e-5) << file;
    const fixtures::WrongJacobian wrong(p, -1, 0, 0.01);
    EXPECT_GT(fixtures::hessian_error(wrong, p.start(), 1.0, lambda), 1e-3) << file;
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
  const auto params = p.parameters();
  for (std::size_t k = 0; k < params.size(); ++k) {
    const double h = 1e-6 * std::max(1.0, std::abs(params[k].value));
    auto with = [&](double delta) {
      std::vector<double> v;
      for (const auto& q : params) v.push_back(q.value);
      v[k] += delta;
      return Eigen::VectorXd(p.evaluate<double>(z, v).tail(p.num_constraints()));
    };
    const Eigen::VectorXd fd = (with(h) - with(-h)) / (2 * h);
    for (int j = 0; j < fd.size(); ++j)
      EXPECT_NEAR(J(j, k), fd[j], 1e-6 * std::max(1.0, std::abs(fd[j]))) << params[k].name << " row " << j;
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
    EXPECT_NEAR(g[k] * std::max(s.cohesion, 100.0), 1.5 * c.tau_max - c.strength, 1e-8 * c.strength);
  }
  EXPECT_NEAR(g[4], 0, 1e-12);  // eq 51 holds at the start (closed-form N)
  EXPECT_NEAR(g[5], 0, 1e-12);  // eq 50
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
    EXPECT_LT(a.solve.max_violation, 1e-7);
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
      for (int i = 0; i < nv; ++i) z[i] = get_value(v, l.spec.variables[i].key) / l.spec.variables[i].upper;
      auto feasible = [&](double m) {
        z[p.payload_index()] = m / p.payload_scale();
        const Eigen::VectorXd g2 = p.constraints(z);
        Eigen::VectorXd gl, gu;
        p.constraint_bounds(gl, gu);
        for (int j = 0; j < g2.size(); ++j)
          if (gl[j] != gu[j] && g2[j] > gu[j]) return false;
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
      const DesignProblem p(v, {s}, l.spec);
      Eigen::VectorXd gl, gu;
      p.constraint_bounds(gl, gu);
      // Feasible payloads of the perturbed design are bounded by flotation, envelope and torque too; check the
      // optimiser's payload is infeasible there or no larger.
      Vehicle w = v;
      w.rover.payload = r.max_payload * (1 + 1e-6);
      const Geometry g = compute_geometry(w.drive, w.options);
      const double mass = w.rover.payload + 2 * drive_mass(g, w.drive.length, w.drive);
      const double displaced = 2 * 1000 * std::numbers::pi * g.ballast_radius * g.ballast_radius * w.drive.length;
      const bool floats = displaced >= *l.spec.flotation_reserve * mass;
      const bool fits = w.drive.ballast_diameter + 2 * w.drive.blade_height <= *l.spec.envelope_max;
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
  auto reoptimised = [&](const std::string& name, double delta) {
    Vehicle v = l.problem.vehicle;
    Substrate t = s;
    OptimizeSpec sp = spec;
    if (name == s.name + ".cohesion") t.cohesion += delta;
    if (name == s.name + ".friction_angle") t.friction_angle += delta;
    if (name == s.name + ".density") t.density += delta;
    if (name == "contact.mu_drive") v.contact.mu_drive += delta;
    if (name == "contact.mu_substrate") v.contact.mu_substrate += delta;
    if (name == "drive.sinkage") v.drive.sinkage += delta;
    if (name == "optimize.safety_factor") sp.safety_factor += delta;
    SolveOptions o;
    o.tolerance = 1e-12;
    return optimize_design(v, {t}, sp, SolverKind::ipopt, o).max_payload;
  };
  ASSERT_FALSE(r.sensitivities.empty());
  for (const auto& sens : r.sensitivities) {
    const double h = 1e-4 * std::max(std::abs(sens.value), 1e-2);
    const double fd = (reoptimised(sens.parameter, h) - reoptimised(sens.parameter, -h)) / (2 * h);
    EXPECT_NEAR(sens.derivative, fd, 2e-3 * std::max(std::abs(fd), 1e-3 * r.max_payload / std::abs(sens.value)))
        << sens.parameter;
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
