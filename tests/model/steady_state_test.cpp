#include "screwprop/model/steady_state.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "../test_support.hpp"

using namespace screwprop;
using screwprop::fixtures::deg;

TEST(SteadyState, NormalForceClosedFormAndEq51Residual) {
  const double m = 14.5, phi = deg(10), mu1 = 0.35, r = 0.033, P = 0.0366;
  const SteadyState s = steady_state(m, phi, r, P, mu1);
  const double W = m * 9.81 / 2;
  EXPECT_DOUBLE_EQ(s.drive_load, W);
  EXPECT_NEAR(s.normal_force, mu1 * W * std::sin(phi) / (std::cos(phi) - mu1 * std::sin(phi)), 1e-12);
  // eq 51 (no net thrust): N cos phi - (F1 + F2) sin phi = 0
  EXPECT_NEAR(s.normal_force * std::cos(phi) - (s.friction_ballast + s.friction_blade) * std::sin(phi), 0, 1e-12);
  EXPECT_DOUBLE_EQ(s.friction_ballast, mu1 * W);
  EXPECT_DOUBLE_EQ(s.friction_blade, mu1 * s.normal_force);
}

TEST(SteadyState, MotorTorqueBalancesEq50) {
  const double m = 30, phi = deg(14), mu1 = 0.3, r = 0.05, P = 0.08;
  const SteadyState s = steady_state(m, phi, r, P, mu1);
  // eq 50 with theta'' = 0: tau = r (N sin phi + (F1 + F2) cos phi)
  const double eq50 = r * (s.normal_force * std::sin(phi) + (s.friction_ballast + s.friction_blade) * std::cos(phi));
  EXPECT_NEAR(s.motor_torque, eq50, 1e-12 * eq50);
  // Cost of transport = 2 tau omega / (m g v), v = P omega / 2 pi; check with omega = 3 rad/s.
  const double omega = 3.0, v = P * omega / (2 * std::numbers::pi);
  EXPECT_NEAR(s.cost_of_transport, 2 * s.motor_torque * omega / (m * 9.81 * v), 1e-12);
}

TEST(SteadyState, FrictionlessDriveNeedsNoThrust) {
  const SteadyState s = steady_state(10.0, deg(10), 0.03, 0.03, 0.0);
  EXPECT_EQ(s.normal_force, 0.0);
  EXPECT_EQ(s.motor_torque, 0.0);
}

TEST(SteadyState, SelfLocking) {
  EXPECT_FALSE(self_locking(deg(10), 0.35));
  EXPECT_TRUE(self_locking(std::atan(1 / 0.35), 0.35));
  EXPECT_TRUE(self_locking(deg(80), 0.35));
}

TEST(SteadyState, MassAndLoadRelationsOfEq12And17) {
  // m = m_cc + 2 m_HD (eq 12) and W = m g / 2 (eq 17-18), the one spelling the check, the optimiser and the
  // replay compose.
  EXPECT_DOUBLE_EQ(rover_mass(10.0, 2.25), 14.5);
  EXPECT_DOUBLE_EQ(drive_load(14.5), 14.5 * 9.81 / 2);
  EXPECT_DOUBLE_EQ(steady_state(14.5, deg(10), 0.033, 0.0366, 0.35).drive_load, drive_load(14.5));
}

TEST(SteadyState, BalanceResidualsVanishAtTheClosedForms) {
  // The residual forms of eq 50-51 (the optimiser's equality rows) are zero at the closed forms.
  const double W = drive_load(14.5), phi = deg(12), mu1 = 0.35, r = 0.04;
  const double N = steady_normal_force(W, phi, mu1), tau = steady_motor_torque(N, phi, r);
  EXPECT_NEAR(thrust_balance(W, N, phi, mu1), 0, 1e-12 * N);
  EXPECT_NEAR(torque_balance(tau, W, N, phi, r, mu1), 0, 1e-12 * tau);
  EXPECT_DOUBLE_EQ(tau, steady_state(14.5, phi, r, 0.05, mu1).motor_torque);
  // and not elsewhere: more blade force than eq 51 asks for is net thrust.
  EXPECT_GT(thrust_balance(W, 1.1 * N, phi, mu1), 0);
  EXPECT_GT(torque_balance(1.1 * tau, W, N, phi, r, mu1), 0);
}
