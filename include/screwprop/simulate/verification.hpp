#pragma once
// What a replay shows against the steady-state model (docs/model.md §3, docs/replay.md): the verification report.
#include <nlohmann/json.hpp>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "screwprop/simulate/replay.hpp"

namespace screwprop {

enum class Expectation { stick, slip, any };

struct Verification {
  // Steady state at the end of the replay against the closed forms (straight line only).
  std::optional<double> normal_force, normal_force_closed, torque, torque_closed, speed, speed_no_slip;
  std::optional<double> normal_force_error, torque_error, speed_error;  ///< relative
  // Smooth slip (model.traction = janosi): the steady state is docs/model.md §9.4's, the closed forms above are the
  // tier's N and tau, and the speed is checked against (1 - i0) P omega / 2 pi (speed_closed).
  std::optional<double> slip, slip_closed, slip_error;  ///< mean slip of the two drives at the end, i0, relative error
  std::optional<double> speed_closed;                   ///< (1 - i0) P omega / 2 pi, omega the drives' mean spin rate
  std::optional<double> max_drift;  ///< max |x - P theta/2pi| while both drives stick, straight line [m]
  double final_slip = 0;            ///< 1 - forward speed / screw speed at the end, worse drive
  double peak_utilization = 0, peak_time = 0;  ///< over every sample (t = 0: the start, see docs/replay.md)
  double energy_residual = 0;       ///< |motor work - friction - blade - slip - resistance - kinetic| / motor work
  bool passed = true;
  std::vector<std::string> reasons;  ///< why not, when not
};

/// Whether the design did what it was commanded, apart from whether the model verified (a torque-limited launch
/// can verify and still never reach its speed): docs/replay.md "Did the design work".
struct MotionReport {
  std::optional<double> commanded_speed;  ///< speed mode, both drives: the target rover speed [m/s]
  double final_speed = 0;                 ///< forward speed of the centre at the end [m/s]
  double distance = 0;                    ///< path length covered [m]
  std::optional<double> time_to_speed;    ///< first time the speed reached 99 % of the command [s]
  bool reached = true;                    ///< the command's speed reached and held at the end (within 1 %)
  std::optional<double> torque_limit;     ///< speed mode: the motors' limit [N m]
  double torque_limited_fraction = 0;     ///< share of the samples with a motor at its limit
  double final_slip = 0;                  ///< as Verification::final_slip
  double final_x = 0, final_y = 0;        ///< position at the end [m] (a turn's trajectory is in the CSV)
};
MotionReport motion_report(const ReplayResult& r, const std::array<MotorCommand, 2>& motors);
nlohmann::json to_json(const MotionReport& m);

/// Tolerance on the steady-state and energy checks.
inline constexpr double kVerificationTolerance = 1e-6;

/// `straight`: both drives got the same command, so the run is a straight line and the steady state of docs/model.md §3
/// applies (§9.4 under the smooth soil law of model.traction = janosi; docs/replay.md "Smooth slip").
Verification verify(const ReplayResult& r, Expectation expect, bool straight);
nlohmann::json to_json(const Verification& v, const ReplayResult& r);
/// The time-series CSV.
std::string replay_csv(const ReplayResult& r);

}  // namespace screwprop
