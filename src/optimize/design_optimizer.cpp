#include "screwprop/optimize/design_optimizer.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "screwprop/model/check.hpp"
#include "screwprop/model/keys.hpp"

namespace screwprop {

Formulation formulation_for(SolverKind kind, Formulation requested) {
  // Derivative-free COBYLA handles eq 50-51 only to its trust-region radius: give it the exact closed forms.
  const SolverInfo& info = solver_info(kind);
  return info.equality_constraints && info.gradient_based ? requested : Formulation::reduced;
}

namespace {

// The active set at z and its KKT multipliers by least squares: grad f + J_A' lambda + sum_b sign_b e_b mu_b = 0.
struct ActiveSet {
  std::vector<int> rows, bound_vars;
  std::vector<double> bound_sign;
  std::vector<int> row_side;   // +1 active at the upper bound, -1 at the lower bound, 0 an equality
  Eigen::VectorXd lambda;      // rows first, then bounds
  double stationarity = 0;     // |grad f + A lambda|_inf
};

ActiveSet active_set(const DesignProblem& problem, const Eigen::VectorXd& z) {
  const int n = problem.num_variables();
  Eigen::VectorXd xl, xu;
  problem.bounds(xl, xu);
  const Eigen::VectorXd g = problem.constraints(z);
  const Eigen::MatrixXd J = problem.jacobian(z);
  // Active set: the eq 50-51 rows, inequalities within 1e-6 of their bound 0 (scaled units; every inequality
  // row is g <= 0), bounds within 1e-7.
  ActiveSet s;
  for (int j = 0; j < g.size(); ++j) {
    if (problem.rows()[j].equality()) s.rows.push_back(j), s.row_side.push_back(0);
    else if (std::abs(g[j]) <= 1e-6) s.rows.push_back(j), s.row_side.push_back(1);
  }
  for (int i = 0; i < n; ++i) {
    if (std::abs(z[i] - xu[i]) <= 1e-7 * std::max(1.0, std::abs(xu[i]))) s.bound_vars.push_back(i), s.bound_sign.push_back(1);
    else if (std::abs(z[i] - xl[i]) <= 1e-7 * std::max(1.0, std::abs(xl[i]))) s.bound_vars.push_back(i), s.bound_sign.push_back(-1);
  }
  const int na = static_cast<int>(s.rows.size()), nb = static_cast<int>(s.bound_vars.size());
  Eigen::MatrixXd A(n, na + nb);
  for (int a = 0; a < na; ++a) A.col(a) = J.row(s.rows[a]).transpose();
  for (int b = 0; b < nb; ++b) {
    A.col(na + b).setZero();
    A(s.bound_vars[b], na + b) = s.bound_sign[b];
  }
  const Eigen::VectorXd grad = problem.objective_gradient(z);
  s.lambda = A.colPivHouseholderQr().solve(-grad);
  s.stationarity = (grad + A * s.lambda).lpNorm<Eigen::Infinity>();
  return s;
}

// A sensitivity in the unit a designer reads: per mm for lengths, per degree for angles, SI otherwise; an
// entry that is zero to rounding (elasticity below 1e-9) is exactly 0, never -0.
Sensitivity in_physical_units(std::string name, const std::string& si_unit, double value, double derivative, double payload) {
  double factor = 1;  // unit per SI unit
  std::string unit = si_unit;
  if (si_unit == "m") factor = 1e3, unit = "mm";
  if (si_unit == "rad") factor = 180 / std::numbers::pi, unit = "deg";
  double e = payload > 0 ? value / payload * derivative : 0.0;
  if (!(std::abs(e) >= 1e-9) && !(value == 0 && std::abs(derivative) > 1e-9 * std::max(payload, 1e-300))) derivative = 0, e = 0;
  return {std::move(name), unit, value * factor, derivative / factor + 0.0, e + 0.0};
}

// d m*/d limit for the numeric limits of the spec (motor torque and power, target speed, flotation reserve,
// water density, envelope), by the envelope theorem: the rows' derivative in the limit comes from the problem
// rebuilt with the limit moved either way and evaluated at the optimum (each row is affine in its limit, so the
// central difference is exact to rounding), in physical units so that a row scale set by the limit does not
// matter.
std::vector<Sensitivity> limit_sensitivities(const Vehicle& base, const DesignProblem& problem, const ActiveSet& s,
                                             const DesignResult& r) {
  struct Limit {
    const char* name;
    const char* unit;
    double* (*field)(OptimizeSpec&);
  };
  const Limit limits[] = {
      {"optimize.motor_torque_max", "N m", [](OptimizeSpec& x) { return x.motor_torque_max ? &*x.motor_torque_max : nullptr; }},
      {"optimize.motor_power_max", "W", [](OptimizeSpec& x) { return x.motor_power_max ? &*x.motor_power_max : nullptr; }},
      {"optimize.target_speed", "m/s", [](OptimizeSpec& x) { return x.motor_power_max ? &x.target_speed : nullptr; }},
      {"optimize.flotation_reserve", "-", [](OptimizeSpec& x) { return x.flotation_reserve ? &*x.flotation_reserve : nullptr; }},
      {"optimize.water_density", "kg/m^3", [](OptimizeSpec& x) { return x.flotation_reserve ? &x.water_density : nullptr; }},
      {"optimize.envelope_max", "m", [](OptimizeSpec& x) { return x.envelope_max ? &*x.envelope_max : nullptr; }},
      // A Pareto front's epsilon: d m*/d epsilon is the front's slope there.
      {"optimize.cost_of_transport_max", "-",
       [](OptimizeSpec& x) { return x.cost_of_transport_max ? &*x.cost_of_transport_max : nullptr; }},
      {"optimize.drive_mass_max", "kg", [](OptimizeSpec& x) { return x.drive_mass_max ? &*x.drive_mass_max : nullptr; }},
  };
  auto physical_rows = [&](const OptimizeSpec& spec) {
    // The same base as `problem`, so the same variable scaling: z is the optimum there too.
    const DesignProblem p(base, problem.substrates(), spec);
    Eigen::VectorXd g = p.constraints(r.solve.x);
    for (int j = 0; j < g.size(); ++j) g[j] *= p.rows()[j].scale;
    return g;
  };
  std::vector<Sensitivity> out;
  for (const auto& limit : limits) {
    OptimizeSpec hi = problem.spec(), lo = problem.spec();
    double* up = limit.field(hi);
    if (!up) continue;
    const double value = *up, h = 1e-6 * std::abs(value);
    *up += h;
    *limit.field(lo) -= h;
    const Eigen::VectorXd dg = (physical_rows(hi) - physical_rows(lo)) / (2 * h);
    double df = 0;
    for (std::size_t a = 0; a < s.rows.size(); ++a) df += s.lambda[a] * dg[s.rows[a]] / problem.rows()[s.rows[a]].scale;
    out.push_back(in_physical_units(limit.name, limit.unit, value, -problem.payload_scale() * df, r.max_payload));
  }
  return out;
}

// d m*/d bound for every bound of every variable of the design (the payload's too): an active bound moves the
// optimum by its multiplier, payload_scale sign lambda / scale in physical units; an inactive one not at all.
std::vector<Sensitivity> bound_sensitivities(const DesignProblem& problem, const ActiveSet& s, const DesignResult& r) {
  std::vector<Sensitivity> out;
  const int na = static_cast<int>(s.rows.size());
  for (int i = 0; i < problem.num_variables(); ++i) {
    const VariableColumn& c = problem.columns()[i];
    if (c.kind != VariableKind::geometry && c.kind != VariableKind::payload) continue;
    const KeySpec* key = find_problem_key(c.name);
    const std::string unit = c.kind == VariableKind::payload ? "kg"
                             : key && key->dimension == dim::angle ? "rad"
                             : key && key->dimension == dim::length ? "m" : "-";
    for (double side : {-1.0, 1.0}) {
      double d = 0;
      for (std::size_t b = 0; b < s.bound_vars.size(); ++b)
        if (s.bound_vars[b] == i && s.bound_sign[b] == side)
          d = problem.payload_scale() * side * s.lambda[na + static_cast<int>(b)] / c.scale;
      const double bound = (side > 0 ? c.upper : c.lower) * c.scale;
      out.push_back(in_physical_units(fmt::format("bound {} ({})", c.name, side > 0 ? "upper" : "lower"), unit, bound, d,
                                      r.max_payload));
    }
  }
  return out;
}

}  // namespace

Eigen::VectorXd payload_parameter_derivatives(const DesignProblem& problem, const Eigen::VectorXd& z,
                                              std::vector<ActiveConstraint>* active) {
  const ActiveSet s = active_set(problem, z);
  const int na = static_cast<int>(s.rows.size()), nb = static_cast<int>(s.bound_vars.size());
  if (active) {
    active->clear();
    using Kind = ActiveConstraint::Kind;
    for (int a = 0; a < na; ++a)
      active->push_back({problem.constraint_name(s.rows[a]), s.lambda[a], s.row_side[a] == 0 ? Kind::equality : Kind::inequality});
    for (int b = 0; b < nb; ++b)
      active->push_back({problem.variable_name(s.bound_vars[b]) + (s.bound_sign[b] > 0 ? " (upper bound)" : " (lower bound)"),
                         s.lambda[na + b], Kind::bound});
  }
  // Envelope theorem: d f*/dp = lambda' dg_A/dp, and m* = -payload_scale f*.
  const Eigen::MatrixXd dg = problem.constraint_parameter_jacobian(z);
  Eigen::VectorXd df = Eigen::VectorXd::Zero(dg.cols());
  for (int a = 0; a < na; ++a) df += s.lambda[a] * dg.row(s.rows[a]).transpose();
  return -problem.payload_scale() * df;
}

std::vector<VerifiedRow> verify_design(const DesignProblem& problem, const DesignResult& r) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  std::vector<VerifiedRow> rows;
  // `floor`: a size below which the limit counts as that size (a thrust balance at T = 0 is judged in F_max).
  auto add = [&](std::string name, double value, double lower, double upper, std::string unit, double floor = 0.0) {
    const double size = std::max({std::isfinite(lower) ? std::abs(lower) : 0.0, std::isfinite(upper) ? std::abs(upper) : 0.0,
                                  std::abs(value), floor, 1e-300});
    const double tol = kVerifyTolerance * size;
    const bool holds = std::isfinite(value) && value >= lower - tol && value <= upper + tol;
    rows.push_back({std::move(name), value, lower, upper, std::move(unit), holds});
  };
  const OptimizeSpec& spec = problem.spec();
  const Vehicle& v = r.design;
  for (const auto& dv : spec.variables) add("bound " + dv.key, get_value(v, dv.key), dv.lower, dv.upper, "SI");
  add("bound rover.payload", r.max_payload, spec.payload_lower, spec.payload_upper, "kg");

