#include "screwprop/simulate/verification.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "screwprop/model/steady_state.hpp"

namespace screwprop {

Verification verify(const ReplayResult& r, Expectation expect, bool straight) {
  Verification v;
  const PlanarParameters& p = r.parameters;
  const double two_pi = 2 * std::numbers::pi;
  for (const auto& s : r.samples) {
    if (std::max(s.utilization[0], s.utilization[1]) > v.peak_utilization) {
      v.peak_utilization = std::max(s.utilization[0], s.utilization[1]);
      v.peak_time = s.t;
    }
    if (straight && !p.smooth_slip && s.regime[0] == Regime::stick && s.regime[1] == Regime::stick) {
      const double drift = std::abs(s.state[planar::x] - p.pitch_length * 0.5 * (s.state[planar::theta_l] + s.state[planar::theta_r]) / two_pi);
      v.max_drift = std::max(v.max_drift.value_or(0.0), drift);
    }
  }
  const ReplaySample& last = r.samples.back();
  v.final_slip = std::max(std::abs(last.slip[0]), std::abs(last.slip[1]));
  v.energy_residual = std::abs(last.motor_work - last.friction_work - last.blade_work - last.slip_work -
                               last.resistance_work - last.kinetic) /
                      std::max(std::abs(last.motor_work), 1e-300);
  // The steady state a straight run must end in: N and tau against their closed forms, and the forward speed
  // of the centre in the body frame (= x' on a straight run at beta = 0) against `speed_expected`.
  auto compare_steady = [&](double normal_force, double motor_torque) {
    v.normal_force = 0.5 * (last.normal[0] + last.normal[1]);
    v.normal_force_closed = normal_force;
    v.torque = 0.5 * (last.torque[0] + last.torque[1]);
    v.torque_closed = motor_torque;
    const double beta = last.state[planar::beta];
    v.speed = last.state[planar::x_rate] * std::cos(beta) + last.state[planar::y_rate] * std::sin(beta);
    v.speed_no_slip = p.pitch_length * 0.5 * (last.state[planar::theta_l_rate] + last.state[planar::theta_r_rate]) / two_pi;
    v.normal_force_error = std::abs(*v.normal_force - normal_force) / normal_force;
    v.torque_error = std::abs(*v.torque - motor_torque) / motor_torque;
  };
  auto speed_error = [&](double expected) { return std::abs(*v.speed - expected) / std::max(std::abs(expected), 1e-300); };
  if (straight && p.smooth_slip && r.smooth_steady) {
    // docs/model.md §9.4 and §9.6: i0, N and tau of the tier's check, speed (1 - i0) P omega / 2 pi.
    const SmoothSteadyState& ss = *r.smooth_steady;
    compare_steady(ss.normal_force, ss.motor_torque);
    v.speed_closed = (1 - ss.slip) * *v.speed_no_slip;
    v.slip = 0.5 * (last.slip[0] + last.slip[1]);
    v.slip_closed = ss.slip;
    v.speed_error = speed_error(*v.speed_closed);
    // relative to i0; absolute when i0 = 0 (no thrust needed)
    v.slip_error = std::abs(*v.slip - ss.slip) / (ss.slip > 0 ? ss.slip : 1.0);
  } else if (straight && !p.smooth_slip) {
    const SteadyState ss = steady_state(p.mass, p.pitch_angle, p.radius, p.pitch_length, p.mu_drive);
    compare_steady(ss.normal_force, ss.motor_torque);
    v.speed_error = speed_error(*v.speed_no_slip);
  }
  auto fail = [&](std::string why) {
    v.passed = false;
    v.reasons.push_back(std::move(why));
  };
  if (!r.warning.empty()) fail(r.warning);
  if (v.energy_residual > kVerificationTolerance)
    fail(fmt::format("energy balance residual {:.3g} exceeds {:.0e}", v.energy_residual, kVerificationTolerance));
  int slips = 0;
  for (const auto& e : r.events) slips += e.to != Regime::stick;
  if (p.smooth_slip) {
    // The smooth soil law has no stick/slip switches: `stick` asks that the substrate element holds (U < 1 in every
    // sample) and that the steady state of docs/model.md §9.4 is reached; `slip` that the element fails somewhere.
    if (expect == Expectation::stick) {
      if (v.peak_utilization >= 1)
        fail(fmt::format("expected the substrate to hold, but the element fails (U = {:.6g}) at t = {:.6g} s",
                         v.peak_utilization, v.peak_time));
      if (!straight) fail("a stick verification needs a straight-line run (the same command on both drives)");
      if (!r.smooth_steady) fail("the drive is immobile on this substrate (docs/model.md §9.4): no steady state to reach");
      for (auto [name, err] : {std::pair{"slip", v.slip_error}, {"blade force N", v.normal_force_error},
                               {"motor torque", v.torque_error}, {"speed", v.speed_error}})
        if (err && *err > kVerificationTolerance)
          fail(fmt::format("steady {} differs from docs/model.md §9.4 by {:.3g} (relative)", name, *err));
    }
    if (expect == Expectation::slip && v.peak_utilization < 1)
      fail("expected the substrate to fail (U >= 1), but the element held throughout");
    return v;
  }
  if (expect == Expectation::stick) {
    if (slips) fail(fmt::format("expected the substrate to hold, but a drive slipped at t = {:.6g} s", r.events.front().t));
    if (!straight) fail("a stick verification needs a straight-line run (the same command on both drives)");
    for (auto [name, err] : {std::pair{"blade force N", v.normal_force_error}, {"motor torque", v.torque_error},
                             {"speed", v.speed_error}})
      if (err && *err > kVerificationTolerance)
        fail(fmt::format("steady {} differs from docs/model.md §3 by {:.3g} (relative)", name, *err));
  }
  if (expect == Expectation::slip && !slips) fail("expected the substrate to fail (slip), but both drives held");
  return v;
}

nlohmann::json to_json(const Verification& v, const ReplayResult& r) {
  auto opt = [](const std::optional<double>& x) { return x ? nlohmann::json(*x) : nlohmann::json(nullptr); };
  nlohmann::json events = nlohmann::json::array();
  for (const auto& e : r.events)
    events.push_back({{"t_s", e.t}, {"drive", e.drive == 0 ? "left" : "right"}, {"from", std::string(regime_name(e.from))},
                      {"to", std::string(regime_name(e.to))}, {"reason", e.reason}});
  const ReplaySample& last = r.samples.back();
  nlohmann::json out = {{"passed", v.passed},
          {"reasons", v.reasons},
          {"steady",
           {{"normal_force_n", opt(v.normal_force)}, {"normal_force_spec_n", opt(v.normal_force_closed)},
            {"normal_force_rel_error", opt(v.normal_force_error)}, {"motor_torque_nm", opt(v.torque)},
            {"motor_torque_spec_nm", opt(v.torque_closed)}, {"motor_torque_rel_error", opt(v.torque_error)},
            {"speed_m_s", opt(v.speed)}, {"speed_no_slip_m_s", opt(v.speed_no_slip)}, {"speed_rel_error", opt(v.speed_error)}}},
          {"max_drift_while_sticking_m", opt(v.max_drift)},
          {"final_slip_ratio", v.final_slip},
          {"peak_utilization", v.peak_utilization},
          {"peak_utilization_time_s", v.peak_time},
          {"blade_capacity_n", r.parameters.blade_capacity},
          {"energy",
           {{"motor_work_j", last.motor_work}, {"friction_j", last.friction_work}, {"blade_slip_j", last.blade_work},
            {"kinetic_j", last.kinetic}, {"residual_rel", v.energy_residual}}},
          {"events", events},
          {"integrator", {{"steps", r.steps}, {"rhs_evaluations", r.rhs_evaluations}}}};
  if (r.parameters.smooth_slip) {  // model.traction = janosi (docs/replay.md "Smooth slip"); absent otherwise
    const PlanarParameters& p = r.parameters;
    out["traction"] = "janosi";
    out["steady"]["slip"] = opt(v.slip);
    out["steady"]["slip_spec"] = opt(v.slip_closed);
    out["steady"]["slip_rel_error"] = opt(v.slip_error);
    out["steady"]["speed_spec_m_s"] = opt(v.speed_closed);
    out["soil"] = {{"sinkage_m", p.sinkage}, {"gross_thrust_max_n", p.thrust_max}, {"shear_deformation_modulus_m", p.shear_modulus},
                   {"compaction_resistance_n", p.resistance}, {"drawbar_pull_n", p.drawbar_pull},
                   {"required_thrust_n", r.smooth_steady ? nlohmann::json(r.smooth_steady->thrust) : nlohmann::json(nullptr)}};
    out["energy"]["soil_slip_j"] = last.slip_work;
    out["energy"]["resistance_j"] = last.resistance_work;
  }
  return out;
}

MotionReport motion_report(const ReplayResult& r, const std::array<MotorCommand, 2>& motors) {
  MotionReport m;
  const bool speed_mode = motors[0].mode == MotorCommand::Mode::speed && motors[0] == motors[1];
  if (speed_mode) {
    m.commanded_speed = motors[0].target_speed;
    if (motors[0].torque_limit > 0) m.torque_limit = motors[0].torque_limit;
  }
  auto forward = [](const ReplaySample& s) {
    const double beta = s.state[planar::beta];
    return s.state[planar::x_rate] * std::cos(beta) + s.state[planar::y_rate] * std::sin(beta);
  };
  int limited = 0;
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    const ReplaySample& s = r.samples[k];
    if (k) m.distance += std::hypot(s.state[planar::x] - r.samples[k - 1].state[planar::x],
                                    s.state[planar::y] - r.samples[k - 1].state[planar::y]);
    if (m.commanded_speed && !m.time_to_speed && forward(s) >= 0.99 * *m.commanded_speed) m.time_to_speed = s.t;
    if (m.torque_limit && std::max(std::abs(s.torque[0]), std::abs(s.torque[1])) >= *m.torque_limit * (1 - 1e-9)) ++limited;
  }
  const ReplaySample& last = r.samples.back();
  m.final_speed = forward(last);
  m.final_x = last.state[planar::x];
  m.final_y = last.state[planar::y];
  m.final_slip = std::max(std::abs(last.slip[0]), std::abs(last.slip[1]));
  m.torque_limited_fraction = r.samples.empty() ? 0.0 : static_cast<double>(limited) / static_cast<double>(r.samples.size());
  if (m.commanded_speed) m.reached = m.time_to_speed && std::abs(m.final_speed - *m.commanded_speed) <= 0.01 * *m.commanded_speed;
  return m;
}

