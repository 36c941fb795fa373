#include "screwprop/simulate/replay.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "../test_support.hpp"
#include "screwprop/model/payload.hpp"
#include "screwprop/model/steady_state.hpp"
#include "screwprop/simulate/verification.hpp"

using namespace screwprop;

namespace {
ReplayInput straight_input(double payload, double torque) {
  ReplayInput in;
  in.vehicle = fixtures::paper_vehicle(payload);
  in.substrate = fixtures::dry_sand();
  in.motors[0].mode = in.motors[1].mode = MotorCommand::Mode::constant;
  in.motors[0].torque = in.motors[1].torque = torque;
  in.settings.duration = 2;
  in.settings.output_interval = 0.1;
  return in;
}

// The PI speed controller of the verification replays: kp 0.5 N m s, ki 2 N m, steady-state feedforward.
MotorCommand speed_command(double speed, double torque_limit, double ramp_time) {
  MotorCommand m;
  m.mode = MotorCommand::Mode::speed;
  m.target_speed = speed;
  m.kp = 0.5;
  m.ki = 2;
  m.torque_limit = torque_limit;
  m.ramp_time = ramp_time;
  m.feedforward_steady = true;
  return m;
}

// Straight-line stick motion under equal constant torques, in closed form: with c = cos phi - mu1 sin phi,
// d = sin phi + mu1 cos phi, the drives spin up at theta'' = (tau - r mu1 W / c) / (I_x + m r^2 d tan(phi) / (2 c))
// and N = (mu1 W sin phi + m r tan(phi) theta'' / 2) / c (eq 15 and 47 with x'' = P theta'' / 2 pi).
struct ClosedForm {
  double accel, normal, steady_torque;
};
ClosedForm closed_form(const PlanarParameters& p, double torque) {
  const double c = std::cos(p.pitch_angle) - p.mu_drive * std::sin(p.pitch_angle);
  const double d = std::sin(p.pitch_angle) + p.mu_drive * std::cos(p.pitch_angle);
  const double steady = p.radius * p.mu_drive * p.drive_load / c;
  const double a = (torque - steady) / (p.spin_inertia + p.mass * p.radius * p.radius * d * std::tan(p.pitch_angle) / (2 * c));
  return {a, (p.mu_drive * p.drive_load * std::sin(p.pitch_angle) + p.mass * p.radius * std::tan(p.pitch_angle) * a / 2) / c,
          steady};
}
}  // namespace

TEST(Replay, StraightStickMatchesTheClosedForm) {
  ReplayInput in = straight_input(10, 0);
  const PlanarParameters p = planar_parameters(in.vehicle, in.substrate, in.settings);
  const double torque = 1.2 * closed_form(p, 0).steady_torque;
  in.motors[0].torque = in.motors[1].torque = torque;
  // Start moving (at rest the direction of kinetic friction is undefined, see docs/replay.md).
  const double v0 = 0.05;
  in.settings.initial_speed = v0;
  const ClosedForm cf = closed_form(p, torque);
  ASSERT_LT(cf.normal, p.blade_capacity);  // the substrate holds: stick throughout
  const ReplayResult r = run_replay(in);
  EXPECT_TRUE(r.events.empty());
  for (const auto& s : r.samples) {
    if (s.t == 0) continue;
    const double x_closed = v0 * s.t + 0.5 * p.pitch_length / (2 * std::numbers::pi) * cf.accel * s.t * s.t;
    EXPECT_NEAR(s.state[planar::x], x_closed, 1e-8 * x_closed) << "t = " << s.t;
    // The no-slip constraint x = P theta / 2 pi, to the integrator's accuracy.
    EXPECT_NEAR(s.state[planar::x], p.pitch_length * s.state[planar::theta_l] / (2 * std::numbers::pi), 1e-10);
    EXPECT_NEAR(s.normal[0], cf.normal, 1e-8 * cf.normal);
    EXPECT_EQ(s.regime[0], Regime::stick);
  }
}

