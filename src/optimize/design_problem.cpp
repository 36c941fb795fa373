#include "screwprop/optimize/design_problem.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <tuple>

#include "screwprop/model/autodiff.hpp"
#include "screwprop/model/check.hpp"
#include "screwprop/model/keys.hpp"
#include "screwprop/model/payload.hpp"

namespace screwprop {

namespace {
template <class T>
int derivative_size(const Eigen::Matrix<T, Eigen::Dynamic, 1>& z) {
  if constexpr (std::is_same_v<T, double>)
    return 0;
  else
    return static_cast<int>(z.size() ? z[0].derivatives().size() : 0);
}

// The drive shape entry each geometry key sets (both pitch keys set the pitch; the pitch mode says which holds).
std::optional<ShapeField> shape_field_of(const std::string& key) {
  if (key == "drive.ballast_diameter") return ShapeField::ballast_diameter;
  if (key == "drive.blade_height") return ShapeField::blade_height;
  if (key == "drive.pitch_angle" || key == "drive.pitch_length") return ShapeField::pitch;
  if (key == "drive.length") return ShapeField::length;
  if (key == "drive.sinkage") return ShapeField::sinkage;
  return std::nullopt;
}
}  // namespace

DesignProblem::DesignProblem(const Vehicle& base, std::vector<Substrate> substrates, OptimizeSpec spec)
    : base_(base), substrates_(std::move(substrates)), spec_(std::move(spec)) {
  parameters_ = parameter_table();
  values_ = lifted_parameters<double>([](double v, int) { return v; });
  add_geometry_columns();
  check_domain();
  const StartDesign s = add_payload_column();
  if (spec_.formulation == Formulation::simultaneous) tier() ? add_tier_columns(s) : add_force_columns(s);
  add_rows(s);
  start_ = feasible_start(s);
  if (spec_.objective != DesignObjective::payload) {
    // A Pareto front's second objective, minimised, scaled by its value at the start.
    if (spec_.objective == DesignObjective::cost_of_transport && tier() && substrates_.size() > 1)
      throw DesignError("optimize.objective", "the cost of transport of several substrates under the terramechanics tier "
                                              "is a maximum over them, not smooth: give the front's range (--eps LO:HI:N)");
    objective_reference_ = std::max(std::abs(evaluate<double>(start_, values_)[0]), 1e-12);
  }
}

// Every parameter a sensitivity is reported for, with its value; all must be finite.
std::vector<SensitivityParameter> DesignProblem::parameter_table() const {
  std::vector<SensitivityParameter> p;
  for (std::size_t k = 0; k < substrates_.size(); ++k) {
    const Substrate& s = substrates_[k];
    const int i = static_cast<int>(k);
    p.push_back({ParameterKind::cohesion, i, s.name + ".cohesion", "Pa", s.cohesion});
    p.push_back({ParameterKind::friction_angle, i, s.name + ".friction_angle", "rad", s.friction_angle});
    p.push_back({ParameterKind::density, i, s.name + ".density", "kg/m^3", s.density});
  }
  p.push_back({ParameterKind::mu_drive, -1, "contact.mu_drive", "-", base_.contact.mu_drive});
  p.push_back({ParameterKind::mu_substrate, -1, "contact.mu_substrate", "-", base_.contact.mu_substrate});
  p.push_back({ParameterKind::sinkage, -1, "drive.sinkage", "m", base_.drive.sinkage});
  p.push_back({ParameterKind::safety_factor, -1, "optimize.safety_factor", "-", spec_.safety_factor});
  // The tier's values, where the tier uses them (docs/model.md §9.6): Bekker's n, k_c, k_phi for the
  // sinkage and the compaction resistance, K for the slip, and the drawbar pull whenever the tier is on.
  const ModelOptions& opt = base_.options;
  if (tier_on(base_)) {
    const bool bekker = opt.sinkage == SinkageModel::bekker || opt.motion_resistance == MotionResistance::compaction;
    const bool janosi = opt.traction == TractionModel::janosi;
    for (std::size_t k = 0; k < substrates_.size(); ++k) {
      const Substrate& s = substrates_[k];
      const int i = static_cast<int>(k);
      if (bekker) {
        const BekkerSoil b = bekker_soil(s);  // throws DesignError naming a missing key
        const std::string n_unit = fmt::format("N/m^{:g}", b.n + 1), phi_unit = fmt::format("N/m^{:g}", b.n + 2);
        p.push_back({ParameterKind::bekker_n, i, s.name + ".bekker_n", "-", b.n});
        p.push_back({ParameterKind::bekker_k_c, i, s.name + ".bekker_k_c", n_unit, b.k_c});
        p.push_back({ParameterKind::bekker_k_phi, i, s.name + ".bekker_k_phi", phi_unit, b.k_phi});
      }
      if (janosi) {
        if (!s.shear_deformation_modulus)
          throw DesignError("substrate.shear_deformation_modulus",
                            fmt::format("model.traction = janosi needs it, and substrate {} does not give it", s.name));
        p.push_back({ParameterKind::shear_deformation_modulus, i, s.name + ".shear_deformation_modulus", "m",
                     *s.shear_deformation_modulus});
      }
    }
    p.push_back({ParameterKind::drawbar_pull, -1, "rover.drawbar_pull", "N", base_.rover.drawbar_pull});
  }
  for (const auto& e : p)
    if (!std::isfinite(e.value)) throw DesignError(e.name, fmt::format("must be finite (got {})", e.value));
  return p;
}

// The parameter table on the scalar T: every entry lift(value, index).
template <class T, class Lift>
DesignParametersT<T> DesignProblem::lifted_parameters(Lift&& lift) const {
  DesignParametersT<T> p;
  p.substrates.resize(substrates_.size());
  p.tier_soils.resize(substrates_.size());
  for (std::size_t k = 0; k < substrates_.size(); ++k) p.substrates[k].name = substrates_[k].name;
  // The tier's values the run does not use stay default-constructed: no formula reads them.
  for (std::size_t k = 0; k < parameters_.size(); ++k)
    parameter_entry(p, parameters_[k]) = lift(parameters_[k].value, static_cast<int>(k));
  return p;
}

// One column per geometry key of the spec, scaled by its upper bound.
void DesignProblem::add_geometry_columns() {
  for (const auto& v : spec_.variables) {
    const std::optional<ShapeField> field = shape_field_of(v.key);
    if (!field) throw DesignError("optimize.variables", fmt::format("'{}' cannot be a design variable", v.key));
    if ((v.key == "drive.pitch_angle" && base_.options.pitch_mode != PitchMode::fixed_angle) ||
        (v.key == "drive.pitch_length" && base_.options.pitch_mode != PitchMode::fixed_length))
      throw DesignError("optimize.variables",
                        fmt::format("{} does not hold under model.pitch_mode = {}", v.key, option_name(base_.options.pitch_mode)));
    if (!(v.lower > 0 && v.lower <= v.upper && std::isfinite(v.upper)))
      throw DesignError("optimize.variables." + v.key,
                        fmt::format("bounds [{}, {}] must be positive, finite and ordered", v.lower, v.upper));
    columns_.push_back({VariableKind::geometry, v.key, *field, v.upper, v.lower / v.upper, 1.0,
                        std::clamp(get_value(base_, v.key), v.lower, v.upper) / v.upper});
  }
}

// Every corner of the geometry box must lie in the model's domain (the constraints are only defined there),
// and the payload bounds and SF must make sense.
void DesignProblem::check_domain() const {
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
  // The tier (docs/model.md §9.6): the Bekker balance gives the sinkage, so it cannot also be a variable; and the
  // reduced formulation has no columns for z and i0, whose closed forms would be root searches.
  const ModelOptions& opt = base_.options;
  for (const auto& v : spec_.variables)
    if (v.key == "drive.sinkage" && opt.sinkage == SinkageModel::bekker)
      throw DesignError("optimize.variables", "drive.sinkage cannot be a design variable with model.sinkage = bekker: "
                                              "the Bekker balance gives the sinkage");
  if (spec_.formulation == Formulation::reduced &&
      (opt.sinkage == SinkageModel::bekker || opt.traction == TractionModel::janosi))
    throw DesignError(opt.sinkage == SinkageModel::bekker ? "model.sinkage" : "model.traction",
                      fmt::format("the reduced formulation (solvers mma, cobyla, isres) cannot carry model.sinkage = {} with "
                                  "model.traction = {}: the sinkage and the slip are decision variables of the simultaneous "
                                  "formulation only; use --solver ipopt or slsqp (docs/optimize.md)",
                                  option_name(opt.sinkage), option_name(opt.traction)));
}

// The payload column, starting from half the maximum payload of the start design on the weakest substrate;
// returns that design with its steady state. The column is scaled by a reference mass of the start design
// (that payload, or twice the drive mass, at least 1 kg), never by the payload bound: a bound of 1e12 kg would
// otherwise shrink every payload step, and the flotation row with it, below the solvers' tolerances.
DesignProblem::StartDesign DesignProblem::add_payload_column() {
  StartDesign s{base_, {}};
  for (const auto& c : columns_) set_value(s.vehicle, c.name, c.start * c.scale);
  s.geometry = compute_geometry(s.vehicle.drive, s.vehicle.options);
  s.drive_mass = drive_mass(s.geometry, s.vehicle.drive.length, s.vehicle.drive);
  double m0 = spec_.payload_upper, found = 0;
  for (const auto& sub : substrates_) {
    const PayloadResult r = max_payload(s.vehicle, sub);
    if (r.status == PayloadStatus::ok) m0 = std::min(m0, r.max_payload), found = std::max(found, r.max_payload);
    if (r.status == PayloadStatus::infeasible) m0 = spec_.payload_lower;
  }
  payload_reference_ = std::max({1.0, 2 * s.drive_mass, std::min(found, spec_.payload_upper)});
  const double scale = payload_reference_;
  payload_index_ = static_cast<int>(columns_.size());
  const double start = std::clamp(0.5 * m0, spec_.payload_lower, spec_.payload_upper) / scale;
  columns_.push_back({VariableKind::payload, "rover.payload", ShapeField::ballast_diameter, scale,
                      spec_.payload_lower / scale, spec_.payload_upper / scale, start});
  s.drive_load = drive_load(rover_mass(start * scale, s.drive_mass));
  s.normal_force = steady_normal_force(s.drive_load, s.geometry.pitch_angle, base_.contact.mu_drive);
  s.motor_torque = steady_motor_torque(s.normal_force, s.geometry.pitch_angle, s.geometry.effective_radius);
  return s;
}

// N and tau as decision variables (eq 50-51 as equalities), scaled by ten times their start values.
void DesignProblem::add_force_columns(const StartDesign& s) {
  const double Nref = std::max(s.normal_force, 1.0), tref = std::max(s.motor_torque, 1e-3);
  normal_index_ = static_cast<int>(columns_.size());
  columns_.push_back({VariableKind::normal_force, "normal_force", ShapeField::ballast_diameter, 10 * Nref, 0, kNoBound,
                      s.normal_force / (10 * Nref)});
  torque_index_ = static_cast<int>(columns_.size());
  columns_.push_back({VariableKind::motor_torque, "motor_torque", ShapeField::ballast_diameter, 10 * tref, 0, kNoBound,
                      s.motor_torque / (10 * tref)});
}

// The tier's state columns, per substrate (docs/model.md §9.6): z (model.sinkage = bekker), i0 (model.traction =
// janosi), N and tau, started at the model's state of the start design on that substrate. z is scaled by the
// start's 2R, N and tau by ten times their start values.
void DesignProblem::add_tier_columns(const StartDesign& s) {
  const ModelOptions& opt = base_.options;
  const double R0 = bearing_radius(s.geometry, opt.sinkage_reference);
  state_.assign(substrates_.size(), {});
  for (std::size_t k = 0; k < substrates_.size(); ++k) {
    const std::string& name = substrates_[k].name;
    const int sub = static_cast<int>(k);
    // The fallback when the model has no state there (buried, immobile): mid-depth, the slip limit, eq 51.
    double z0 = opt.sinkage == SinkageModel::bekker ? R0 : s.vehicle.drive.sinkage, i0 = opt.max_slip;
    double N0 = s.normal_force, tau0 = s.motor_torque;
    try {
      Vehicle v = s.vehicle;
      v.rover.payload = s.drive_load * 2.0 / kGravity - 2.0 * s.drive_mass;
      const CheckResult c = check_design(v, substrates_[k]);
      if (c.tier && c.tier->status == TierStatus::ok) {
        z0 = c.tier->sinkage, i0 = c.tier->slip;
        N0 = c.steady.normal_force, tau0 = c.steady.motor_torque;
      }
    } catch (const DesignError&) {
    }
    StateColumns& st = state_[k];
    auto add = [&](VariableKind kind, const std::string& what, double scale, double lower, double upper, double start) {
      const int i = static_cast<int>(columns_.size());
      columns_.push_back({kind, what + "." + name, ShapeField::ballast_diameter, scale, lower, upper, start / scale, sub});
      return i;
    };
    if (opt.sinkage == SinkageModel::bekker) st.sinkage = add(VariableKind::sinkage, "sinkage", 2 * R0, 1e-9, kNoBound, z0);
    // With no resistance and no drawbar pull T is identically 0, so i0 is 0 (F(0) = 0): no column, and no
    // degenerate pair of F(i0) = 0 and the bound i0 >= 0 for the solvers.
    const bool thrust_needed = opt.motion_resistance != MotionResistance::none || base_.rover.drawbar_pull != 0;
    if (opt.traction == TractionModel::janosi && thrust_needed)
      st.slip = add(VariableKind::slip, "slip", 1.0, 0.0, 1.0, i0);
    const double Nref = std::max(N0, 1.0), tref = std::max(tau0, 1e-3);
    st.normal = add(VariableKind::normal_force, "normal_force", 10 * Nref, 0, kNoBound, N0);
    st.torque = add(VariableKind::motor_torque, "motor_torque", 10 * tref, 0, kNoBound, tau0);
  }
  normal_index_ = state_.front().normal;
  torque_index_ = state_.front().torque;
}

// The constraint rows, each scaled to O(1) at the start design.
void DesignProblem::add_rows(const StartDesign& s) {
  for (std::size_t k = 0; k < substrates_.size(); ++k)
    rows_.push_back({ConstraintKind::substrate, static_cast<int>(k), "substrate." + substrates_[k].name,
                     std::max(substrates_[k].cohesion, 100.0)});
  if (tier()) {
    // Per substrate (docs/model.md §9.6): eq 50-51 with the thrust T = R_c + DP/2 (§9.3), the Bekker balance,
    // F(i0) = T, then the limits. Force rows are scaled by the start's drive load.
    const ModelOptions& opt = base_.options;
    const double Wref = std::max(s.drive_load, 1.0), R0 = bearing_radius(s.geometry, opt.sinkage_reference);
    for (std::size_t k = 0; k < substrates_.size(); ++k) {
      const int sub = static_cast<int>(k);
      const std::string& name = substrates_[k].name;
      if (spec_.formulation == Formulation::simultaneous) {
        rows_.push_back({ConstraintKind::thrust_balance, sub, "eq51_thrust_balance." + name, Wref});
        rows_.push_back({ConstraintKind::torque_balance, sub, "eq50_torque_balance." + name, std::max(s.motor_torque, 1e-3)});
        if (opt.sinkage == SinkageModel::bekker)
          rows_.push_back({ConstraintKind::bekker_balance, sub, "bekker_balance." + name, Wref});
        if (state_[k].slip >= 0) rows_.push_back({ConstraintKind::janosi_balance, sub, "janosi_thrust." + name, Wref});
      }
      if (opt.bearing_check == BearingCheck::on) rows_.push_back({ConstraintKind::bearing, sub, "bearing." + name, 1.0});
      if (spec_.formulation == Formulation::simultaneous && state_[k].slip >= 0)
        rows_.push_back({ConstraintKind::max_slip, sub, "max_slip." + name, std::max(opt.max_slip, 1e-3)});
      if (opt.sinkage == SinkageModel::bekker) rows_.push_back({ConstraintKind::buried, sub, "buried." + name, 2 * R0});
      if (spec_.motor_torque_max)
        rows_.push_back({ConstraintKind::motor_torque_max, sub, "motor_torque_max." + name, *spec_.motor_torque_max});
      if (spec_.motor_power_max)
        rows_.push_back({ConstraintKind::motor_power_max, sub, "motor_power_max." + name, *spec_.motor_power_max});
      if (spec_.cost_of_transport_max)
        rows_.push_back({ConstraintKind::cost_of_transport_max, sub, "cost_of_transport_max." + name, *spec_.cost_of_transport_max});
    }
    if (spec_.flotation_reserve)
      rows_.push_back({ConstraintKind::flotation, -1, "flotation", *spec_.flotation_reserve * (payload_reference_ + 2 * s.drive_mass)});
    if (spec_.envelope_max) rows_.push_back({ConstraintKind::envelope_max, -1, "envelope_max", *spec_.envelope_max});
    if (spec_.drive_mass_max) rows_.push_back({ConstraintKind::drive_mass_max, -1, "drive_mass_max", *spec_.drive_mass_max});
    return;
  }
  if (spec_.formulation == Formulation::simultaneous) {
    rows_.push_back({ConstraintKind::thrust_balance, -1, "eq51_thrust_balance", std::max(s.drive_load, 1.0)});
    rows_.push_back({ConstraintKind::torque_balance, -1, "eq50_torque_balance", std::max(s.motor_torque, 1e-3)});
  }
  if (spec_.motor_torque_max) rows_.push_back({ConstraintKind::motor_torque_max, -1, "motor_torque_max", *spec_.motor_torque_max});
  if (spec_.motor_power_max) rows_.push_back({ConstraintKind::motor_power_max, -1, "motor_power_max", *spec_.motor_power_max});
  if (spec_.flotation_reserve)
    rows_.push_back({ConstraintKind::flotation, -1, "flotation", *spec_.flotation_reserve * (payload_reference_ + 2 * s.drive_mass)});
  if (spec_.envelope_max) rows_.push_back({ConstraintKind::envelope_max, -1, "envelope_max", *spec_.envelope_max});
  if (spec_.cost_of_transport_max)
    rows_.push_back({ConstraintKind::cost_of_transport_max, -1, "cost_of_transport_max", *spec_.cost_of_transport_max});
  if (spec_.drive_mass_max) rows_.push_back({ConstraintKind::drive_mass_max, -1, "drive_mass_max", *spec_.drive_mass_max});
}

// A feasible start helps every solver (MMA above all): at the start geometry, the largest payload that
// satisfies every inequality (N and tau from their closed forms), by bisection; the start takes half of it.
Eigen::VectorXd DesignProblem::feasible_start(const StartDesign& s) const {
  Eigen::VectorXd z0(columns_.size());
  for (std::size_t i = 0; i < columns_.size(); ++i) z0[static_cast<Eigen::Index>(i)] = columns_[i].start;
  auto feasible_at = [&](double m) {
    Eigen::VectorXd z = z0;
    z[payload_index_] = m / columns_[payload_index_].scale;
    if (tier()) {
      if (spec_.formulation == Formulation::simultaneous && !set_tier_state(z)) return std::pair{false, z};
    } else if (spec_.formulation == Formulation::simultaneous) {
      const double W = drive_load(rover_mass(m, s.drive_mass));
      const double N = steady_normal_force(W, s.geometry.pitch_angle, base_.contact.mu_drive);
      z[normal_index_] = N / columns_[normal_index_].scale;
      z[torque_index_] = steady_motor_torque(N, s.geometry.pitch_angle, s.geometry.effective_radius) / columns_[torque_index_].scale;
    }
    const Eigen::VectorXd g = constraints(z);
    for (int j = 0; j < g.size(); ++j)
      if (!rows_[j].equality() && !(g[j] <= 0)) return std::pair{false, z};
    return std::pair{true, z};
  };
  double lo = spec_.payload_lower, hi = spec_.payload_upper;
  if (!feasible_at(lo).first) return z0;
  if (feasible_at(hi).first) lo = hi;
  // Each step of the tier's bisection is a Bekker root search per substrate: a start to 1e-6 is plenty.
  const double tol = tier() ? 1e-6 : 1e-9;
  for (int it = 0; it < 60 && hi - lo > tol * hi; ++it) (feasible_at(0.5 * (lo + hi)).first ? lo : hi) = 0.5 * (lo + hi);
  return feasible_at(spec_.payload_lower + 0.5 * (lo - spec_.payload_lower)).second;
}

bool DesignProblem::set_tier_state(Eigen::VectorXd& z) const {
  const Vehicle v = vehicle_at(z);
  for (std::size_t k = 0; k < substrates_.size(); ++k) {
    CheckResult c;
    try {
      c = check_design(v, substrates_[k]);
    } catch (const DesignError&) {
      return false;
    }
    if (!c.tier || c.tier->status != TierStatus::ok) return false;
    const StateColumns& st = state_[k];
    auto set = [&](int i, double value) {
      if (i >= 0) z[i] = value / columns_[i].scale;
    };
    set(st.sinkage, c.tier->sinkage);
    set(st.slip, c.tier->slip);
    set(st.normal, c.steady.normal_force);
    set(st.torque, c.steady.motor_torque);
  }
  return true;
}

void DesignProblem::bounds(Eigen::VectorXd& lo, Eigen::VectorXd& hi) const {
  lo.resize(num_variables());
  hi.resize(num_variables());
  for (int i = 0; i < num_variables(); ++i) lo[i] = columns_[i].lower, hi[i] = columns_[i].upper;
}
void DesignProblem::constraint_bounds(Eigen::VectorXd& lo, Eigen::VectorXd& hi) const {
  lo.resize(num_constraints());
  hi.resize(num_constraints());
  for (int j = 0; j < num_constraints(); ++j) lo[j] = rows_[j].equality() ? 0.0 : -kNoBound, hi[j] = 0.0;
}

int DesignProblem::column(VariableKind kind) const {
  for (int i = 0; i < num_variables(); ++i)
    if (columns_[i].kind == kind) return i;
  return -1;
}
int DesignProblem::column(const std::string& name) const {
  for (int i = 0; i < num_variables(); ++i)
    if (columns_[i].name == name) return i;
  return -1;
}
int DesignProblem::row(ConstraintKind kind, int substrate) const {
  for (int j = 0; j < num_constraints(); ++j)
    if (rows_[j].kind == kind && rows_[j].substrate == substrate) return j;
  return -1;
}
int DesignProblem::row(const std::string& name) const {
  for (int j = 0; j < num_constraints(); ++j)
    if (rows_[j].name == name) return j;
  return -1;
}

// The drive shape at z: the file's, with the sinkage parameter, then the design variables.
template <class T>
ShapeT<T> DesignProblem::shape_at(const Eigen::Matrix<T, Eigen::Dynamic, 1>& z, const DesignParametersT<T>& p) const {
  const int size = derivative_size(z);
  const ShapeT<double> file = shape_of(base_.drive, base_.options);
  ShapeT<T> shape{constant_as<T>(file.ballast_diameter, size), constant_as<T>(file.blade_height, size),
                  constant_as<T>(file.pitch, size), constant_as<T>(file.length, size), p.sinkage};
  for (int i = 0; i < num_variables(); ++i)
    if (columns_[i].kind == VariableKind::geometry) shape_field(shape, columns_[i].field) = T(z[i] * columns_[i].scale);
  return shape;
}

// The tier's rows (docs/model.md §9.6): per substrate k, the drive sits at its own sinkage z_k (a variable
// with model.sinkage = bekker, else the shape's) with its own slip, thrust, N and tau; the element check,
// F_max and the bearing capacity all take the geometry at z_k (§9.1). First-order AutoDiff at most.
template <class T>
Eigen::Matrix<T, Eigen::Dynamic, 1> DesignProblem::evaluate_tier(const Eigen::Matrix<T, Eigen::Dynamic, 1>& z,
                                                                 const DesignParametersT<T>& p) const {
  const ModelOptions& opt = base_.options;
  const ShapeT<T> shape = shape_at(z, p);
  const GeometryT<T> g0 = compute_geometry(shape, opt);
  const T m_hd = drive_mass(g0, shape.length, base_.drive);  // no sinkage in it
  const T payload = z[payload_index_] * columns_[payload_index_].scale;
  const T mass = rover_mass(payload, m_hd);
  const T W = drive_load(mass);
  const T& mu1 = p.contact.mu_drive;
  const T& L = shape.length;
  struct State {
    GeometryT<T> g;
    T z, R, b, thrust, thrust_max, slip, N, tau;
  };
  std::vector<State> st(substrates_.size());
  for (std::size_t k = 0; k < substrates_.size(); ++k) {
    State& s = st[k];
    const SubstrateT<T>& soil = p.substrates[k];
    const StateColumns cols = spec_.formulation == Formulation::simultaneous ? state_[k] : StateColumns{};
    ShapeT<T> at = shape;
    if (cols.sinkage >= 0) at.sinkage = z[cols.sinkage] * columns_[cols.sinkage].scale;
    s.g = compute_geometry(at, opt);
    s.z = at.sinkage;
    s.R = bearing_radius(s.g, opt.sinkage_reference);
    s.b = 2.0 * contact_half_width(s.z, s.R);
    const T resistance = opt.motion_resistance == MotionResistance::compaction
                             ? T(compaction_resistance(s.z, s.b, p.tier_soils[k].bekker))  // §9.3
                             : T(0.0 * s.z);
    s.thrust = required_thrust(resistance, p.drawbar_pull);
    s.thrust_max = gross_thrust_max(s.g, L, W, soil.cohesion, soil.friction_angle);  // §9.4
    s.slip = cols.slip >= 0 ? T(z[cols.slip] * columns_[cols.slip].scale) : T(0.0 * s.z);
    if (spec_.formulation == Formulation::simultaneous) {
      s.N = z[cols.normal] * columns_[cols.normal].scale;
      s.tau = z[cols.torque] * columns_[cols.torque].scale;
    } else {  // eq 50-51 with the thrust (§9.3)
      s.N = normal_force_with_thrust(s.thrust, W, s.g.pitch_angle, mu1);
      s.tau = motor_torque_with_thrust(s.N, W, s.g.pitch_angle, s.g.effective_radius, mu1);
    }
  }
  Eigen::Matrix<T, Eigen::Dynamic, 1> out(1 + num_constraints());
  out[0] = -z[payload_index_];
  auto residual = [&](const ConstraintRow& r) -> T {
    const int k = r.substrate;
    switch (r.kind) {
      case ConstraintKind::substrate: {  // eq 53-66 at the sinkage z_k and the thrust's N
        const SubstrateT<T>& soil = p.substrates[k];
        const auto e = element_stresses(st[k].g, W, st[k].N, p.contact, soil.density);
        return safety_margin(e.tensor, soil, opt.failure_criterion, p.safety_factor);
      }
      case ConstraintKind::thrust_balance: return thrust_balance(W, st[k].N, st[k].g.pitch_angle, mu1) - st[k].thrust;
      case ConstraintKind::torque_balance:
        return torque_balance(st[k].tau, W, st[k].N, st[k].g.pitch_angle, st[k].g.effective_radius, mu1);
      case ConstraintKind::bekker_balance: {  // §9.1
        // The integral is defined for z <= 2R only: an iterate beyond (the buried row violated) sees W(2R).
        const T top = 2.0 * st[k].R;
        const T zz = value_of(st[k].z) < value_of(top) ? st[k].z : top;
        return W - bekker_load(zz, st[k].R, L, p.tier_soils[k].bekker);
      }
      case ConstraintKind::janosi_balance:
        // F(i0) - T = 0 (§9.4)
        return janosi_thrust(st[k].slip, st[k].thrust_max, p.tier_soils[k].shear_deformation_modulus, L) - st[k].thrust;
      case ConstraintKind::bearing: {  // §9.2: U_b <= 1/SF
        const SubstrateT<T>& soil = p.substrates[k];
        const auto q = bearing_capacity(W, st[k].b, L, st[k].z, soil.cohesion, soil.friction_angle, soil.density);
        return p.safety_factor * q.utilization - 1.0;
      }
      case ConstraintKind::max_slip: return st[k].slip - opt.max_slip;
      case ConstraintKind::buried: return st[k].z - 2.0 * st[k].R;
      case ConstraintKind::motor_torque_max: return st[k].tau - *spec_.motor_torque_max;
      case ConstraintKind::motor_power_max: {
        // v = (1 - i0) P omega / 2 pi (§9.4)
        const T omega = 2.0 * std::numbers::pi * spec_.target_speed / ((1.0 - st[k].slip) * st[k].g.pitch_length);
        return st[k].tau * omega - *spec_.motor_power_max;
      }
      case ConstraintKind::flotation: return *spec_.flotation_reserve * mass - displaced_water_mass(g0, L, spec_.water_density);
      case ConstraintKind::envelope_max:
        return outer_diameter(shape.ballast_diameter, shape.blade_height) - *spec_.envelope_max;
      case ConstraintKind::cost_of_transport_max:
        return cost_of_transport(st[k].tau, mass, st[k].g.pitch_length, st[k].slip) - *spec_.cost_of_transport_max;
      case ConstraintKind::drive_mass_max: return m_hd - *spec_.drive_mass_max;
    }
    throw std::logic_error("DesignProblem: a constraint row of no known kind");
  };
  for (int j = 0; j < num_constraints(); ++j) out[j + 1] = residual(rows_[j]) / rows_[j].scale;
  // A second objective (minimised): the drive mass, or the cost of transport of the one substrate.
  if (spec_.objective == DesignObjective::drive_mass) out[0] = m_hd / objective_reference_;
  if (spec_.objective == DesignObjective::cost_of_transport)
    out[0] = cost_of_transport(st[0].tau, mass, st[0].g.pitch_length, st[0].slip) / objective_reference_;
  return out;
}

template <class T>
Eigen::Matrix<T, Eigen::Dynamic, 1> DesignProblem::evaluate(const Eigen::Matrix<T, Eigen::Dynamic, 1>& z,
                                                            const DesignParametersT<T>& p) const {
  if constexpr (std::is_same_v<T, AutoDiff2>) {
    if (tier()) throw std::logic_error("DesignProblem: no exact Hessian with the terramechanics tier (L-BFGS)");
  } else {
    if (tier()) return evaluate_tier(z, p);
  }
  const ShapeT<T> shape = shape_at(z, p);
  const GeometryT<T> g = compute_geometry(shape, base_.options);
  const T m_hd = drive_mass(g, shape.length, base_.drive);
  const T payload = z[payload_index_] * columns_[payload_index_].scale;
  const T mass = rover_mass(payload, m_hd);
  const T W = drive_load(mass);
  const T& mu1 = p.contact.mu_drive;
  T N, tau;
  if (spec_.formulation == Formulation::simultaneous) {
    N = z[normal_index_] * columns_[normal_index_].scale;
    tau = z[torque_index_] * columns_[torque_index_].scale;
  } else {
    N = steady_normal_force(W, g.pitch_angle, mu1);                   // eq 51
    tau = steady_motor_torque(N, g.pitch_angle, g.effective_radius);  // eq 50, theta'' = 0
  }
  Eigen::Matrix<T, Eigen::Dynamic, 1> out(1 + num_constraints());
  out[0] = -z[payload_index_];  // maximise the payload
  auto residual = [&](const ConstraintRow& r) -> T {
    switch (r.kind) {
      case ConstraintKind::substrate: {  // eq 53-66: SF tau_max - tau_sub
        const SubstrateT<T>& soil = p.substrates[r.substrate];
        const auto e = element_stresses(g, W, N, p.contact, soil.density);
        return safety_margin(e.tensor, soil, base_.options.failure_criterion, p.safety_factor);
      }
      case ConstraintKind::thrust_balance: return thrust_balance(W, N, g.pitch_angle, mu1);
      case ConstraintKind::torque_balance: return torque_balance(tau, W, N, g.pitch_angle, g.effective_radius, mu1);
      case ConstraintKind::motor_torque_max: return tau - *spec_.motor_torque_max;
      case ConstraintKind::motor_power_max: {
        const T omega = 2.0 * std::numbers::pi * spec_.target_speed / g.pitch_length;  // v = P omega / 2 pi
        return tau * omega - *spec_.motor_power_max;
      }
      case ConstraintKind::flotation:  // hollow ballasts afloat: displaced water of both drives >= k m
        return *spec_.flotation_reserve * mass - displaced_water_mass(g, shape.length, spec_.water_density);
      case ConstraintKind::envelope_max:
        return outer_diameter(shape.ballast_diameter, shape.blade_height) - *spec_.envelope_max;
      case ConstraintKind::cost_of_transport_max:  // 2 tau omega / (m g v), no slip
        return cost_of_transport(tau, mass, g.pitch_length, T(0.0 * mass)) - *spec_.cost_of_transport_max;
      case ConstraintKind::drive_mass_max: return m_hd - *spec_.drive_mass_max;
      default: break;  // the tier's rows: evaluate_tier
    }
    throw std::logic_error("DesignProblem: a constraint row of no known kind");
  };
  for (int j = 0; j < num_constraints(); ++j) out[j + 1] = residual(rows_[j]) / rows_[j].scale;
  if (spec_.objective == DesignObjective::drive_mass) out[0] = m_hd / objective_reference_;
  if (spec_.objective == DesignObjective::cost_of_transport)
    out[0] = cost_of_transport(tau, mass, g.pitch_length, T(0.0 * mass)) / objective_reference_;
  return out;
}

double DesignProblem::objective(const Eigen::VectorXd& z) const {
  if (spec_.objective != DesignObjective::payload) return evaluate<double>(z, values_)[0];
  return -z[payload_index_];
}

Eigen::VectorXd DesignProblem::objective_gradient(const Eigen::VectorXd& z) const {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(z.size());
  if (spec_.objective != DesignObjective::payload) {  // a second objective: one forward AutoDiff pass
    const int n = num_variables();
    Eigen::Matrix<AutoDiff, Eigen::Dynamic, 1> za(n);
    for (int i = 0; i < n; ++i) za[i] = ad_variable(z[i], n, i);
    const auto d = evaluate<AutoDiff>(za, lifted_parameters<AutoDiff>([&](double v, int) { return ad_constant(v, n); }))[0].derivatives();
    if (d.size() == n) g = d;
    return g;
  }
  g[payload_index_] = -1;
  return g;
}

Eigen::VectorXd DesignProblem::constraints(const Eigen::VectorXd& z) const {
  return evaluate<double>(z, values_).tail(num_constraints());
}

// d(constraints) / d(variables), or / d(parameters): one forward AutoDiff pass seeded on either.
Eigen::MatrixXd DesignProblem::constraint_derivatives(const Eigen::VectorXd& z, bool wrt_parameters) const {
  const int n = wrt_parameters ? static_cast<int>(parameters_.size()) : num_variables();
  Eigen::Matrix<AutoDiff, Eigen::Dynamic, 1> za(z.size());
  for (int i = 0; i < z.size(); ++i) za[i] = wrt_parameters ? ad_constant(z[i], n) : ad_variable(z[i], n, i);
  const auto params = lifted_parameters<AutoDiff>(
      [&](double v, int k) { return wrt_parameters ? ad_variable(v, n, k) : ad_constant(v, n); });
  const auto out = evaluate<AutoDiff>(za, params);
  Eigen::MatrixXd J(num_constraints(), n);
  for (int j = 0; j < num_constraints(); ++j) {
    const auto& d = out[j + 1].derivatives();
    J.row(j) = d.size() == n ? Eigen::RowVectorXd(d.transpose()) : Eigen::RowVectorXd::Zero(n);
  }
  return J;
}

Eigen::MatrixXd DesignProblem::jacobian(const Eigen::VectorXd& z) const { return constraint_derivatives(z, false); }

Eigen::MatrixXd DesignProblem::lagrangian_hessian(const Eigen::VectorXd& z, double sigma, const Eigen::VectorXd& lambda) const {
  const int n = num_variables();
  Eigen::Matrix<AutoDiff2, Eigen::Dynamic, 1> za(n);
  for (int i = 0; i < n; ++i) za[i] = ad2_variable(z[i], n, i);
  const auto params = lifted_parameters<AutoDiff2>([&](double v, int) { return ad2_constant(v, n); });
  const auto out = evaluate<AutoDiff2>(za, params);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  if (spec_.objective != DesignObjective::payload) {  // the payload objective is linear; a second one is not
    const auto& d = out[0].derivatives();
    for (int a = 0; a < d.size() && a < n; ++a)
      if (d[a].derivatives().size() == n) H.row(a) += sigma * d[a].derivatives().transpose();
  }
  for (int j = 0; j < num_constraints(); ++j) {
    const auto& d = out[j + 1].derivatives();
    for (int a = 0; a < d.size() && a < n; ++a)
      if (d[a].derivatives().size() == n) H.row(a) += lambda[j] * d[a].derivatives().transpose();
  }
  return 0.5 * (H + H.transpose());
}

std::vector<std::pair<int, int>> DesignProblem::jacobian_structure() const {
  // Dense but for the known zeros: only eq 50 and the motor limits see tau, and the envelope sees the
  // geometry alone.
  // With the tier, a substrate's state columns are seen by that substrate's rows alone.
  auto sees = [](const ConstraintRow& r, const VariableColumn& c) {
    if (c.substrate >= 0 && r.substrate != c.substrate) return false;
    if (c.kind == VariableKind::motor_torque)
      return r.kind == ConstraintKind::torque_balance || r.kind == ConstraintKind::motor_torque_max ||
             r.kind == ConstraintKind::motor_power_max || r.kind == ConstraintKind::cost_of_transport_max;
    if (r.kind == ConstraintKind::envelope_max || r.kind == ConstraintKind::drive_mass_max) return c.kind == VariableKind::geometry;
    return true;
  };
  std::vector<std::pair<int, int>> s;
  for (int j = 0; j < num_constraints(); ++j)
    for (int i = 0; i < num_variables(); ++i)
      if (sees(rows_[j], columns_[i])) s.emplace_back(j, i);
  return s;
}

Eigen::MatrixXd DesignProblem::constraint_parameter_jacobian(const Eigen::VectorXd& z) const {
  return constraint_derivatives(z, true);
}

Vehicle DesignProblem::vehicle_at(const Eigen::VectorXd& z) const {
  Vehicle v = base_;
  for (int i = 0; i < num_variables(); ++i)
    if (columns_[i].kind == VariableKind::geometry) set_value(v, columns_[i].name, z[i] * columns_[i].scale);
  v.rover.payload = payload_at(z);
  // The Bekker sinkage of a one-substrate run is the design's sinkage (the model recomputes it anyway).
  if (tier() && substrates_.size() == 1 && !state_.empty() && state_[0].sinkage >= 0)
    v.drive.sinkage = z[state_[0].sinkage] * columns_[state_[0].sinkage].scale;
  const Geometry g = compute_geometry(v.drive, v.options);
  v.drive.pitch_length = g.pitch_length;  // keep both pitch keys consistent for output
  v.drive.pitch_angle = g.pitch_angle;
  return v;
}

double DesignProblem::payload_at(const Eigen::VectorXd& z) const { return z[payload_index_] * payload_scale(); }

DesignProblem::DriveState DesignProblem::state_at(const Eigen::VectorXd& z, int k) const {
  DriveState d;
  if (!tier()) {
    d.sinkage = vehicle_at(z).drive.sinkage;
    std::tie(d.normal_force, d.motor_torque) = forces_at(z);
    return d;
  }
  auto value = [&](int i) { return z[i] * columns_[i].scale; };
  if (spec_.formulation == Formulation::simultaneous) {
    const StateColumns& st = state_.at(k);
    d.sinkage = st.sinkage >= 0 ? value(st.sinkage) : vehicle_at(z).drive.sinkage;
    d.slip = st.slip >= 0 ? value(st.slip) : 0.0;
    d.normal_force = value(st.normal);
    d.motor_torque = value(st.torque);
    return d;
  }
  // Reduced: fixed sinkage and no slip (check_domain), so the model's check gives N and tau in closed form.
  const CheckResult c = check_design(vehicle_at(z), substrates_.at(k));
  d.sinkage = c.tier ? c.tier->sinkage : 0.0;
  d.normal_force = c.steady.normal_force;
  d.motor_torque = c.steady.motor_torque;
  return d;
}

std::pair<double, double> DesignProblem::forces_at(const Eigen::VectorXd& z) const {
  if (tier()) {
    DriveState most;
    for (int k = 0; k < static_cast<int>(substrates_.size()); ++k) {
      const DriveState d = state_at(z, k);
      if (k == 0 || d.motor_torque > most.motor_torque) most = d;
    }
    return {most.normal_force, most.motor_torque};
  }
  if (spec_.formulation == Formulation::simultaneous)
    return {z[normal_index_] * columns_[normal_index_].scale, z[torque_index_] * columns_[torque_index_].scale};
  const Vehicle v = vehicle_at(z);
  const Geometry g = compute_geometry(v.drive, v.options);
  const auto s = steady_state(rover_mass(v.rover.payload, drive_mass(g, v.drive.length, v.drive)), g.pitch_angle,
                              g.effective_radius, g.pitch_length, v.contact.mu_drive);
  return {s.normal_force, s.motor_torque};
}

template Eigen::Matrix<double, Eigen::Dynamic, 1> DesignProblem::evaluate<double>(
    const Eigen::Matrix<double, Eigen::Dynamic, 1>&, const DesignParametersT<double>&) const;

}  // namespace screwprop
