#include "screwprop/simulate/motor_command.hpp"

#include <algorithm>
#include <numbers>

namespace screwprop {

MotorOutput motor_torque(const MotorCommand& c, double t, double omega, double integrator, double pitch_length,
                         double speed_offset) {
  switch (c.mode) {
    case MotorCommand::Mode::constant:
      return {c.torque, 0};
    case MotorCommand::Mode::table: {
      if (c.table.empty()) return {0, 0};
      if (t <= c.table.front().first) return {c.table.front().second, 0};
      for (std::size_t k = 1; k < c.table.size(); ++k) {
        const auto [t1, q1] = c.table[k];
        if (t <= t1) {
          const auto [t0, q0] = c.table[k - 1];
          return {q0 + (q1 - q0) * (t - t0) / (t1 - t0), 0};
        }
      }
      return {c.table.back().second, 0};
    }
    case MotorCommand::Mode::speed: {
      const double ramp = c.ramp_time > 0 ? std::min(1.0, t / c.ramp_time) : 1.0;
      const double omega_target = ramp * 2 * std::numbers::pi * (c.target_speed + speed_offset) / pitch_length;
      const double e = omega_target - omega;
      double limit = c.torque_limit;
      if (c.stall_torque && c.no_load_speed)  // DC motor: tau <= tau_stall (1 - omega / omega_0)
        limit = std::min(limit, std::max(0.0, *c.stall_torque * (1 - omega / *c.no_load_speed)));
      const double raw = c.feedforward + c.kp * e + c.ki * integrator;
      const double torque = std::clamp(raw, 0.0, limit);
      // Conditional integration (anti-windup): hold the integrator while saturated in the direction of e.
      const bool saturated = (raw > limit && e > 0) || (raw < 0 && e < 0);
      return {torque, saturated ? 0.0 : e};
    }
  }
  return {0, 0};
}

std::vector<double> command_breakpoints(const MotorCommand& c) {
  std::vector<double> out;
  if (c.mode == MotorCommand::Mode::table)
    for (const auto& row : c.table) out.push_back(row.first);
  if (c.mode == MotorCommand::Mode::speed && c.ramp_time > 0) out.push_back(c.ramp_time);
  return out;
}

}  // namespace screwprop
