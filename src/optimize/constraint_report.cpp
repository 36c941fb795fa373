#include "screwprop/optimize/constraint_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "screwprop/model/check.hpp"
#include "screwprop/model/geometry.hpp"
#include "screwprop/model/steady_state.hpp"
#include "screwprop/optimize/design_optimizer.hpp"

namespace screwprop {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The tier's Bekker sinkage and Janosi-Hanamoto slip are decision variables of the simultaneous formulation
// only; every other run reads its rows in the reduced one, where N and tau are eq 50-51's closed forms, so that
// no state needs setting.
OptimizeSpec report_spec(const Vehicle& base, OptimizeSpec spec) {
  const ModelOptions& o = base.options;
  const bool states = tier_on(base) && (o.sinkage == SinkageModel::bekker || o.traction == TractionModel::janosi);
  spec.formulation = states ? Formulation::simultaneous : Formulation::reduced;
  return spec;
}

const char* unit_of(ConstraintKind kind) {
  switch (kind) {
    case ConstraintKind::motor_torque_max: return "N m";
    case ConstraintKind::motor_power_max: return "W";
    case ConstraintKind::flotation:
    case ConstraintKind::drive_mass_max: return "kg";
    case ConstraintKind::envelope_max:
    case ConstraintKind::buried: return "m";
    default: return "-";
  }
}
}  // namespace

ConstraintReport::ConstraintReport(const Vehicle& base, std::vector<Substrate> substrates, OptimizeSpec spec)
    : problem_(base, std::move(substrates), report_spec(base, std::move(spec))) {
  for (int j = 0; j < problem_.num_constraints(); ++j)
    if (!problem_.rows()[j].equality()) rows_.push_back(problem_.rows()[j]), row_index_.push_back(j);
}

Eigen::VectorXd ConstraintReport::point(const DesignValues& design, double payload) const {
  Eigen::VectorXd z = problem_.start();
  for (const auto& [key, value] : design) {
    const int i = problem_.column(key);
    if (i < 0 || problem_.columns()[i].kind != VariableKind::geometry)
      throw DesignError(key, "is not a variable of optimize.variables");
    z[i] = value / problem_.columns()[i].scale;
  }
  z[problem_.payload_index()] = payload / problem_.payload_scale();
  return z;
}

// Sets the tier's state columns to the model's state at z (as the optimiser's feasible start does); false for
// a substrate where the model has none.
std::vector<bool> ConstraintReport::fill_state(Eigen::VectorXd& z) const {
  const auto& subs = problem_.substrates();
  std::vector<bool> ok(subs.size(), true);
  if (problem_.spec().formulation != Formulation::simultaneous) return ok;
  const Vehicle v = problem_.vehicle_at(z);
  for (std::size_t k = 0; k < subs.size(); ++k) {
    CheckResult c;
    try {
      c = check_design(v, subs[k]);
    } catch (const DesignError&) {
      ok[k] = false;
      continue;
    }
    if (!c.tier || c.tier->status != TierStatus::ok) {
      ok[k] = false;
      continue;
    }
    auto set = [&](const std::string& what, double value) {
      const int i = problem_.column(what + "." + subs[k].name);
      if (i >= 0) z[i] = value / problem_.columns()[i].scale;
    };
    set("sinkage", c.tier->sinkage);
    set("slip", c.tier->slip);
    set("normal_force", c.steady.normal_force);
    set("motor_torque", c.steady.motor_torque);
  }
  return ok;
}

Eigen::VectorXd ConstraintReport::residuals(Eigen::VectorXd& z) const {
  Eigen::VectorXd out = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(rows_.size()), kNaN);
  try {
    const std::vector<bool> ok = fill_state(z);
    const Eigen::VectorXd g = problem_.constraints(z);
    for (std::size_t r = 0; r < rows_.size(); ++r)
      if (rows_[r].substrate < 0 || ok[rows_[r].substrate]) out[static_cast<Eigen::Index>(r)] = g[row_index_[r]];
  } catch (const DesignError&) {
  }
  return out;
}

