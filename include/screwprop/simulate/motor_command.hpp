#pragma once
// Motor torque commands for the transient replay (docs/replay.md): constant, a time table, or a PI speed
// controller with a torque limit and, optionally, a DC motor's torque-speed line.
#include <optional>
#include <utility>
#include <vector>

namespace screwprop {

struct MotorCommand {
  enum class Mode { constant, table, speed } mode = Mode::constant;
  double torque = 0;                               ///< constant mode [N m]
  std::vector<std::pair<double, double>> table;    ///< (t [s], torque [N m]), linear between rows, held after
  double target_speed = 0;   ///< speed mode: rover speed this drive aims at, v = P omega / 2 pi [m/s]
  double kp = 0;             ///< proportional gain [N m s/rad]
  double ki = 0;             ///< integral gain [N m/rad]
  double torque_limit = 0;   ///< speed mode: the motor's torque limit [N m]
  double ramp_time = 0;      ///< speed mode: the speed target ramps up linearly over this time [s]
  double feedforward = 0;    ///< speed mode: torque added to the PI output, e.g. the steady torque of docs/model.md §3 [N m]
  bool feedforward_steady = false;  ///< speed mode: take the feedforward from docs/model.md §3 at the replay's mass
  std::optional<double> stall_torque;    ///< DC line: torque at standstill [N m]
  std::optional<double> no_load_speed;   ///< DC line: spin speed with no torque [rad/s]
  friend bool operator==(const MotorCommand&, const MotorCommand&) = default;
};

/// Torque now, and the derivative of the PI integrator state z (speed mode; 0 otherwise).
/// omega: the drive's spin rate in its forward sense [rad/s]; omega_target = ramp 2 pi (target_speed +
/// speed_offset) / P, speed_offset [m/s] being the heading controller's correction, which ramps up with the
/// target (so that the drives start alike from rest).
struct MotorOutput {
  double torque;
  double integrator_rate;
};
MotorOutput motor_torque(const MotorCommand& c, double t, double omega, double integrator, double pitch_length,
                         double speed_offset = 0);

/// Times where the command has a kink (table rows): the integrator stops and restarts there.
std::vector<double> command_breakpoints(const MotorCommand& c);

}  // namespace screwprop
