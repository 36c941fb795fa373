#include "screwprop/report/json.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "screwprop/config/design_json.hpp"
#include "screwprop/version.hpp"
#include "screwprop/model/units.hpp"

namespace screwprop {

namespace {
// JSON has no infinity: an unbounded payload is null, with its status saying why.
nlohmann::json finite_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }
}  // namespace

namespace {
// The terramechanics tier's values of a check (docs/model.md §9).
void add_tier_json(nlohmann::json& j, const TierState& t) {
  j["sinkage_m"] = t.sinkage;
  j["bearing_radius_m"] = t.bearing_radius;
  j["contact_width_m"] = t.contact_width;
  j["bearing_capacity_pa"] = t.bearing.ultimate;
  j["contact_pressure_pa"] = t.bearing.pressure;
  j["bearing_utilization"] = finite_or_null(t.bearing.utilization);
  j["compaction_resistance_n"] = t.compaction_resistance;
  j["required_thrust_n"] = t.required_thrust;
  j["gross_thrust_max_n"] = t.gross_thrust_max;
  j["slip"] = t.slip;
  j["speed_per_rev_m"] = t.speed_per_rev;
}
}  // namespace

nlohmann::json to_json(const CheckResult& r) {
  if (r.tier && r.tier->status != TierStatus::ok)
    return {{"status", std::string(status_name(r.tier->status))}, {"reason", r.tier->reason}};
  const auto& g = r.geometry;
  const auto& s = r.steady;
  nlohmann::json tensor = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) tensor.push_back({r.element.tensor(i, 0), r.element.tensor(i, 1), r.element.tensor(i, 2)});
  nlohmann::json j{
      {"pitch_length_m", g.pitch_length},
      {"pitch_angle_deg", g.pitch_angle * kDegreesPerRadian},
      {"effective_radius_m", g.effective_radius},
      {"surface_depth_m", g.surface_depth},
      {"elements_per_drive", g.elements},
      {"area_blade_m2", g.area_blade},
      {"area_ballast_m2", g.area_ballast},
      {"area_wall_m2", g.area_wall},
      {"element_volume_m3", g.volume},
      {"element_mass_kg", r.element.element_mass},
      {"drive_mass_kg", r.drive_mass},
      {"rover_mass_kg", s.rover_mass},
      {"drive_load_n", s.drive_load},
      {"normal_force_n", s.normal_force},
      {"friction_ballast_n", s.friction_ballast},
      {"friction_blade_n", s.friction_blade},
      {"wall_force_n", r.element.wall_force},
      {"motor_torque_nm", s.motor_torque},
      {"cost_of_transport", s.cost_of_transport},
      {"stress_tensor_pa", tensor},
      {"principal_stresses_pa", {r.principal.values[0], r.principal.values[1], r.principal.values[2]}},
      {"tau_max_pa", r.tau_max},
      {"sigma_at_max_shear_pa", r.sigma_at_max_shear},
      {"strength_pa", r.strength},
      {"utilization", finite_or_null(r.utilization)},
      {"fails", r.fails},
  };
  if (r.tier) {
    j["status"] = "ok";
    add_tier_json(j, *r.tier);
    j["limits_hold"] = r.limits_hold();
  }
  return j;
}

