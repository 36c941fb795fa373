#pragma once
// The transient planar model (paper eq 15, 16, 34, 47, 48; docs/replay.md): ten states
// (x, y, beta, theta_L, theta_R and their rates), blade forces from the no-slip constraint while the substrate
// holds (stick) and capped at the blade-force capacity when it does not (slip).
#include <Eigen/Core>
#include <array>
#include <string_view>

namespace screwprop {

enum class Regime {
  stick,        ///< v_i . n_i = 0 holds; N_i is its multiplier
  slip_thrust,  ///< the substrate failed: constraint released, N_i = N_fail (the drive spins faster than it advances)
  slip_free,    ///< the constraint would need N_i < 0: released, N_i = 0 (the rover overruns its screws)
};
std::string_view regime_name(Regime r);

/// Parameters of one replay, SI.
struct PlanarParameters {
  double mass;            ///< m = m_cc + 2 m_HD [kg]
  double yaw_inertia;     ///< I_z [kg m^2]
  double spin_inertia;    ///< I_x of one drive [kg m^2]
  double half_track;      ///< w [m]
  double radius;          ///< r, blade tip [m]
  double pitch_angle;     ///< phi [rad]
  double pitch_length;    ///< P [m]
  double mu_drive;        ///< mu1 [-]
  double drive_load;      ///< W = m g / 2 [N]
  double blade_capacity;  ///< N_fail(W) [N]
  double friction_speed;  ///< regularisation of the friction direction, v / sqrt(|v|^2 + eps^2) [m/s]
  double baumgarte;       ///< drift stabilisation of the stick constraint, d(v.n)/dt = -k v.n [1/s]
};

using PlanarState = Eigen::Matrix<double, 10, 1>;  ///< x, y, beta, thL, thR, x', y', beta', thL', thR'

/// Indices into PlanarState: the five coordinates (x, y in the inertial frame [m], heading beta [rad], the
/// drives' spin angles in their forward senses [rad]), then their rates in the same order.
namespace planar {
enum Index : int { x, y, beta, theta_l, theta_r, x_rate, y_rate, beta_rate, theta_l_rate, theta_r_rate };
inline constexpr int kCoordinates = 5;
inline constexpr Index theta(int drive) { return drive == 0 ? theta_l : theta_r; }  ///< 0 left, 1 right
inline constexpr Index theta_rate(int drive) { return drive == 0 ? theta_l_rate : theta_r_rate; }
}  // namespace planar

struct PlanarRates {
  PlanarState state_rate;        ///< d/dt of the ten states
  std::array<double, 2> normal;  ///< N_L, N_R [N]
  std::array<double, 2> constraint;  ///< v_i . n_i [m/s]: 0 in stick (to the drift), < 0 in thrust slip
  std::array<double, 2> speed;       ///< |v_i|, contact-point speed [m/s]
  double friction_power;         ///< power dissipated by F1 + F2 on both drives [W] (>= 0)
  double blade_power;            ///< power taken by the blade normal forces, -sum N_i n_i.v_i [W]
};

/// Accelerations and blade forces for a state, regimes and motor torques (forward sense of each drive).
PlanarRates planar_rates(const PlanarParameters& p, const PlanarState& s, const std::array<Regime, 2>& regime,
                         const std::array<double, 2>& torque);

/// Kinetic energy of the rover [J].
double kinetic_energy(const PlanarParameters& p, const PlanarState& s);

}  // namespace screwprop
