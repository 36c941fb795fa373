#pragma once
#include <stdexcept>
// A replay: the planar model integrated by SUNDIALS CVODE (BDF, error-controlled), with its root finding
// locating every stick/slip switch.
#include <array>
#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "screwprop/model/parameters.hpp"
#include "screwprop/simulate/motor_command.hpp"
#include "screwprop/simulate/planar_model.hpp"

namespace screwprop {

struct ReplaySettings {
  double duration = 10;         ///< [s]
  double output_interval = 0.05;  ///< [s]
  double relative_tolerance = 1e-10;
  double absolute_tolerance = 1e-12;
  double friction_speed = 1e-7;  ///< friction regularisation [m/s]
  double baumgarte = 20;         ///< [1/s]
  int max_events = 10000;
  double initial_speed = 0;  ///< start in straight no-slip motion at this speed instead of at rest [m/s]
};

/// Heading control (off unless enabled): a PD law on the heading error shifts the two speed controllers'
/// targets in opposite senses, v_L = v + dv and v_R = v - dv with dv = kp (beta - reference) + kd beta'. A rover
/// yawed left of its reference (beta > reference) speeds its left drive up and its right drive down, which turns it
/// back to the right. Both drives must be under speed control. Without it a straight run is unstable in yaw
/// (docs/replay.md).
struct HeadingControl {
  bool enabled = false;
  double kp = 0;         ///< [m/s per rad]
  double kd = 0;         ///< [m/s per rad/s]
  double reference = 0;  ///< beta_ref [rad]
  friend bool operator==(const HeadingControl&, const HeadingControl&) = default;
};

/// The heading controller's speed offset dv [m/s]: added to the left drive's target, taken from the right's.
double heading_speed_offset(const HeadingControl& h, double beta, double beta_rate);

struct ReplayInput {
  Vehicle vehicle;      ///< payload included
  Substrate substrate;
  std::array<MotorCommand, 2> motors;  ///< left, right
  HeadingControl heading;
  ReplaySettings settings;
};

struct ReplaySample {
  double t;
  PlanarState state;
  std::array<double, 2> normal, utilization, torque, slip;  ///< slip: 1 - (forward contact speed)/(P omega / 2 pi)
  std::array<Regime, 2> regime;
  double motor_work, friction_work, blade_work, kinetic;  ///< [J], cumulative
  double slip_work = 0, resistance_work = 0;  ///< smooth slip only: soil shear, R_c and drawbar pull [J], cumulative
};

struct ReplayEvent {
  double t;
  int drive;  ///< 0 left, 1 right
  Regime from, to;
  std::string reason;
};

/// The steady state a straight replay under model.traction = janosi reaches (docs/model.md §9.4, check_design's tier
/// state): the operating slip i0 with F(i0) = T, N of §9.3 with that T, tau of eq 50 with that N, and the speed
/// (1 - i0) P omega / 2 pi.
struct SmoothSteadyState {
  double slip = 0;           ///< i0 [-]
  double normal_force = 0;   ///< N [N]
  double motor_torque = 0;   ///< tau per drive [N m]
  double speed_per_rev = 0;  ///< (1 - i0) P: advance per drive revolution [m]
  double thrust = 0;         ///< T = R_c + DP/2 per drive [N]
  double sinkage = 0;        ///< z [m]
};

/// The tier's steady state of a vehicle with model.traction = janosi on a substrate, or nullopt when the drive is
/// immobile there (no slip gives the thrust). Throws DesignError when it is buried or outside the model's domain.
std::optional<SmoothSteadyState> smooth_steady_state(const Vehicle& v, const Substrate& s);

struct ReplayResult {
  PlanarParameters parameters;
  std::optional<SmoothSteadyState> smooth_steady;  ///< smooth slip (model.traction = janosi): what it must reach
  std::vector<ReplaySample> samples;
  std::vector<ReplayEvent> events;
  long steps = 0, rhs_evaluations = 0;  ///< CVODE's counts, totals over every re-initialisation of the replay
  long rhs_calls = 0;  ///< the right-hand side's calls counted in the callback itself (equals rhs_evaluations)
  std::string warning;  ///< set when the replay stopped early
};

/// Planar-model parameters of a vehicle on a substrate (N_fail from the failure check, docs/model.md §4). With
/// model.traction = janosi the smooth soil law's too (docs/replay.md "Smooth slip"): the geometry at the tier's
/// sinkage (Bekker's with model.sinkage = bekker), F_max, K, R_c and the drawbar pull.
PlanarParameters planar_parameters(const Vehicle& v, const Substrate& s, const ReplaySettings& settings);

/// The closed loop of a straight run under speed control, linearised about its steady state: the replay's
/// right-hand side (the planar model in stick, both drives, closed by the motor commands after their ramp and by
/// the heading controller if enabled) and its Jacobian at beta = heading reference, both drives at the
/// controller's steady speed with the steady N and tau of spec §3 (under the smooth soil law of model.traction =
/// janosi: the tier's, docs/model.md §9.4, at the operating slip i0, the rover at (1 - i0) of the screw speed).
struct Linearization {
  static constexpr int kStates = PlanarState::RowsAtCompileTime + 2;  ///< planar::Index, then the PI integrators
  Eigen::Matrix<double, kStates, 1> state;              ///< the steady state (coordinates 0 but beta)
  Eigen::Matrix<double, kStates, kStates> jacobian;     ///< d(rate)/d(state), central differences (Richardson)
  using Eigenvalues = Eigen::Matrix<std::complex<double>, kStates, 1>;
  Eigenvalues eigenvalues;  ///< largest real part first
};
/// Needs the same speed command on both drives; throws std::invalid_argument otherwise, or when the torque
/// limit keeps the controller from the steady state.
Linearization linearize_straight(const ReplayInput& in);

/// The integrator gave up (CVODE's error-test or convergence failures, its step limit): a solver failure,
/// exit code 3, not bad input and not an internal error.
class IntegrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Integrates from rest (both drives sticking, or under the smooth soil law) for settings.duration. Throws IntegrationError on a CVODE
/// failure and DesignError for a vehicle outside the model's domain.
ReplayResult run_replay(const ReplayInput& in);

}  // namespace screwprop