std::vector<ConstraintValue> ConstraintReport::at(const DesignValues& design, double payload) const {
  Eigen::VectorXd z = point(design, payload);
  const Eigen::VectorXd g = residuals(z);  // fills the tier's state into z
  const OptimizeSpec& spec = problem_.spec();
  const double SF = spec.safety_factor;
  // The soil's strength at each element: the substrate row with SF = 0 is -tau_sub (SF tau_max - tau_sub).
  DesignParametersT<double> strength = problem_.parameter_values();
  strength.safety_factor = 0;
  Eigen::VectorXd g0;
  try {
    g0 = problem_.evaluate<double>(z, strength).tail(problem_.num_constraints());
  } catch (const DesignError&) {
    g0 = Eigen::VectorXd::Constant(problem_.num_constraints(), kNaN);
  }
  const Vehicle v = problem_.vehicle_at(z);
  const Geometry geo = compute_geometry(v.drive, v.options);
  const double mass = rover_mass(v.rover.payload, drive_mass(geo, v.drive.length, v.drive));

  std::vector<ConstraintValue> out;
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    const ConstraintRow& row = rows_[r];
    const double res = g[static_cast<Eigen::Index>(r)] * row.scale;
    double value = kNaN, limit = kNaN;
    auto fixed_limit = [&](double l) { value = res + l, limit = l; };
    switch (row.kind) {
      case ConstraintKind::substrate: {  // SF tau_max - tau_sub <= 0 is U = tau_max / tau_sub <= 1/SF
        const double tau_sub = -g0[row_index_[r]] * row.scale;
        value = (1 + res / tau_sub) / SF, limit = 1 / SF;
        break;
      }
      case ConstraintKind::bearing: value = (res + 1) / SF, limit = 1 / SF; break;  // SF U_b - 1 <= 0
      case ConstraintKind::motor_torque_max: fixed_limit(*spec.motor_torque_max); break;
      case ConstraintKind::motor_power_max: fixed_limit(*spec.motor_power_max); break;
      case ConstraintKind::envelope_max: fixed_limit(*spec.envelope_max); break;
      case ConstraintKind::max_slip: fixed_limit(v.options.max_slip); break;
      case ConstraintKind::cost_of_transport_max: fixed_limit(*spec.cost_of_transport_max); break;
      case ConstraintKind::drive_mass_max: fixed_limit(*spec.drive_mass_max); break;
      case ConstraintKind::reliability:  // q <= 0, q the smoothed target-quantile of ln(SF U): as U <= 1/SF
        value = std::exp(res) / SF, limit = 1 / SF;
        break;
      case ConstraintKind::flotation:  // k m - displaced water <= 0
        value = *spec.flotation_reserve * mass, limit = value - res;
        break;
      case ConstraintKind::buried:  // z - 2R <= 0
        value = std::isfinite(res) ? problem_.state_at(z, row.substrate).sinkage : kNaN, limit = value - res;
        break;
      default: break;  // the balances are equalities: not reported
    }
    const bool holds = value <= limit + kVerifyTolerance * std::max(std::abs(value), std::abs(limit));
    out.push_back({row.name, row.kind, row.substrate, value, limit, unit_of(row.kind), res, holds});
  }
  return out;
}

ConstraintReport::PayloadLimit ConstraintReport::max_payload(const DesignValues& design) const {
  const OptimizeSpec& spec = problem_.spec();
  // The row most violated at payload m (a NaN row first), or -1 when every row holds.
  auto worst = [&](double m) {
    Eigen::VectorXd z = point(design, m);
    const Eigen::VectorXd g = residuals(z);
    int w = -1;
    for (int r = 0; r < g.size(); ++r) {
      if (std::isnan(g[r])) return r;
      if (g[r] > 0 && (w < 0 || g[r] > g[w])) w = r;
    }
    return w;
  };
  const double lo = spec.payload_lower, hi = spec.payload_upper;
  if (const int w = worst(lo); w >= 0) return {kNaN, w};
  if (worst(hi) < 0) return {hi, -1};
  constexpr int kScan = 48;
  double a = lo, b = hi;
  for (int s = 1; s <= kScan; ++s) {
    const double m = lo + (hi - lo) * s / kScan;
    if (worst(m) >= 0) {
      b = m;
      break;
    }
    a = m;
  }
  for (int it = 0; it < 200 && b - a > 1e-9 * (hi - lo); ++it) {  // 48 + 30 halvings reach it; the cap is a guard
    const double m = 0.5 * (a + b);
    (worst(m) >= 0 ? b : a) = m;
  }
  return {a, worst(b)};
}

}  // namespace screwprop
