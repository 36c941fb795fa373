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
  const double beta = s[planar::beta], xd = s[planar::x_rate], yd = s[planar::y_rate], bd = s[planar::beta_rate],
               thdl = s[planar::theta_l_rate], thdr = s[planar::theta_r_rate];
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
  // Unknowns z = (x'', y'', beta'', thL'', thR'', N_L, N_R): the accelerations in the order of the coordinates
  // (planar::Index), then the blade forces at kNormal + i. Rows: the equations of motion of the same coordinates,
  // then the two blade rows (constraint or fixed force).
  constexpr int kNormal = planar::kCoordinates;
  Eigen::Matrix<double, 7, 7> A = Eigen::Matrix<double, 7, 7>::Zero();
  Eigen::Matrix<double, 7, 1> b = Eigen::Matrix<double, 7, 1>::Zero();
  const Eigen::Vector2d F0 = f0[0] + f0[1];
  // eq 15-16 in the inertial frame: m (x'', y'') = R(beta) F_body.
  A(planar::x, planar::x) = p.mass;
  A(planar::y, planar::y) = p.mass;
  for (int i = 0; i < 2; ++i) {
    A(planar::x, kNormal + i) = -(cb * a[i].x() - sb * a[i].y());
    A(planar::y, kNormal + i) = -(sb * a[i].x() + cb * a[i].y());
  }
  b(planar::x) = cb * F0.x() - sb * F0.y();
  b(planar::y) = sb * F0.x() + cb * F0.y();
  // eq 34: I_z beta'' = w (F_R,x - F_L,x).
  A(planar::beta, planar::beta) = p.yaw_inertia;
  A(planar::beta, kNormal + 0) = p.half_track * a[0].x();
  A(planar::beta, kNormal + 1) = -p.half_track * a[1].x();
  b(planar::beta) = p.half_track * (f0[1].x() - f0[0].x());
  // eq 47-48: I_x thL'' = tau_L + r F_L,y;  I_x thR'' = tau_R - r F_R,y.
  A(planar::theta_l, planar::theta_l) = p.spin_inertia;
  A(planar::theta_l, kNormal + 0) = -p.radius * a[0].y();
  b(planar::theta_l) = torque[0] + p.radius * f0[0].y();
  A(planar::theta_r, planar::theta_r) = p.spin_inertia;
  A(planar::theta_r, kNormal + 1) = p.radius * a[1].y();
  b(planar::theta_r) = torque[1] - p.radius * f0[1].y();
  // Stick: d/dt (v_i . n_i) = -k v_i . n_i, with u' = x'' cb + y'' sb + beta' v, v' = -x'' sb + y'' cb - beta' u.
  // Slip: N_i fixed.
  for (int i = 0; i < 2; ++i) {
    const int row = kNormal + i;
    if (regime[i] != Regime::stick) {
      A(row, kNormal + i) = 1;
      b(row) = regime[i] == Regime::slip_thrust ? p.blade_capacity : 0.0;
      continue;
    }
    const double side = i == 0 ? -1.0 : 1.0;  // contact point at -w (left) or +w (right) in the u-velocity
    const double nx = n[i].x(), ny = n[i].y();
    // n . (u' + side w beta'', v' + (i == 0 ? r thL'' : -r thR''))
    A(row, planar::x) = nx * cb - ny * sb;
    A(row, planar::y) = nx * sb + ny * cb;
    A(row, planar::beta) = nx * side * p.half_track;
    A(row, planar::theta(i)) = (i == 0 ? 1.0 : -1.0) * ny * p.radius;
    b(row) = -p.baumgarte * out.constraint[i] - nx * bd * v + ny * bd * u;
  }
  const Eigen::Matrix<double, 7, 1> z = A.partialPivLu().solve(b);
  out.state_rate.head<planar::kCoordinates>() = s.tail<planar::kCoordinates>();
  out.state_rate.tail<planar::kCoordinates>() = z.head<planar::kCoordinates>();
  out.friction_power = 0;
  out.blade_power = 0;
  for (int i = 0; i < 2; ++i) {
    out.normal[i] = z[kNormal + i];
    const double sp2 = out.speed[i] * out.speed[i];
    out.friction_power += p.mu_drive * (p.drive_load + out.normal[i]) * sp2 / std::sqrt(sp2 + p.friction_speed * p.friction_speed);
    out.blade_power -= out.normal[i] * out.constraint[i];
  }
  return out;
}

double kinetic_energy(const PlanarParameters& p, const PlanarState& s) {
  using namespace planar;
  return 0.5 * p.mass * (s[x_rate] * s[x_rate] + s[y_rate] * s[y_rate]) + 0.5 * p.yaw_inertia * s[beta_rate] * s[beta_rate] +
         0.5 * p.spin_inertia * (s[theta_l_rate] * s[theta_l_rate] + s[theta_r_rate] * s[theta_r_rate]);
}

}  // namespace screwprop
