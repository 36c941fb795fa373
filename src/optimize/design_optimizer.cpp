#include "screwprop/optimize/design_optimizer.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#include "screwprop/model/check.hpp"

namespace screwprop {

Formulation formulation_for(SolverKind kind, Formulation requested) {
  // Derivative-free COBYLA handles eq 50-51 only to its trust-region radius: give it the exact closed forms.
  const SolverInfo& info = solver_info(kind);
  return info.equality_constraints && info.gradient_based ? requested : Formulation::reduced;
}

Eigen::VectorXd payload_parameter_derivatives(const DesignProblem& problem, const Eigen::VectorXd& z,
                                              std::vector<ActiveConstraint>* active) {
  const int n = problem.num_variables();
  Eigen::VectorXd xl, xu;
  problem.bounds(xl, xu);
  const Eigen::VectorXd g = problem.constraints(z);
  const Eigen::MatrixXd J = problem.jacobian(z);
  // Active set: the eq 50-51 rows, inequalities within 1e-6 of their bound 0 (scaled units), bounds within 1e-7.
  std::vector<int> rows, bound_vars;
  std::vector<double> bound_sign;
  for (int j = 0; j < g.size(); ++j)
    if (problem.rows()[j].equality() || std::abs(g[j]) <= 1e-6) rows.push_back(j);
  for (int i = 0; i < n; ++i) {
    if (std::abs(z[i] - xu[i]) <= 1e-7 * std::max(1.0, std::abs(xu[i]))) bound_vars.push_back(i), bound_sign.push_back(1);
    else if (std::abs(z[i] - xl[i]) <= 1e-7 * std::max(1.0, std::abs(xl[i]))) bound_vars.push_back(i), bound_sign.push_back(-1);
  }
  // Stationarity: grad f + J_A' lambda + sum_b sign_b e_b mu_b = 0, solved in the least-squares sense.
  const int na = static_cast<int>(rows.size()), nb = static_cast<int>(bound_vars.size());
  Eigen::MatrixXd A(n, na + nb);
  for (int a = 0; a < na; ++a) A.col(a) = J.row(rows[a]).transpose();
  for (int b = 0; b < nb; ++b) {
    A.col(na + b).setZero();
    A(bound_vars[b], na + b) = bound_sign[b];
  }
  const Eigen::VectorXd lambda = A.colPivHouseholderQr().solve(-problem.objective_gradient(z));
  if (active) {
    active->clear();
    for (int a = 0; a < na; ++a) active->push_back({problem.constraint_name(rows[a]), lambda[a]});
    for (int b = 0; b < nb; ++b)
      active->push_back({problem.variable_name(bound_vars[b]) + (bound_sign[b] > 0 ? " (upper bound)" : " (lower bound)"),
                         lambda[na + b]});
  }
  // Envelope theorem: d f*/dp = lambda' dg_A/dp, and m* = -payload_scale f*.
  const Eigen::MatrixXd dg = problem.constraint_parameter_jacobian(z);
  Eigen::VectorXd df = Eigen::VectorXd::Zero(dg.cols());
  for (int a = 0; a < na; ++a) df += lambda[a] * dg.row(rows[a]).transpose();
  return -problem.payload_scale() * df;
}

DesignResult optimize_design(const Vehicle& base, const std::vector<Substrate>& substrates, OptimizeSpec spec,
                             SolverKind solver, const SolveOptions& options) {
  spec.formulation = formulation_for(solver, spec.formulation);
  const DesignProblem problem(base, substrates, spec);
  DesignResult r;
  r.solver = solver;
  r.formulation = spec.formulation;
  r.substrates = substrates;
  r.solve = solve(problem, solver, options);
  const Eigen::VectorXd& z = r.solve.x;
  if (z.size() != problem.num_variables()) return r;
  r.design = problem.vehicle_at(z);
  r.max_payload = problem.payload_at(z);
  std::tie(r.normal_force, r.motor_torque) = problem.forces_at(z);
  const Geometry g = compute_geometry(r.design.drive, r.design.options);
  r.drive_mass = drive_mass(g, r.design.drive.length, r.design.drive);
  for (const auto& s : substrates) {
    const CheckResult c = check_design(g, r.design, s);
    r.utilization.push_back(c.utilization);
    r.payload_check.push_back(max_payload(g, r.design, s));
  }
  if (r.solve.status != SolveStatus::converged) return r;
  const Eigen::VectorXd d = payload_parameter_derivatives(problem, z, &r.active);
  const auto& params = problem.parameters();
  const bool sinkage_is_variable = std::any_of(spec.variables.begin(), spec.variables.end(),
                                               [](const DesignVariable& v) { return v.key == "drive.sinkage"; });
  for (std::size_t k = 0; k < params.size(); ++k) {
    if (params[k].kind == ParameterKind::sinkage && sinkage_is_variable) continue;
    const double e = r.max_payload > 0 ? params[k].value / r.max_payload * d[k] : 0.0;
    r.sensitivities.push_back({params[k].name, params[k].unit, params[k].value, d[k], e});
  }
  std::stable_sort(r.sensitivities.begin(), r.sensitivities.end(),
                   [](const Sensitivity& a, const Sensitivity& b) { return std::abs(a.elasticity) > std::abs(b.elasticity); });
  return r;
}

}  // namespace screwprop