nlohmann::json to_json(const MotionReport& m) {
  auto opt = [](const std::optional<double>& x) { return x ? nlohmann::json(*x) : nlohmann::json(nullptr); };
  return {{"commanded_speed_m_s", opt(m.commanded_speed)}, {"final_speed_m_s", m.final_speed},
          {"time_to_speed_s", opt(m.time_to_speed)},        {"reached", m.reached},
          {"torque_limit_nm", opt(m.torque_limit)},         {"torque_limited_fraction", m.torque_limited_fraction},
          {"distance_m", m.distance},                       {"final_slip_ratio", m.final_slip},
          {"final_x_m", m.final_x},                         {"final_y_m", m.final_y}};
}

std::string replay_csv(const ReplayResult& r) {
  std::string out =
      "t_s,x_m,y_m,beta_rad,theta_l_rad,theta_r_rad,xd_m_s,yd_m_s,betad_rad_s,thetad_l_rad_s,thetad_r_rad_s,"
      "N_L_n,N_R_n,U_L,U_R,tau_L_nm,tau_R_nm,slip_L,slip_R,regime_L,regime_R,motor_work_j,friction_j,blade_slip_j,"
      "kinetic_j";
  const bool smooth = r.parameters.smooth_slip;
  out += smooth ? ",soil_slip_j,resistance_j\n" : "\n";
  for (const auto& s : r.samples) {
    out += fmt::format("{:.10g}", s.t);
    for (int k = 0; k < 10; ++k) out += fmt::format(",{:.12g}", s.state[k]);
    out += fmt::format(",{:.12g},{:.12g},{:.10g},{:.10g},{:.10g},{:.10g},{:.8g},{:.8g},{},{},{:.12g},{:.12g},{:.12g},{:.12g}\n",
                       s.normal[0], s.normal[1], s.utilization[0], s.utilization[1], s.torque[0], s.torque[1], s.slip[0],
                       s.slip[1], regime_name(s.regime[0]), regime_name(s.regime[1]), s.motor_work, s.friction_work,
                       s.blade_work, s.kinetic);
    if (smooth) {
      out.back() = ',';  // the row goes on: the smooth soil law's energies
      out += fmt::format("{:.12g},{:.12g}\n", s.slip_work, s.resistance_work);
    }
  }
  return out;
}

}  // namespace screwprop