nlohmann::json to_json(const DesignResult& r, const std::string& label) {
  const Drive& d = r.design.drive;
  nlohmann::json j{
      {"substrate", label},
      {"status", std::string(status_name(r.solve.status))},
      {"message", r.solve.message},
      {"solver", std::string(solver_info(r.solver).name)},
      {"formulation", r.formulation == Formulation::simultaneous ? "simultaneous" : "reduced"},
      {"iterations", r.solve.iterations},
      {"evaluations", r.solve.evaluations},
      {"seconds", r.solve.seconds},
      {"start_index", r.solve.start_index},
      {"max_violation", r.solve.max_violation},
      // An optimum's payload only: a run that did not converge has none to report.
      {"max_payload_kg", r.solve.status == SolveStatus::converged ? nlohmann::json(r.max_payload) : nlohmann::json(nullptr)},
      {"design", design_to_json(d, r.drive_mass)},
      {"normal_force_n", r.normal_force},
      {"motor_torque_nm", r.motor_torque},
  };
  j["substrates"] = nlohmann::json::array();
  j["utilization"] = nlohmann::json::object();
  j["payload_check_kg"] = nlohmann::json::object();
  for (std::size_t k = 0; k < r.substrates.size(); ++k) {
    const auto& name = r.substrates[k].name;
    j["substrates"].push_back(name);
    j["utilization"][name] = r.utilization[k];
    const auto& pc = r.payload_check[k];
    j["payload_check_kg"][name] = pc.status == PayloadStatus::ok ? nlohmann::json(pc.max_payload) : nlohmann::json(nullptr);
  }
  j["verification"] = nlohmann::json::array();
  for (const auto& v : r.verification)
    j["verification"].push_back({{"name", v.name}, {"value", finite_or_null(v.value)}, {"lower", finite_or_null(v.lower)},
                                 {"upper", finite_or_null(v.upper)}, {"unit", v.unit}, {"holds", v.holds}});
  if (r.solve.status == SolveStatus::infeasible) j["conflicting_limits"] = r.conflicting_limits;
  if (!r.reliability.empty()) {  // a reliability-based design (docs/optimize.md "Reliability-based design")
    j["reliability"] = nlohmann::json::object();
    for (const auto& x : r.reliability)
      j["reliability"][x.substrate] = {{"target", x.target},
                                       {"samples", x.samples},
                                       {"sampling", x.sampling},
                                       {"quantile_utilization", finite_or_null(x.quantile_utilization)},
                                       {"sample_reliability", x.sample_reliability},
                                       {"sample_standard_error", x.sample_standard_error},
                                       {"fresh_samples", x.fresh_samples},
                                       {"fresh_seed", x.fresh_seed},
                                       {"fresh_reliability", x.fresh_reliability},
                                       {"fresh_standard_error", x.fresh_standard_error},
                                       {"active", x.active},
                                       {"within_sampling_error", x.within_sampling_error},
                                       {"nominal_utilization", finite_or_null(x.nominal_utilization)}};
  }
  j["active_constraints"] = nlohmann::json::array();
  for (const auto& a : r.active) {
    const char* kind = a.kind == ActiveConstraint::Kind::equality ? "equality"
                       : a.kind == ActiveConstraint::Kind::bound  ? "bound"
                                                                   : "inequality";
    j["active_constraints"].push_back({{"name", a.name}, {"multiplier", a.multiplier}, {"kind", kind}});
  }
  j["sensitivities"] = nlohmann::json::array();
  for (const auto& s : r.sensitivities)
    j["sensitivities"].push_back({{"parameter", s.parameter}, {"unit", s.unit}, {"value", s.value},
                                  {"derivative_kg_per_unit", s.derivative}, {"elasticity", s.elasticity}});
  return j;
}

void put_optimize_setup(nlohmann::json& out, const OptimizeSpec& spec, bool all_terrain) {
  out["all_terrain"] = all_terrain;
  out["safety_factor"] = spec.safety_factor;
  // The bounds after any --set: what a plot of the design plane needs without reading the problem file again.
  out["variables"] = nlohmann::json::array();
  for (const auto& v : spec.variables) out["variables"].push_back({{"key", v.key}, {"lower", v.lower}, {"upper", v.upper}});
}

namespace {
// The first payload window of a rover that fails empty (docs/model.md §9.5): null ends where the scan found none.
void add_window_json(nlohmann::json& j, const PayloadWindow& w) {
  const auto or_null = [&](double x) { return w.found ? nlohmann::json(x) : nlohmann::json(nullptr); };
  j["window_min_payload_kg"] = or_null(w.lower);
  j["window_max_payload_kg"] = or_null(w.upper);
  j["window_open_above"] = w.found ? nlohmann::json(w.open_above) : nlohmann::json(nullptr);
  j["limit_below"] = w.found ? nlohmann::json(std::string(limit_name(w.limit_below))) : nlohmann::json(nullptr);
  j["limit_above"] = w.found && !w.open_above ? nlohmann::json(std::string(limit_name(w.limit_above))) : nlohmann::json(nullptr);
  j["more_windows"] = w.more_windows;
  j["window_scan_top_kg"] = w.scan_top;
  j["window_scan_resolution_kg"] = w.resolution;
}
}  // namespace

nlohmann::json to_json(const PayloadResult& r) {
  nlohmann::json j{{"status", std::string(status_name(r.status))},
                   {"max_payload_kg", r.status == PayloadStatus::ok ? nlohmann::json(r.max_payload) : nlohmann::json(nullptr)},
                   {"utilization_at_max", r.status == PayloadStatus::ok ? nlohmann::json(r.utilization_at_max) : nlohmann::json(nullptr)},
                   {"evaluations", r.evaluations}};
  if (r.window) add_window_json(j, *r.window);
  if (!r.tier) {
    if (!r.reason.empty()) j["reason"] = r.reason;
    return j;
  }
  j["limit"] = r.status == PayloadStatus::unbounded ? nlohmann::json(nullptr) : nlohmann::json(std::string(limit_name(r.limit)));
  if (!r.reason.empty()) j["reason"] = r.reason;
  if (r.at_max) {
    const CheckResult& c = *r.at_max;
    const TierState& t = *c.tier;
    j["limits"] = {{"element", finite_or_null(c.utilization)},
                   {"bearing", c.tier_limits.bearing ? finite_or_null(t.bearing.utilization) : nlohmann::json(nullptr)},
                   {"slip", c.tier_limits.slip ? nlohmann::json(t.slip) : nlohmann::json(nullptr)}};
    add_tier_json(j, t);
    j["normal_force_n"] = c.steady.normal_force;
    j["motor_torque_nm"] = c.steady.motor_torque;
    j["cost_of_transport"] = c.steady.cost_of_transport;
  }
  return j;
}

