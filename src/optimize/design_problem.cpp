#include "screwprop/optimize/design_problem.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "screwprop/model/autodiff.hpp"
#include "screwprop/model/check.hpp"
#include "screwprop/model/keys.hpp"
#include "screwprop/model/payload.hpp"

namespace screwprop {

namespace {
constexpr int kParamsPerSubstrate = 3;  // cohesion, friction angle, density

template <class T>
T lift(double v, int size) {
  if constexpr (std::is_same_v<T, double>)
    return v;
  else if constexpr (std::is_same_v<T, AutoDiff>)
    return ad_constant(v, size);
  else
    return ad2_constant(v, size);
}
template <class T>
int derivative_size(const Eigen::Matrix<T, Eigen::Dynamic, 1>& z) {
  if constexpr (std::is_same_v<T, double>)
    return 0;
  else
    return static_cast<int>(z.size() ? z[0].derivatives().size() : 0);
}
int key_index(const std::string& key) {
  for (std::size_t i = 0; i < kDesignVariableKeys.size(); ++i)
    if (kDesignVariableKeys[i] == key) return static_cast<int>(i);
  return -1;
}
}  // namespace

DesignProblem::DesignProblem(const Vehicle& base, std::vector<Substrate> substrates, OptimizeSpec spec)
    : base_(base), substrates_(std::move(substrates)), spec_(std::move(spec)), variable_of_key_(kDesignVariableKeys.size(), -1) {
  for (const auto& p : parameters())
    if (!std::isfinite(p.value)) throw DesignError(p.name, fmt::format("must be finite (got {})", p.value));
  std::vector<double> scale, lower, upper, start;
  for (const auto& v : spec_.variables) {
    const int k = key_index(v.key);
    if (k < 0) throw DesignError("optimize.variables", fmt::format("'{}' cannot be a design variable", v.key));
    if ((v.key == "drive.pitch_angle" && base_.options.pitch_mode != PitchMode::fixed_angle) ||
        (v.key == "drive.pitch_length" && base_.options.pitch_mode != PitchMode::fixed_length))
      throw DesignError("optimize.variables",
                        fmt::format("{} does not hold under model.pitch_mode = {}", v.key, option_name(base_.options.pitch_mode)));
    if (!(v.lower > 0 && v.lower <= v.upper && std::isfinite(v.upper)))
      throw DesignError("optimize.variables." + v.key,
                        fmt::format("bounds [{}, {}] must be positive, finite and ordered", v.lower, v.upper));
    variable_of_key_[k] = static_cast<int>(scale.size());
    variable_names_.push_back(v.key);
    scale.push_back(v.upper);
    lower.push_back(v.lower / v.upper);
    upper.push_back(1.0);
    start.push_back(std::clamp(get_value(base_, v.key), v.lower, v.upper) / v.upper);
  }
  // Every corner of the geometry box must lie in the model's domain (the constraints are only defined there).
  const int nv = static_cast<int>(spec_.variables.size());
  for (int corner = 0; corner < (1 << nv); ++corner) {
    Vehicle v = base_;
    for (int i = 0; i < nv; ++i)
      set_value(v, spec_.variables[i].key, (corner >> i & 1) ? spec_.variables[i].upper : spec_.variables[i].lower);
    try {
      require_valid(v);
    } catch (const DesignError& e) {
      throw DesignError("optimize.variables",
                        fmt::format("the bounds leave the model's domain at a corner of the box: {}", e.what()));
    }
  }
  if (!(spec_.payload_lower >= 0 && spec_.payload_upper > spec_.payload_lower))
    throw DesignError("optimize.payload", "bounds must satisfy 0 <= lower < upper");
  if (!(spec_.safety_factor >= 1)) throw DesignError("optimize.safety_factor", "must be at least 1");

  // Payload: start from half the maximum payload of the start design on the weakest substrate.
  payload_index_ = static_cast<int>(scale.size());
  variable_names_.push_back("rover.payload");
  scale.push_back(spec_.payload_upper);
  lower.push_back(spec_.payload_lower / spec_.payload_upper);
  upper.push_back(1.0);
  Vehicle v0 = base_;
  for (int i = 0; i < nv; ++i) set_value(v0, spec_.variables[i].key, start[i] * scale[i]);
  double m0 = spec_.payload_upper;
  for (const auto& s : substrates_) {
    const PayloadResult r = max_payload(v0, s);
    if (r.status == PayloadStatus::ok) m0 = std::min(m0, r.max_payload);
    if (r.status == PayloadStatus::infeasible) m0 = spec_.payload_lower;
  }
  start.push_back(std::clamp(0.5 * m0, spec_.payload_lower, spec_.payload_upper) / spec_.payload_upper);

  const Geometry g0 = compute_geometry(v0.drive, v0.options);
  const double W0 = drive_load(rover_mass(start.back() * spec_.payload_upper, drive_mass(g0, v0.drive.length, v0.drive)));
  const double N0 = steady_normal_force(W0, g0.pitch_angle, base_.contact.mu_drive);
  const double tau0 = steady_motor_torque(N0, g0.pitch_angle, g0.effective_radius);
  if (spec_.formulation == Formulation::simultaneous) {
    // N and tau as decision variables (eq 50-51 as equalities); scaled by their start values.
    normal_index_ = static_cast<int>(scale.size());
    variable_names_.push_back("normal_force");
    const double Nref = std::max(N0, 1.0);
    scale.push_back(10 * Nref);
    lower.push_back(0);
    upper.push_back(kNoBound);
    start.push_back(N0 / (10 * Nref));
    torque_index_ = static_cast<int>(scale.size());
    variable_names_.push_back("motor_torque");
    const double tref = std::max(tau0, 1e-3);
    scale.push_back(10 * tref);
    lower.push_back(0);
    upper.push_back(kNoBound);
    start.push_back(tau0 / (10 * tref));
  }
  scale_ = Eigen::Map<Eigen::VectorXd>(scale.data(), static_cast<Eigen::Index>(scale.size()));
  lower_ = Eigen::Map<Eigen::VectorXd>(lower.data(), static_cast<Eigen::Index>(lower.size()));
  upper_ = Eigen::Map<Eigen::VectorXd>(upper.data(), static_cast<Eigen::Index>(upper.size()));
  start_ = Eigen::Map<Eigen::VectorXd>(start.data(), static_cast<Eigen::Index>(start.size()));

  std::vector<double> cl, cu, cs;
  auto add = [&](std::string name, double lo, double hi, double sc) {
    constraint_names_.push_back(std::move(name));
    cl.push_back(lo);
    cu.push_back(hi);
    cs.push_back(sc);
  };
  for (const auto& s : substrates_) add("substrate." + s.name, -kNoBound, 0, std::max(s.cohesion, 100.0));
  if (spec_.formulation == Formulation::simultaneous) {
    add("eq51_thrust_balance", 0, 0, std::max(W0, 1.0));
    add("eq50_torque_balance", 0, 0, std::max(tau0, 1e-3));
  }
  if (spec_.motor_torque_max) add("motor_torque_max", -kNoBound, 0, *spec_.motor_torque_max);
  if (spec_.motor_power_max) add("motor_power_max", -kNoBound, 0, *spec_.motor_power_max);
  if (spec_.flotation_reserve) add("flotation", -kNoBound, 0, *spec_.flotation_reserve * spec_.payload_upper);
  if (spec_.envelope_max) add("envelope_max", -kNoBound, 0, *spec_.envelope_max);
  constraint_lower_ = Eigen::Map<Eigen::VectorXd>(cl.data(), static_cast<Eigen::Index>(cl.size()));
  constraint_upper_ = Eigen::Map<Eigen::VectorXd>(cu.data(), static_cast<Eigen::Index>(cu.size()));
  constraint_scale_ = Eigen::Map<Eigen::VectorXd>(cs.data(), static_cast<Eigen::Index>(cs.size()));

  // A feasible start helps every solver (MMA above all): at the start geometry, the largest payload that
  // satisfies every inequality (N and tau from their closed forms), by bisection; the start takes half of it.
  auto feasible_at = [&](double m) {
    Eigen::VectorXd z = start_;
    z[payload_index_] = m / scale_[payload_index_];
    if (spec_.formulation == Formulation::simultaneous) {
      const double W = drive_load(rover_mass(m, drive_mass(g0, v0.drive.length, v0.drive)));
      const double N = steady_normal_force(W, g0.pitch_angle, base_.contact.mu_drive);
      z[normal_index_] = N / scale_[normal_index_];
      z[torque_index_] = steady_motor_torque(N, g0.pitch_angle, g0.effective_radius) / scale_[torque_index_];
    }
    const Eigen::VectorXd g = constraints(z);
    for (int j = 0; j < g.size(); ++j)
      if (constraint_lower_[j] != constraint_upper_[j] && !(g[j] <= constraint_upper_[j])) return std::pair{false, z};
    return std::pair{true, z};
  };
  double lo = spec_.payload_lower, hi = spec_.payload_upper;
  if (feasible_at(lo).first) {
    if (feasible_at(hi).first) lo = hi;
    for (int it = 0; it < 60 && hi - lo > 1e-9 * hi; ++it) (feasible_at(0.5 * (lo + hi)).first ? lo : hi) = 0.5 * (lo + hi);
    start_ = feasible_at(spec_.payload_lower + 0.5 * (lo - spec_.payload_lower)).second;
  }
}

void DesignProblem::bounds(Eigen::VectorXd& lo, Eigen::VectorXd& hi) const {
  lo = lower_;
  hi = upper_;
}
void DesignProblem::constraint_bounds(Eigen::VectorXd& lo, Eigen::VectorXd& hi) const {
  lo = constraint_lower_;
  hi = constraint_upper_;
}

std::vector<SensitivityParameter> DesignProblem::parameters() const {
  std::vector<SensitivityParameter> p;
  for (const auto& s : substrates_) {
    p.push_back({s.name + ".cohesion", "Pa", s.cohesion});
    p.push_back({s.name + ".friction_angle", "rad", s.friction_angle});
    p.push_back({s.name + ".density", "kg/m^3", s.density});
  }
  p.push_back({"contact.mu_drive", "-", base_.contact.mu_drive});
  p.push_back({"contact.mu_substrate", "-", base_.contact.mu_substrate});
  p.push_back({"drive.sinkage", "m", base_.drive.sinkage});
  p.push_back({"optimize.safety_factor", "-", spec_.safety_factor});
  return p;
}

// Objective (row 0) and constraints (rows 1..m) at scaled variables z, for parameter values `params`
// (in parameters() order). The one formula set behind values, Jacobians and sensitivities.
template <class T>
Eigen::Matrix<T, Eigen::Dynamic, 1> DesignProblem::evaluate(const Eigen::Matrix<T, Eigen::Dynamic, 1>& z,
                                                            const std::vector<T>& params) const {
  using std::cos;
  using std::sin;
  const int size = derivative_size(z);
  const std::size_t np = substrates_.size() * kParamsPerSubstrate;
  const T& mu1 = params[np];
  const T& mu2 = params[np + 1];
  const T& safety = params[np + 3];
  auto value = [&](int key) -> T {
    const int i = variable_of_key_[key];
    if (i >= 0) return T(z[i] * scale_[i]);
    if (kDesignVariableKeys[key] == "drive.sinkage") return params[np + 2];
    return lift<T>(get_value(base_, kDesignVariableKeys[key]), size);
  };
  const bool fixed_angle = base_.options.pitch_mode == PitchMode::fixed_angle;
  const ShapeT<T> shape{value(0), value(1), fixed_angle ? value(2) : value(3), value(4), value(5)};
  const GeometryT<T> g = compute_geometry(shape, base_.options);
  const T m_hd = drive_mass(g, shape.length, base_.drive);
  const T payload = z[payload_index_] * scale_[payload_index_];
  const T mass = rover_mass(payload, m_hd);
  const T W = drive_load(mass);
  T N, tau;
  if (spec_.formulation == Formulation::simultaneous) {
    N = z[normal_index_] * scale_[normal_index_];
    tau = z[torque_index_] * scale_[torque_index_];
  } else {
    N = steady_normal_force(W, g.pitch_angle, mu1);               // eq 51
    tau = steady_motor_torque(N, g.pitch_angle, g.effective_radius);  // eq 50, theta'' = 0
  }
  Eigen::Matrix<T, Eigen::Dynamic, 1> out(1 + num_constraints());
  out[0] = -z[payload_index_];  // maximise the payload
  int row = 1;
  auto put = [&](const T& v) {
    out[row] = v / constraint_scale_[row - 1];
    ++row;
  };
  const ContactT<T> contact{mu1, mu2};
  for (std::size_t k = 0; k < substrates_.size(); ++k) {
    SubstrateT<T> soil;
    soil.cohesion = params[k * kParamsPerSubstrate];
    soil.friction_angle = params[k * kParamsPerSubstrate + 1];
    soil.density = params[k * kParamsPerSubstrate + 2];
    const auto e = element_stresses(g, W, N, contact, soil.density);
    put(safety_margin(e.tensor, soil, base_.options.failure_criterion, safety));
  }
  if (spec_.formulation == Formulation::simultaneous) {
    put(thrust_balance(W, N, g.pitch_angle, mu1));                              // eq 51
    put(torque_balance(tau, W, N, g.pitch_angle, g.effective_radius, mu1));     // eq 50
  }
  if (spec_.motor_torque_max) put(T(tau - *spec_.motor_torque_max));
  if (spec_.motor_power_max) {
    const T omega = 2.0 * std::numbers::pi * spec_.target_speed / g.pitch_length;  // v = P omega / 2 pi
    put(T(tau * omega - *spec_.motor_power_max));
  }
  if (spec_.flotation_reserve) {
    // Hollow ballasts afloat: displaced water of both drives >= k times the rover mass.
    const T displaced = displaced_water_mass(g, shape.length, spec_.water_density);
    put(T(*spec_.flotation_reserve * mass - displaced));
  }
  if (spec_.envelope_max) put(T(shape.ballast_diameter + 2.0 * shape.blade_height - *spec_.envelope_max));
  return out;
}

namespace {
std::vector<double> parameter_values(const std::vector<SensitivityParameter>& ps) {
  std::vector<double> v;
  for (const auto& p : ps) v.push_back(p.value);
  return v;
}
}  // namespace

double DesignProblem::objective(const Eigen::VectorXd& z) const { return -z[payload_index_]; }

Eigen::VectorXd DesignProblem::objective_gradient(const Eigen::VectorXd& z) const {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(z.size());
  g[payload_index_] = -1;
  return g;
}

Eigen::VectorXd DesignProblem::constraints(const Eigen::VectorXd& z) const {
  return evaluate<double>(z, parameter_values(parameters())).tail(num_constraints());
}

// d(constraints) / d(variables), or / d(parameters): one forward AutoDiff pass seeded on either.
Eigen::MatrixXd DesignProblem::constraint_derivatives(const Eigen::VectorXd& z, bool wrt_parameters) const {
  const auto ps = parameters();
  const int n = wrt_parameters ? static_cast<int>(ps.size()) : num_variables();
  Eigen::Matrix<AutoDiff, Eigen::Dynamic, 1> za(z.size());
  for (int i = 0; i < z.size(); ++i) za[i] = wrt_parameters ? ad_constant(z[i], n) : ad_variable(z[i], n, i);
  std::vector<AutoDiff> params;
  for (std::size_t k = 0; k < ps.size(); ++k)
    params.push_back(wrt_parameters ? ad_variable(ps[k].value, n, static_cast<int>(k)) : ad_constant(ps[k].value, n));
  const auto out = evaluate<AutoDiff>(za, params);
  Eigen::MatrixXd J(num_constraints(), n);
  for (int j = 0; j < num_constraints(); ++j) {
    const auto& d = out[j + 1].derivatives();
    J.row(j) = d.size() == n ? Eigen::RowVectorXd(d.transpose()) : Eigen::RowVectorXd::Zero(n);
  }
  return J;
}

Eigen::MatrixXd DesignProblem::jacobian(const Eigen::VectorXd& z) const { return constraint_derivatives(z, false); }

Eigen::MatrixXd DesignProblem::lagrangian_hessian(const Eigen::VectorXd& z, double, const Eigen::VectorXd& lambda) const {
  const int n = num_variables();
  Eigen::Matrix<AutoDiff2, Eigen::Dynamic, 1> za(n);
  for (int i = 0; i < n; ++i) za[i] = ad2_variable(z[i], n, i);
  std::vector<AutoDiff2> params;
  for (double v : parameter_values(parameters())) params.push_back(ad2_constant(v, n));
  const auto out = evaluate<AutoDiff2>(za, params);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < num_constraints(); ++j) {
    const auto& d = out[j + 1].derivatives();
    for (int a = 0; a < d.size() && a < n; ++a)
      if (d[a].derivatives().size() == n) H.row(a) += lambda[j] * d[a].derivatives().transpose();
  }
  return 0.5 * (H + H.transpose());
}