  // U per substrate is optimize_design's check at the design (r.utilization); the steady state is the closed
  // form of eq 50-51 there, the same on every substrate.
  for (std::size_t k = 0; k < r.substrates.size(); ++k) {
    if (problem.reliability()) {
      // The chance row from the model's check of every draw (reliability_report), not from the solver's row;
      // the nominal payload search is no limit of a reliability-based design.
      add("reliability." + r.substrates[k].name, r.reliability.at(k).quantile_utilization, -inf, 1.0,
          "SF x U at the target quantile");
      continue;
    }
    add("substrate." + r.substrates[k].name, r.utilization[k] * spec.safety_factor, -inf, 1.0, "U x SF");
    const PayloadResult& p = r.payload_check[k];
    const double most = p.status == PayloadStatus::ok ? p.max_payload : p.status == PayloadStatus::unbounded ? inf : 0.0;
    add("payload_recheck." + r.substrates[k].name, r.max_payload, -inf, most, "kg");
  }
  const Geometry g = compute_geometry(v.drive, v.options);
  const SteadyState steady = steady_state(rover_mass(v.rover.payload, r.drive_mass), g.pitch_angle, g.effective_radius,
                                          g.pitch_length, v.contact.mu_drive);
  if (problem.tier()) {
    // The tier (docs/model.md §9.6): per substrate, the decision variables z, i0, N and tau against the tier's
    // own check at the design (Bekker root search, operating slip, eq 50-51 with the thrust), and its limits.
    const ModelOptions& opt = v.options;
    for (std::size_t k = 0; k < r.substrates.size(); ++k) {
      const std::string& name = r.substrates[k].name;
      const CheckResult& c = r.tier_check.at(k);
      const bool ok = c.tier && c.tier->status == TierStatus::ok;
      add("tier_status." + name, ok ? 0.0 : 1.0, -inf, 0.0, "-");
      if (!ok) continue;
      const TierState& t = *c.tier;
      const auto x = problem.state_at(r.solve.x, static_cast<int>(k));
      if (r.formulation == Formulation::simultaneous) {
        add("eq51_thrust_balance." + name, x.normal_force, c.steady.normal_force, c.steady.normal_force, "N");
        add("eq50_torque_balance." + name, x.motor_torque, c.steady.motor_torque, c.steady.motor_torque, "N m");
        if (opt.sinkage == SinkageModel::bekker) add("bekker_balance." + name, x.sinkage, t.sinkage, t.sinkage, "m");
        if (opt.traction == TractionModel::janosi) {
          // In thrust: the Janosi-Hanamoto thrust at the variable i0 against the required T, judged within
          // 1e-6 of F_max (at T = 0 the operating slip is 0, where a slip compared with itself has no scale).
          const double K = *r.substrates[k].shear_deformation_modulus;
          add("janosi_thrust." + name, janosi_fraction(x.slip * v.drive.length / K) * t.gross_thrust_max,
              t.required_thrust, t.required_thrust, "N", t.gross_thrust_max);
        }
      }
      if (opt.bearing_check == BearingCheck::on)
        add("bearing." + name, t.bearing.utilization * spec.safety_factor, -inf, 1.0, "U_b x SF");
      if (opt.traction == TractionModel::janosi) add("max_slip." + name, t.slip, -inf, opt.max_slip, "-");
      if (spec.motor_torque_max) add("motor_torque_max." + name, c.steady.motor_torque, -inf, *spec.motor_torque_max, "N m");
      if (spec.motor_power_max) {
        const double omega = 2 * std::numbers::pi * spec.target_speed / ((1 - t.slip) * g.pitch_length);
        add("motor_power_max." + name, c.steady.motor_torque * omega, -inf, *spec.motor_power_max, "W");
      }
      if (spec.cost_of_transport_max)
        add("cost_of_transport_max." + name, c.steady.cost_of_transport, -inf, *spec.cost_of_transport_max, "-");
    }
  } else {
    if (r.formulation == Formulation::simultaneous) {
      add("eq51_thrust_balance", r.normal_force, steady.normal_force, steady.normal_force, "N");
      add("eq50_torque_balance", r.motor_torque, steady.motor_torque, steady.motor_torque, "N m");
    }
    if (spec.motor_torque_max) add("motor_torque_max", steady.motor_torque, -inf, *spec.motor_torque_max, "N m");
    if (spec.motor_power_max) {
      const double omega = 2 * std::numbers::pi * spec.target_speed / g.pitch_length;  // v = P omega / 2 pi
      add("motor_power_max", steady.motor_torque * omega, -inf, *spec.motor_power_max, "W");
    }
    if (spec.cost_of_transport_max) add("cost_of_transport_max", steady.cost_of_transport, -inf, *spec.cost_of_transport_max, "-");
  }
  if (spec.drive_mass_max) add("drive_mass_max", r.drive_mass, -inf, *spec.drive_mass_max, "kg");
  if (spec.flotation_reserve) {
    const double displaced = displaced_water_mass(g, v.drive.length, spec.water_density);
    add("flotation", *spec.flotation_reserve * steady.rover_mass, -inf, displaced, "kg");
  }
  if (spec.envelope_max) add("envelope_max", outer_diameter(v.drive.ballast_diameter, v.drive.blade_height), -inf, *spec.envelope_max, "m");