namespace {
nlohmann::json traction_point_json(const TractionPoint& p) {
  return {{"slip", p.slip},
          {"drawbar_pull_n", p.drawbar_pull},
          {"gross_thrust_per_drive_n", p.gross_thrust},
          {"normal_force_per_drive_n", p.normal_force},
          {"motor_torque_per_drive_nm", p.motor_torque},
          {"tractive_efficiency", p.tractive_efficiency}};
}

}  // namespace

nlohmann::json to_json(const TractionCurve& c, const std::string& substrate, const std::string& csv) {
  nlohmann::json j{{"substrate", substrate}, {"status", std::string(status_name(c.status))}};
  if (c.status != TierStatus::ok) {
    j["reason"] = c.reason;
    return j;
  }
  const TractionInputs& in = c.inputs;
  j["sinkage_m"] = c.sinkage;
  j["drive_load_n"] = in.drive_load;
  j["total_weight_n"] = c.total_weight;
  j["compaction_resistance_per_drive_n"] = in.compaction_resistance;
  j["gross_thrust_max_per_drive_n"] = in.gross_thrust_max;
  j["shear_deformation_modulus_m"] = in.shear_deformation_modulus;
  j["pitch_length_m"] = in.pitch_length;
  j["drawbar_pull_n"] = c.drawbar_pull;
  j["max_slip"] = c.max_slip;
  j["limits_hold"] = c.limits_hold;
  j["operating_point"] = traction_point_json(c.operating);
  j["reference_slip"] = kReferenceSlip;
  j["at_reference_slip"] = traction_point_json(c.at_reference_slip);
  j["drawbar_pull_per_weight_at_reference_slip"] = c.drawbar_pull_per_weight_at_reference;
  j["self_propelled_slip"] = finite_or_null(c.self_propelled_slip);
  j["peak_efficiency"] = traction_point_json(c.peak_efficiency);
  if (!csv.empty()) j["csv"] = csv;
  nlohmann::json curve{{"slip", nlohmann::json::array()},
                       {"drawbar_pull_n", nlohmann::json::array()},
                       {"gross_thrust_per_drive_n", nlohmann::json::array()},
                       {"motor_torque_per_drive_nm", nlohmann::json::array()},
                       {"tractive_efficiency", nlohmann::json::array()}};
  for (const auto& p : c.points) {
    curve["slip"].push_back(p.slip);
    curve["drawbar_pull_n"].push_back(p.drawbar_pull);
    curve["gross_thrust_per_drive_n"].push_back(p.gross_thrust);
    curve["motor_torque_per_drive_nm"].push_back(p.motor_torque);
    curve["tractive_efficiency"].push_back(p.tractive_efficiency);
  }
  j["curve"] = curve;
  return j;
}

nlohmann::json replay_json(const ReplayFile& rf, const std::vector<std::string>& overrides, const ReplayResult& r,
                           const Verification& v) {
  nlohmann::json out{{"command", "replay"},
                     {"replay", rf.path},
                     {"overrides", overrides},
                     {"name", rf.name},
                     {"description", rf.description},
                     {"problem", rf.problem.path},
                     {"substrate", rf.input.substrate.name},
                     {"screwprop_version", kVersion},
                     {"git_revision", kGitRevision},
                     {"payload_kg", rf.input.vehicle.rover.payload},
                     {"payload_source", rf.payload_source},
                     {"max_payload_kg", std::isfinite(rf.reference_payload) ? nlohmann::json(rf.reference_payload) : nlohmann::json(nullptr)},
                     {"expect", rf.expect == Expectation::stick ? "stick" : rf.expect == Expectation::slip ? "slip" : "any"},
                     {"duration_s", rf.input.settings.duration}};
  out["verification"] = to_json(v, r);
  // Whether the design did what it was told, beside whether the model verified (docs/replay.md).
  out["motion"] = to_json(motion_report(r, rf.input.motors));
  return out;
}

nlohmann::json options_json(const ModelOptions& o) {
  nlohmann::json j{{"pitch_mode", std::string(option_name(o.pitch_mode))},
                   {"sinkage_reference", std::string(option_name(o.sinkage_reference))},
                   {"load_sharing", std::string(option_name(o.load_sharing))},
                   {"failure_criterion", std::string(option_name(o.failure_criterion))}};
  if (!o.tier_options_on()) return j;  // the paper's model: its outputs stay as they were
  j["sinkage"] = std::string(option_name(o.sinkage));
  j["bearing_check"] = std::string(option_name(o.bearing_check));
  j["motion_resistance"] = std::string(option_name(o.motion_resistance));
  j["traction"] = std::string(option_name(o.traction));
  j["max_slip"] = o.max_slip;
  return j;
}

nlohmann::json envelope(const std::string& command, const Problem& p, const Vehicle& v, const std::vector<std::string>& overrides) {
  return {{"command", command},
          {"problem", p.path},
          {"overrides", overrides},
          {"name", p.name},
          {"screwprop_version", kVersion},
          {"git_revision", kGitRevision},
          {"options", options_json(v.options)},
          {"results", nlohmann::json::array()}};
}

}  // namespace screwprop