std::vector<std::pair<int, int>> DesignProblem::jacobian_structure() const {
  // Dense but for the known zeros: no constraint but eq 50 and the motor limits sees tau, and the
  // substrate, eq 51 and the geometric rows do not.
  std::vector<std::pair<int, int>> s;
  for (int j = 0; j < num_constraints(); ++j) {
    const std::string& name = constraint_names_[j];
    const bool sees_torque = name == "eq50_torque_balance" || name.rfind("motor_", 0) == 0;
    for (int i = 0; i < num_variables(); ++i) {
      if (i == torque_index_ && !sees_torque) continue;
      if (name == "envelope_max" && i >= payload_index_) continue;
      s.emplace_back(j, i);
    }
  }
  return s;
}

Eigen::MatrixXd DesignProblem::constraint_parameter_jacobian(const Eigen::VectorXd& z) const {
  return constraint_derivatives(z, true);
}

Vehicle DesignProblem::vehicle_at(const Eigen::VectorXd& z) const {
  Vehicle v = base_;
  for (std::size_t i = 0; i < spec_.variables.size(); ++i) set_value(v, spec_.variables[i].key, z[i] * scale_[i]);
  v.rover.payload = payload_at(z);
  const Geometry g = compute_geometry(v.drive, v.options);
  v.drive.pitch_length = g.pitch_length;  // keep both pitch keys consistent for output
  v.drive.pitch_angle = g.pitch_angle;
  return v;
}

double DesignProblem::payload_at(const Eigen::VectorXd& z) const { return z[payload_index_] * scale_[payload_index_]; }

std::pair<double, double> DesignProblem::forces_at(const Eigen::VectorXd& z) const {
  if (spec_.formulation == Formulation::simultaneous)
    return {z[normal_index_] * scale_[normal_index_], z[torque_index_] * scale_[torque_index_]};
  const Vehicle v = vehicle_at(z);
  const Geometry g = compute_geometry(v.drive, v.options);
  const auto s = steady_state(rover_mass(v.rover.payload, drive_mass(g, v.drive.length, v.drive)), g.pitch_angle,
                              g.effective_radius, g.pitch_length, v.contact.mu_drive);
  return {s.normal_force, s.motor_torque};
}

template Eigen::Matrix<double, Eigen::Dynamic, 1> DesignProblem::evaluate<double>(
    const Eigen::Matrix<double, Eigen::Dynamic, 1>&, const std::vector<double>&) const;

}  // namespace screwprop