  // KKT: the objective gradient lies in the cone of the active constraints' gradients (scaled problem), with
  // multipliers of the right sign. A point where the payload could still grow (say, 0 kg at a corner of the
  // box with nothing active) fails here even though every constraint holds.
  const ActiveSet s = active_set(problem, r.solve.x);
  add("kkt_stationarity", s.stationarity, -inf, kKktTolerance, "-");
  double worst_sign = 0;
  for (std::size_t a = 0; a < s.rows.size(); ++a) worst_sign = std::min(worst_sign, s.row_side[a] * s.lambda[a]);
  for (std::size_t b = 0; b < s.bound_vars.size(); ++b) worst_sign = std::min(worst_sign, s.lambda[s.rows.size() + b]);
  add("kkt_multiplier_signs", worst_sign, -kKktTolerance, inf, "-");
  return rows;
}

namespace {

// The spec's limits a deletion filter may drop, each with how to drop it: the optional limits, and the
// payload's lower bound (down to 0 kg). The model's own rows (the soil on each substrate, eq 50-51) stay:
// without them there is no design problem.
struct DroppableLimit {
  const char* name;
  bool (*present)(const OptimizeSpec&);
  void (*drop)(OptimizeSpec&);
};
const DroppableLimit kDroppable[] = {
    {"optimize.motor_torque_max", [](const OptimizeSpec& s) { return s.motor_torque_max.has_value(); },
     [](OptimizeSpec& s) { s.motor_torque_max.reset(); }},
    {"optimize.motor_power_max", [](const OptimizeSpec& s) { return s.motor_power_max.has_value(); },
     [](OptimizeSpec& s) { s.motor_power_max.reset(); }},
    {"optimize.flotation_reserve", [](const OptimizeSpec& s) { return s.flotation_reserve.has_value(); },
     [](OptimizeSpec& s) { s.flotation_reserve.reset(); }},
    {"optimize.envelope_max", [](const OptimizeSpec& s) { return s.envelope_max.has_value(); },
     [](OptimizeSpec& s) { s.envelope_max.reset(); }},
    {"optimize.cost_of_transport_max", [](const OptimizeSpec& s) { return s.cost_of_transport_max.has_value(); },
     [](OptimizeSpec& s) { s.cost_of_transport_max.reset(); }},
    {"optimize.drive_mass_max", [](const OptimizeSpec& s) { return s.drive_mass_max.has_value(); },
     [](OptimizeSpec& s) { s.drive_mass_max.reset(); }},
    {"optimize.payload (lower bound)", [](const OptimizeSpec& s) { return s.payload_lower > 0; },
     [](OptimizeSpec& s) { s.payload_lower = 0; }},
};

// A smallest set of the spec's limits that cannot hold together (a deletion filter: drop each limit in turn and
// keep it dropped when the rest is still infeasible; what remains is irreducible among the droppable limits).
// Empty when the model's own rows are infeasible without any of them (e.g. the soil fails with no payload).
std::vector<std::string> conflicting_limits(const Vehicle& base, const std::vector<Substrate>& substrates,
                                            const OptimizeSpec& spec, SolverKind solver, const SolveOptions& options) {
  auto infeasible = [&](const OptimizeSpec& s) {
    try {
      const DesignProblem p(base, substrates, s);
      return solve(p, solver, options).status == SolveStatus::infeasible;
    } catch (const DesignError&) {
      return false;
    }
  };
  OptimizeSpec kept = spec;
  std::vector<std::string> names;
  // With every droppable limit gone, is the model itself infeasible? Then no set of limits is to blame.
  OptimizeSpec bare = spec;
  for (const auto& l : kDroppable) l.drop(bare);
  if (infeasible(bare)) return names;
  for (const auto& l : kDroppable) {
    if (!l.present(kept)) continue;
    OptimizeSpec without = kept;
    l.drop(without);
    if (infeasible(without)) kept = without;  // not needed for the conflict
    else names.emplace_back(l.name);
  }
  return names;
}

}  // namespace