TEST(Replay, SpeedControlReachesTheSteadyStateOfEq51) {
  ReplayInput in = straight_input(10, 0);
  in.motors[0] = in.motors[1] = speed_command(0.15, 5, 3);
  in.settings.duration = 25;
  const ReplayResult r = run_replay(in);
  const Verification v = verify(r, Expectation::stick, true);
  EXPECT_TRUE(v.passed) << (v.reasons.empty() ? "" : v.reasons[0]);
  EXPECT_LT(*v.normal_force_error, 1e-8);
  EXPECT_LT(*v.torque_error, 1e-8);
  EXPECT_NEAR(r.samples.back().state[planar::x_rate], 0.15, 1e-8);
  EXPECT_LT(v.energy_residual, 1e-8);
}

TEST(Replay, EnergyBalanceClosesInStickAndSlip) {
  for (double factor : {1.1, 3.0}) {  // 3 x the steady torque makes the substrate fail
    ReplayInput in = straight_input(10, 0);
    const PlanarParameters p = planar_parameters(in.vehicle, in.substrate, in.settings);
    in.motors[0].torque = in.motors[1].torque = factor * closed_form(p, 0).steady_torque;
    const ReplayResult r = run_replay(in);
    const Verification v = verify(r, Expectation::any, true);
    EXPECT_LT(v.energy_residual, 1e-6) << "torque factor " << factor;
    if (factor > 2) EXPECT_FALSE(r.events.empty());
  }
}

TEST(Replay, SymmetricCommandsKeepAStraightLine) {
  ReplayInput in = straight_input(10, 0);
  const PlanarParameters p = planar_parameters(in.vehicle, in.substrate, in.settings);
  in.motors[0].torque = in.motors[1].torque = 2.5 * closed_form(p, 0).steady_torque;  // with slip, too
  const ReplayResult r = run_replay(in);
  for (const auto& s : r.samples) {
    EXPECT_LT(std::abs(s.state[planar::y]), 1e-9);
    EXPECT_LT(std::abs(s.state[planar::beta]), 1e-9);
  }
}

TEST(Replay, LeftTurnMirrorsRightTurn) {
  ReplayInput left = straight_input(10, 0);
  const PlanarParameters p = planar_parameters(left.vehicle, left.substrate, left.settings);
  const double tss = closed_form(p, 0).steady_torque;
  left.motors[0].torque = 1.05 * tss;
  left.motors[1].torque = 1.3 * tss;
  ReplayInput right = left;
  std::swap(right.motors[0], right.motors[1]);
  const ReplayResult a = run_replay(left), b = run_replay(right);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  EXPECT_GT(std::abs(a.samples.back().state[planar::beta]), 1e-3);  // it does turn
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    const auto& sa = a.samples[k].state;
    const auto& sb = b.samples[k].state;
    using namespace planar;
    EXPECT_NEAR(sa[x], sb[x], 1e-7 * std::max(1.0, std::abs(sa[x])));
    EXPECT_NEAR(sa[y], -sb[y], 1e-7 * std::max(1.0, std::abs(sa[y])));
    EXPECT_NEAR(sa[beta], -sb[beta], 1e-7 * std::max(1.0, std::abs(sa[beta])));
    EXPECT_NEAR(sa[theta_l], sb[theta_r], 1e-7 * std::max(1.0, std::abs(sa[theta_l])));
  }
}

TEST(Replay, SlipStartsWhereTheClosedFormReachesTheCapacity) {
  // Torque ramps up from the steady torque at constant speed: the slip time follows from the closed-form
  // N(tau) = N_fail, found by bisection, and the integrator's root finding must locate the same instant.
  ReplayInput in = straight_input(10, 0);
  const PlanarParameters p = planar_parameters(in.vehicle, in.substrate, in.settings);
  const double tss = closed_form(p, 0).steady_torque, rate = 0.4;  // N m/s
  for (auto& m : in.motors) {
    m.mode = MotorCommand::Mode::table;
    m.table = {{0.0, tss}, {10.0, tss + 10 * rate}};
  }
  in.settings.initial_speed = 0.1;
  in.settings.duration = 3;
  double lo = tss, hi = tss + 10 * rate;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (closed_form(p, mid).normal < p.blade_capacity ? lo : hi) = mid;
  }
  const double t_slip = (lo - tss) / rate;
  const ReplayResult r = run_replay(in);
  ASSERT_FALSE(r.events.empty());
  EXPECT_EQ(r.events[0].to, Regime::slip_thrust);
  EXPECT_NEAR(r.events[0].t, t_slip, 1e-6);
}

