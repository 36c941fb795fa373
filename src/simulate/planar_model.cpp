#include "screwprop/simulate/planar_model.hpp"

#include <Eigen/LU>
#include <cmath>

namespace screwprop {

std::string_view regime_name(Regime r) {
  switch (r) {
    case Regime::stick: return "stick";
    case Regime::slip_thrust: return "slip";
    case Regime::slip_free: return "free";
  }
  return "?";
}

PlanarRates planar_rates(const PlanarParameters& p, const PlanarState& s, const std::array<Regime, 2>& regime,
                         const std::array<double, 2>& torque) {
  const double beta = s[2], xd = s[5], yd = s[6], bd = s[7], thdl = s[8], thdr = s[9];
  const double cb = std::cos(beta), sb = std::sin(beta), cp = std::cos(p.pitch_angle), sp = std::sin(p.pitch_angle);
  // Body-frame velocity of C and of the two contact points (docs/replay.md).
  const double u = xd * cb + yd * sb, v = -xd * sb + yd * cb;
  const Eigen::Vector2d vel[2] = {{u - p.half_track * bd, v + p.radius * thdl}, {u + p.half_track * bd, v - p.radius * thdr}};
  const Eigen::Vector2d n[2] = {{cp, -sp}, {cp, sp}};  // blade normals (eq 7-8)
  // Contact force on drive i: N_i n_i - mu1 (W + N_i) g_i, g_i the regularised unit sliding velocity,
  // i.e. N_i a_i + f0_i with a_i = n_i - mu1 g_i and f0_i = -mu1 W g_i (friction opposes sliding, eq 5-10).
  Eigen::Vector2d a[2], f0[2];
  PlanarRates out;
  for (int i = 0; i < 2; ++i) {
    const double speed = vel[i].norm();
    const Eigen::Vector2d g = vel[i] / std::sqrt(speed * speed + p.friction_speed * p.friction_speed);
    a[i] = n[i] - p.mu_drive * g;
    f0[i] = -p.mu_drive * p.drive_load * g;
    out.constraint[i] = vel[i].dot(n[i]);
    out.speed[i] = speed;
  }
  // Unknowns z = (x'', y'', beta'', thL'', thR'', N_L, N_R).
  Eigen::Matrix<double, 7, 7> A = Eigen::Matrix<double, 7, 7>::Zero();
  Eigen::Matrix<double, 7, 1> b = Eigen::Matrix<double, 7, 1>::Zero();
  const Eigen::Vector2d F0 = f0[0] + f0[1];
  // eq 15-16 in the inertial frame: m (x'', y'') = R(beta) F_body.
  A(0, 0) = p.mass;
  A(1, 1) = p.mass;
  for (int i = 0; i < 2; ++i) {
    A(0, 5 + i) = -(cb * a[i].x() - sb * a[i].y());
    A(1, 5 + i) = -(sb * a[i].x() + cb * a[i].y());
  }
  b(0) = cb * F0.x() - sb * F0.y();
  b(1) = sb * F0.x() + cb * F0.y();
  // eq 34: I_z beta'' = w (F_R,x - F_L,x).
  A(2, 2) = p.yaw_inertia;
  A(2, 5) = p.half_track * a[0].x();
  A(2, 6) = -p.half_track * a[1].x();
  b(2) = p.half_track * (f0[1].x() - f0[0].x());
  // eq 47-48: I_x thL'' = tau_L + r F_L,y;  I_x thR'' = tau_R - r F_R,y.
  A(3, 3) = p.spin_inertia;
  A(3, 5) = -p.radius * a[0].y();
  b(3) = torque[0] + p.radius * f0[0].y();
  A(4, 4) = p.spin_inertia;
  A(4, 6) = p.radius * a[1].y();
  b(4) = torque[1] - p.radius * f0[1].y();
  // Stick: d/dt (v_i . n_i) = -k v_i . n_i, with u' = x'' cb + y'' sb + beta' v, v' = -x'' sb + y'' cb - beta' u.
  // Slip: N_i fixed.
  for (int i = 0; i < 2; ++i) {
    const int row = 5 + i;
    if (regime[i] != Regime::stick) {
      A(row, 5 + i) = 1;
      b(row) = regime[i] == Regime::slip_thrust ? p.blade_capacity : 0.0;
      continue;
    }
    const double side = i == 0 ? -1.0 : 1.0;  // contact point at -w (left) or +w (right) in the u-velocity
    const double nx = n[i].x(), ny = n[i].y();
    // n . (u' + side w beta'', v' + (i == 0 ? r thL'' : -r thR''))
    A(row, 0) = nx * cb - ny * sb;
    A(row, 1) = nx * sb + ny * cb;
    A(row, 2) = nx * side * p.half_track;
    if (i == 0)
      A(row, 3) = ny * p.radius;
    else
      A(row, 4) = -ny * p.radius;
    b(row) = -p.baumgarte * out.constraint[i] - nx * bd * v + ny * bd * u;
  }
  const Eigen::Matrix<double, 7, 1> z = A.partialPivLu().solve(b);
  out.state_rate.head<5>() = s.tail<5>();
  out.state_rate.tail<5>() = z.head<5>();
  out.friction_power = 0;
  out.blade_power = 0;
  for (int i = 0; i < 2; ++i) {
    out.normal[i] = z[5 + i];
    const double sp2 = out.speed[i] * out.speed[i];
    out.friction_power += p.mu_drive * (p.drive_load + out.normal[i]) * sp2 / std::sqrt(sp2 + p.friction_speed * p.friction_speed);
    out.blade_power -= out.normal[i] * out.constraint[i];
  }
  return out;
}

double kinetic_energy(const PlanarParameters& p, const PlanarState& s) {
  return 0.5 * p.mass * (s[5] * s[5] + s[6] * s[6]) + 0.5 * p.yaw_inertia * s[7] * s[7] +
         0.5 * p.spin_inertia * (s[8] * s[8] + s[9] * s[9]);
}

}  // namespace screwprop