DesignResult optimize_design(const Vehicle& base, const std::vector<Substrate>& substrates, OptimizeSpec spec,
                             SolverKind solver, const SolveOptions& options) {
  spec.formulation = formulation_for(solver, spec.formulation);
  const DesignProblem problem(base, substrates, spec);
  // The tier has no exact Hessian (bekker_shape: first derivatives only): Ipopt falls back to L-BFGS, and says so.
  const bool hessian_fallback = solver == SolverKind::ipopt && options.exact_hessian && !problem.has_exact_hessian();
  DesignResult r;
  r.solver = solver;
  r.formulation = spec.formulation;
  r.substrates = substrates;
  r.solve = solve(problem, solver, options);
  if (hessian_fallback)
    r.solve.message += "; note: --hessian exact (optimize.hessian: exact) is not available with the terramechanics tier, "
                       "so Ipopt used its L-BFGS approximation (docs/optimize.md)";
  const Eigen::VectorXd& z = r.solve.x;
  if (z.size() != problem.num_variables()) return r;
  r.design = problem.vehicle_at(z);
  r.max_payload = problem.payload_at(z);
  std::tie(r.normal_force, r.motor_torque) = problem.forces_at(z);
  const Geometry g = compute_geometry(r.design.drive, r.design.options);
  r.drive_mass = drive_mass(g, r.design.drive.length, r.design.drive);
  for (const auto& s : substrates) {
    // With the tier, its own check (the sinkage from the Bekker balance, N and tau with the thrust).
    const CheckResult c = problem.tier() ? check_design(r.design, s) : check_design(g, r.design, s);
    if (problem.tier()) r.tier_check.push_back(c);
    r.utilization.push_back(c.utilization);
    r.payload_check.push_back(max_payload(g, r.design, s));
  }
  if (problem.reliability())
    for (std::size_t k = 0; k < substrates.size(); ++k)
      r.reliability.push_back(reliability_report(*problem.reliability(), r.design, substrates[k], static_cast<int>(k),
                                                 spec.safety_factor));
  if (r.solve.status == SolveStatus::infeasible) {
    // Say why: the rows that do not hold at the solver's last point, and the limits that cannot hold together.
    r.verification = verify_design(problem, r);
    r.conflicting_limits = conflicting_limits(base, substrates, spec, solver, options);
    std::vector<std::string> violated;
    for (const auto& row : r.verification)
      if (!row.holds && row.name.rfind("kkt_", 0) != 0 && row.name.rfind("payload_recheck", 0) != 0)
        violated.push_back(fmt::format("{} = {:.6g} {} (limit {:.6g})", row.name, row.value, row.unit,
                                       std::isfinite(row.upper) && row.value > row.upper ? row.upper : row.lower));
    r.solve.message += r.conflicting_limits.empty()
                           ? "; no limit of the optimize: section is to blame: the model's own constraints (the soil "
                             "at the safety factor, eq 50-51) cannot hold anywhere in the variables' bounds"
                           : fmt::format("; these limits cannot hold together: {}", fmt::join(r.conflicting_limits, ", "));
    if (!violated.empty()) r.solve.message += fmt::format("; at the solver's last point: {}", fmt::join(violated, "; "));
    return r;
  }
  if (r.solve.status != SolveStatus::converged) return r;
  r.verification = verify_design(problem, r);
  std::vector<std::string> failed;
  for (const auto& row : r.verification)
    if (!row.holds) failed.push_back(row.name);
  if (!failed.empty()) {
    r.solve.status = SolveStatus::failed_verification;
    r.solve.message += "; the independent check of the answer failed on: " + fmt::format("{}", fmt::join(failed, ", "));
    return r;
  }
  const Eigen::VectorXd d = payload_parameter_derivatives(problem, z, &r.active);
  if (spec.objective != DesignObjective::payload) return r;  // the sensitivities are the payload's
  const auto& params = problem.parameters();
  const bool sinkage_is_variable = std::any_of(spec.variables.begin(), spec.variables.end(),
                                               [](const DesignVariable& v) { return v.key == "drive.sinkage"; });
  for (std::size_t k = 0; k < params.size(); ++k) {
    if (params[k].kind == ParameterKind::sinkage && (sinkage_is_variable || base.options.sinkage == SinkageModel::bekker))
      continue;  // a variable, or (Bekker) not used
    r.sensitivities.push_back(in_physical_units(params[k].name, params[k].unit, params[k].value, d[k], r.max_payload));
  }
  const ActiveSet active = active_set(problem, z);
  for (auto& e : limit_sensitivities(base, problem, active, r)) r.sensitivities.push_back(std::move(e));
  for (auto& e : bound_sensitivities(problem, active, r)) r.sensitivities.push_back(std::move(e));
  std::stable_sort(r.sensitivities.begin(), r.sensitivities.end(),
                   [](const Sensitivity& a, const Sensitivity& b) { return std::abs(a.elasticity) > std::abs(b.elasticity); });
  return r;
}

}  // namespace screwprop