TEST(Replay, SlipAppearsExactlyAboveTheMaximumPayload) {
  const Vehicle v0 = fixtures::paper_vehicle();
  const Substrate s = fixtures::snow();
  const double m_star = max_payload(v0, s).max_payload;
  for (double f : {0.99999, 1.00001}) {
    ReplayInput in = straight_input(f * m_star, 0);
    in.substrate = s;
    in.motors[0] = in.motors[1] = speed_command(0.2, 10, 0);  // no ramp: start in steady motion
    in.settings.initial_speed = 0.2;
    in.settings.duration = 5;
    const ReplayResult r = run_replay(in);
    if (f < 1)
      EXPECT_TRUE(r.events.empty()) << "slipped below m*";
    else
      EXPECT_FALSE(r.events.empty()) << "held above m*";
  }
}

TEST(Replay, ConvergesAsTolerancesTighten) {
  ReplayInput in = straight_input(10, 0);
  const PlanarParameters p = planar_parameters(in.vehicle, in.substrate, in.settings);
  in.motors[0].torque = 1.05 * closed_form(p, 0).steady_torque;
  in.motors[1].torque = 1.25 * closed_form(p, 0).steady_torque;  // a turn with slip: no closed form
  in.settings.duration = 3;
  std::vector<PlanarState> finals;
  for (double tol : {1e-5, 1e-7, 1e-9, 1e-11}) {
    in.settings.relative_tolerance = tol;
    in.settings.absolute_tolerance = std::max(tol * 1e-2, 1e-12);
    finals.push_back(run_replay(in).samples.back().state);
  }
  const double e1 = (finals[0] - finals[3]).norm(), e2 = (finals[1] - finals[3]).norm(), e3 = (finals[2] - finals[3]).norm();
  EXPECT_LT(e2, e1);
  EXPECT_LT(e3, e2);
  EXPECT_LT(e3, 1e-6 * finals[3].norm());
}

TEST(MotorCommand, DcLineAndTableAndAntiWindup) {
  MotorCommand c;
  c.mode = MotorCommand::Mode::speed;
  c.target_speed = 0.1;
  c.kp = 10;
  c.ki = 0;
  c.torque_limit = 8;
  c.stall_torque = 6;
  c.no_load_speed = 40;
  const double P = 0.05, omega_target = 2 * std::numbers::pi * 0.1 / P;
  // Saturated by the DC line tau_stall (1 - omega / omega_0), not by the torque limit; integrator held.
  const MotorOutput m = motor_torque(c, 1.0, 10.0, 0.0, P);
  EXPECT_DOUBLE_EQ(m.torque, 6 * (1 - 10.0 / 40));
  EXPECT_EQ(m.integrator_rate, 0.0);
  const MotorOutput near = motor_torque(c, 1.0, omega_target - 0.01, 0.0, P);
  EXPECT_NEAR(near.torque, 10 * 0.01, 1e-12);
  EXPECT_NEAR(near.integrator_rate, 0.01, 1e-12);
  MotorCommand t;
  t.mode = MotorCommand::Mode::table;
  t.table = {{0, 1}, {2, 3}};
  EXPECT_DOUBLE_EQ(motor_torque(t, 1.0, 0, 0, P).torque, 2.0);
  EXPECT_DOUBLE_EQ(motor_torque(t, 5.0, 0, 0, P).torque, 3.0);
  EXPECT_EQ(command_breakpoints(t), (std::vector<double>{0, 2}));
}
