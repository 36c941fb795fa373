#pragma once
// Steady straight-line motion (paper eq 12, 17-18, 49-51; docs/model.md §1 and §3). Every relation of the
// steady state is written here once, on any scalar type, and composed by the check, the payload search, the
// optimiser and the replay.
#include <cmath>
#include <numbers>

#include "screwprop/model/parameters.hpp"

namespace screwprop {

template <class T>
struct SteadyStateT {
  T rover_mass;          ///< m = m_cc + 2 m_HD (eq 12) [kg]
  T drive_load;          ///< W = m g / 2: weight carried by each drive (eq 17-18) [N]
  T friction_ballast;    ///< F1 = mu1 W (eq 18) [N]
  T normal_force;        ///< N: blade normal force per drive (eq 51) [N]
  T friction_blade;      ///< F2 = mu1 N (eq 20) [N]
  T motor_torque;        ///< tau = r N / sin(phi): motor torque per drive (eq 50, theta'' = 0) [N m]
  T cost_of_transport;   ///< 2 tau omega / (m g v) with v = P omega / 2 pi [-]
};
using SteadyState = SteadyStateT<double>;

/// m = m_cc + 2 m_HD (eq 12): the rover's mass for a payload m_cc [kg] and a drive mass m_HD [kg], in [kg].
template <class T>
T rover_mass(const T& payload, const T& drive_mass) {
  return payload + 2.0 * drive_mass;
}

/// W = m g / 2 (eq 17-18): the weight each drive carries on flat ground for a rover of mass m [kg], in [N].
template <class T>
T drive_load(const T& mass) {
  return mass * kGravity / 2.0;
}

/// The blade force that holds eq 51 (no net thrust) for a drive load W:
/// N cos(phi) = (mu1 W + mu1 N) sin(phi)  =>  N = mu1 W sin(phi) / (cos(phi) - mu1 sin(phi)).
/// The caller must have checked mu1 tan(phi) < 1 (no self-locking).
template <class T, class M = double>
T steady_normal_force(const T& drive_load, const T& pitch_angle, const M& mu1) {
  using std::cos;
  using std::sin;
  return mu1 * drive_load * sin(pitch_angle) / (cos(pitch_angle) - mu1 * sin(pitch_angle));
}

/// The motor torque per drive of eq 50 with theta'' = 0, tau = r (N sin phi + (F1 + F2) cos phi), which eq 51
/// (F1 + F2 = N cot phi) turns into tau = r N / sin(phi) [N m]; r [m], N [N].
template <class T>
T steady_motor_torque(const T& normal_force, const T& pitch_angle, const T& effective_radius) {
  using std::sin;
  return effective_radius * normal_force / sin(pitch_angle);
}

/// Residual of eq 51, the thrust balance: N cos(phi) - mu1 (W + N) sin(phi) [N]; zero in the steady state.
template <class T>
T thrust_balance(const T& drive_load, const T& normal_force, const T& pitch_angle, const T& mu1) {
  using std::cos;
  using std::sin;
  const T friction = mu1 * (drive_load + normal_force);  // F1 + F2 (eq 18, 20)
  return normal_force * cos(pitch_angle) - friction * sin(pitch_angle);
}

/// Residual of eq 50 with theta'' = 0, the torque balance: tau - r (N sin(phi) + mu1 (W + N) cos(phi)) [N m].
template <class T>
T torque_balance(const T& motor_torque, const T& drive_load, const T& normal_force, const T& pitch_angle,
                 const T& effective_radius, const T& mu1) {
  using std::cos;
  using std::sin;
  const T friction = mu1 * (drive_load + normal_force);  // F1 + F2 (eq 18, 20)
  return motor_torque - effective_radius * (normal_force * sin(pitch_angle) + friction * cos(pitch_angle));
}

/// Steady state for a rover of total mass m, helix angle phi, effective radius r, pitch P.
template <class T>
SteadyStateT<T> steady_state(const T& mass, const T& pitch_angle, const T& effective_radius, const T& pitch_length,
                             double mu1) {
  SteadyStateT<T> s;
  s.rover_mass = mass;
  s.drive_load = drive_load(mass);
  s.friction_ballast = mu1 * s.drive_load;
  s.normal_force = steady_normal_force(s.drive_load, pitch_angle, mu1);
  s.friction_blade = mu1 * s.normal_force;
  s.motor_torque = steady_motor_torque(s.normal_force, pitch_angle, effective_radius);
  // Power 2 tau omega over m g v, v = P omega / (2 pi): omega cancels.
  s.cost_of_transport = 2.0 * s.motor_torque * (2.0 * std::numbers::pi) / (mass * kGravity * pitch_length);
  return s;
}

/// True when mu1 tan(phi) >= 1: the drive self-locks and no steady state exists (eq 51).
inline bool self_locking(double pitch_angle, double mu1) { return mu1 * std::tan(pitch_angle) >= 1.0; }

}  // namespace screwprop
