#include "screwprop/simulate/replay.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <filesystem>
#include <iostream>
#include <numbers>

#include "../test_support.hpp"
#include "screwprop/config/replay_file.hpp"
#include "screwprop/model/check.hpp"
#include "screwprop/model/payload.hpp"
#include "screwprop/model/steady_state.hpp"
#include "screwprop/model/terramechanics.hpp"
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

// CVodeReInit at every stick/slip switch and every kink of a motor command sets CVODE's counters to zero; the
// replay's counts are totals over all of it, checked against a counter in the right-hand side itself.
TEST(Replay, CountsAreTotalsOverEveryReinitialisation) {
  ReplayInput in = straight_input(10, 0);
  const PlanarParameters p = planar_parameters(in.vehicle, in.substrate, in.settings);
  in.motors[0].torque = 1.05 * closed_form(p, 0).steady_torque;
  in.motors[1].torque = 1.25 * closed_form(p, 0).steady_torque;  // a turn with slip: switches, each a restart
  in.settings.duration = 10;
  const ReplayResult turn = run_replay(in);
  ASSERT_GE(turn.events.size(), 2u);
  EXPECT_EQ(turn.rhs_evaluations, turn.rhs_calls);
  EXPECT_GE(turn.rhs_evaluations, turn.steps);
  EXPECT_GT(turn.steps, 0);
  // A speed command restarts the integration at the end of its ramp (a kink), even without switches.
  ReplayInput ramp = straight_input(10, 0);
  ramp.motors[0] = ramp.motors[1] = speed_command(0.2, 50, 1.0);
  ramp.settings.duration = 3;
  const ReplayResult r = run_replay(ramp);
  EXPECT_EQ(r.rhs_evaluations, r.rhs_calls);
  EXPECT_GE(r.rhs_evaluations, r.steps);
  // The first second alone (before the kink) takes fewer steps than all three.
  ramp.settings.duration = 0.99;
  const ReplayResult head = run_replay(ramp);
  EXPECT_EQ(head.rhs_evaluations, head.rhs_calls);
  EXPECT_LT(head.steps, r.steps);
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
  // The heading controller's speed offset moves the target, and ramps up with it: halfway up a 2 s ramp the
  // target is 0.5 x 2 pi (0.1 + 0.002) / P.
  c.ramp_time = 2;
  const double half = 0.5 * 2 * std::numbers::pi * (0.1 + 0.002) / P;
  const MotorOutput offset = motor_torque(c, 1.0, half - 0.01, 0.0, P, 0.002);
  EXPECT_NEAR(offset.torque, 10 * 0.01, 1e-12);
  EXPECT_NEAR(offset.integrator_rate, 0.01, 1e-12);
  MotorCommand t;
  t.mode = MotorCommand::Mode::table;
  t.table = {{0, 1}, {2, 3}};
  EXPECT_DOUBLE_EQ(motor_torque(t, 1.0, 0, 0, P).torque, 2.0);
  EXPECT_DOUBLE_EQ(motor_torque(t, 5.0, 0, 0, P).torque, 3.0);
  EXPECT_EQ(command_breakpoints(t), (std::vector<double>{0, 2}));
}

// ---------------------------------------------------------------------------------------------------------------
// Yaw stability of the straight run: the linearisation of the closed loop about its steady state.

namespace {
ReplayFile verification_replay(const std::string& substrate, const std::vector<std::string>& sets = {}) {
  return load_replay(std::string(SCREWPROP_SOURCE_DIR) + "/problems/replays/verify_" + substrate + "_optimum.yaml", sets);
}

const char* const kSubstrates[] = {"dry_sand", "sandy_loam", "clayey_soil", "snow"};

// Without heading control: the straight run as the replays had it before (equal speed commands, nothing else).
ReplayInput open_loop(const ReplayFile& rf) {
  ReplayInput in = rf.input;
  in.heading = {};
  return in;
}

// The straight run linearised by hand, independently of planar_rates. In stick each contact point slides along
// its blade tangent, so the friction keeps its direction in the body frame and the contact forces change only
// with the blade forces: with c = cos phi - mu1 sin phi and d = sin phi + mu1 cos phi, the body-frame force of
// drive i is N_i (c, -/+ d) plus constants. The motion splits into
//  * symmetric (both drives alike): J s^2 + kp s + ki = 0, J = I_x + m r^2 d tan(phi) / (2 c) (the effective
//    inertia of ClosedForm above);
//  * antisymmetric, in (beta, beta', dw, dz) with dw = (thL' - thR') / 2, dz = (z_L - z_R) / 2, dN = (N_R - N_L) / 2:
//      I_z beta'' = 2 w c dN                          (yaw, eq 34)
//      m (v' + V beta') = 2 d dN                      (lateral, body frame, eq 15-16)
//      v = -w cot(phi) beta' - r dw                   (the difference of the two no-slip constraints)
//      I_x dw' = dtau + r d dN                        (spin, eq 47-48)
//      dtau = kp de + ki dz,  dz' = de,  de = (2 pi / P) dv - dw, dv = kh (beta - beta_ref) + kd beta'
//    (dv: the heading controller's speed offset, left +dv, right -dv);
//  * the Baumgarte modes of the two constraints, -k, and the four coordinates x, y, thL, thR (zero).
std::vector<std::complex<double>> closed_form_eigenvalues(const PlanarParameters& p, const MotorCommand& m, double speed,
                                                          double kh, double kd) {
  const double c = std::cos(p.pitch_angle) - p.mu_drive * std::sin(p.pitch_angle);
  const double d = std::sin(p.pitch_angle) + p.mu_drive * std::cos(p.pitch_angle);
  const double w = p.half_track, r = p.radius, g = 2 * std::numbers::pi / p.pitch_length;
  const double J = p.spin_inertia + p.mass * r * r * d * std::tan(p.pitch_angle) / (2 * c);
  std::vector<std::complex<double>> out(4, 0.0);  // x, y, thL, thR
  out.push_back(-p.baumgarte);
  out.push_back(-p.baumgarte);
  const std::complex<double> disc = std::sqrt(std::complex<double>(m.kp * m.kp - 4 * J * m.ki));
  out.push_back((-m.kp + disc) / (2 * J));
  out.push_back((-m.kp - disc) / (2 * J));
  // Eliminate dN = I_z beta'' / (2 w c): M (beta'', dw')^T = (m V beta', dtau)^T.
  Eigen::Matrix2d M;
  M << p.mass * w / std::tan(p.pitch_angle) + d * p.yaw_inertia / (w * c), p.mass * r,  //
      -r * d * p.yaw_inertia / (2 * w * c), p.spin_inertia;
  const Eigen::Matrix2d Mi = M.inverse();
  const Eigen::RowVector4d de(g * kh, g * kd, -1, 0);
  Eigen::Matrix<double, 2, 4> forcing;
  forcing.row(0) << 0, p.mass * speed, 0, 0;
  forcing.row(1) = m.kp * de + m.ki * Eigen::RowVector4d(0, 0, 0, 1);
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  A(0, 1) = 1;
  A.middleRows<2>(1) = Mi * forcing;
  A.row(3) = de;
  const Eigen::Vector4cd ev = A.eigenvalues();
  for (int k = 0; k < 4; ++k) out.push_back(ev[k]);
  return out;
}

// Each expected eigenvalue has its own match among the computed ones.
void expect_same_spectrum(const Linearization::Eigenvalues& got, std::vector<std::complex<double>> want, double tol,
                          const std::string& what) {
  ASSERT_EQ(static_cast<int>(want.size()), got.size()) << what;
  std::vector<bool> used(want.size(), false);
  for (int k = 0; k < got.size(); ++k) {
    int best = -1;
    for (std::size_t j = 0; j < want.size(); ++j)
      if (!used[j] && (best < 0 || std::abs(want[j] - got[k]) < std::abs(want[best] - got[k]))) best = static_cast<int>(j);
    used[best] = true;
    EXPECT_NEAR(std::abs(want[best] - got[k]), 0.0, tol * std::max(1.0, std::abs(want[best])))
        << what << ": eigenvalue " << got[k] << " against the closed form " << want[best];
  }
}

std::string spectrum(const Linearization::Eigenvalues& ev) {
  std::string out;
  for (int k = 0; k < ev.size(); ++k)
    out += std::abs(ev[k].imag()) > 1e-9 ? fmt::format(" {:.6g}{:+.6g}i", ev[k].real(), ev[k].imag())
                                         : fmt::format(" {:.6g}", ev[k].real());
  return out;
}
}  // namespace

TEST(YawStability, JacobianEigenvaluesMatchTheClosedFormAtTheVerificationOptima) {
  for (const char* sub : kSubstrates) {
    const ReplayInput in = open_loop(verification_replay(sub));
    const Linearization lin = linearize_straight(in);
    const PlanarParameters p = planar_parameters(in.vehicle, in.substrate, in.settings);
    const double speed = lin.state[planar::x_rate];
    std::cout << fmt::format("{:12s} no heading control:{}\n", sub, spectrum(lin.eigenvalues));
    expect_same_spectrum(lin.eigenvalues, closed_form_eigenvalues(p, in.motors[0], speed, 0, 0), 1e-7, sub);
    // One unstable eigenvalue, the yaw mode: beta grows by exp(50 lambda) every 50 s.
    EXPECT_GT(lin.eigenvalues[0].real(), 0.1) << sub;
    EXPECT_EQ(lin.eigenvalues[0].imag(), 0.0) << sub;
    EXPECT_LT(lin.eigenvalues[1].real(), 1e-7) << sub;
    std::cout << fmt::format("{:12s} growth rate {:.6f} 1/s: x {:.0f} per 50 s\n", sub, lin.eigenvalues[0].real(),
                             std::exp(50 * lin.eigenvalues[0].real()));
  }
}

TEST(YawStability, TheUnstableModeIsPhysicalNotNumerical) {
  // The growth rate does not move with the friction regularisation or the Baumgarte gain (numerical choices),
  // and it is the Chaplygin-sleigh rate of docs/replay.md in the limit of stiff speed control:
  // lambda = m V a / (m a^2 + I_z (1 + mu1 cot phi) / (1 - mu1 tan phi)), a = w cot phi.
  for (const char* sub : kSubstrates) {
    const double lambda = linearize_straight(open_loop(verification_replay(sub))).eigenvalues[0].real();
    for (const auto& set : {std::vector<std::string>{"friction_speed=1e-5 m/s", "baumgarte=3"},
                            std::vector<std::string>{"friction_speed=1e-9 m/s", "baumgarte=300"}})
      EXPECT_NEAR(linearize_straight(open_loop(verification_replay(sub, set))).eigenvalues[0].real(), lambda, 1e-7 * lambda)
          << sub << " " << set[0];
    ReplayInput stiff = open_loop(verification_replay(sub));
    const PlanarParameters p = planar_parameters(stiff.vehicle, stiff.substrate, stiff.settings);
    const double phi = p.pitch_angle, mu = p.mu_drive, a = p.half_track / std::tan(phi), V = stiff.motors[0].target_speed;
    const double sleigh = p.mass * V * a / (p.mass * a * a + p.yaw_inertia * (1 + mu / std::tan(phi)) / (1 - mu * std::tan(phi)));
    EXPECT_NEAR(lambda, sleigh, 1e-3 * sleigh) << sub;  // at the replays' kp = 0.5 N m s already
    double last = std::abs(lambda - sleigh);
    for (double kp : {50.0, 500.0, 5000.0}) {
      stiff.motors[0].kp = stiff.motors[1].kp = kp;
      const double err = std::abs(linearize_straight(stiff).eigenvalues[0].real() - sleigh);
      EXPECT_LT(err, 0.5 * last) << sub << " kp " << kp;
      last = err;
    }
    EXPECT_LT(last, 1e-6 * sleigh) << sub;  // at kp = 5000 N m s
  }
}

TEST(YawStability, TheReplayGrowsAtTheLinearRate) {
  // The nonlinear replay of the snow optimum, seeded with a 1e-9 relative speed difference, against the eigenvalue.
  ReplayInput in = open_loop(verification_replay("snow", {"duration=100 s", "output_interval=10 s"}));
  const double lambda = linearize_straight(in).eigenvalues[0].real();
  in.motors[0].target_speed *= 1 + 1e-9;
  const ReplayResult r = run_replay(in);
  ASSERT_EQ(r.samples.size(), 11u);
  for (int k = 7; k < 10; ++k) {
    const double ratio = r.samples[k + 1].state[planar::beta] / r.samples[k].state[planar::beta];
    std::cout << fmt::format("t = {:.0f} s: beta = {:.6g} rad, growth over 10 s {:.6f} (exp(10 lambda) = {:.6f})\n",
                             r.samples[k + 1].t, r.samples[k + 1].state[planar::beta], ratio, std::exp(10 * lambda));
    EXPECT_NEAR(ratio, std::exp(10 * lambda), 1e-3 * std::exp(10 * lambda));
  }
}

TEST(YawStability, HeadingControlMakesTheStraightRunStable) {
  // The verification optima hold beta = 0 with heading: {kp: 0.5 m/s, kd: 0.1 m}. Every eigenvalue but the five
  // zeros (x, y, thL, thR and the lateral-momentum integral of docs/replay.md) is then negative.
  for (const char* sub : kSubstrates) {
    const ReplayInput in = verification_replay(sub).input;
    ASSERT_TRUE(in.heading.enabled) << sub;
    const Linearization lin = linearize_straight(in);
    const PlanarParameters p = planar_parameters(in.vehicle, in.substrate, in.settings);
    std::cout << fmt::format("{:12s} heading kp {} m/s, kd {} m:{}\n", sub, in.heading.kp, in.heading.kd, spectrum(lin.eigenvalues));
    expect_same_spectrum(lin.eigenvalues,
                         closed_form_eigenvalues(p, in.motors[0], lin.state[planar::x_rate], in.heading.kp, in.heading.kd),
                         1e-7, sub);
    int zeros = 0;
    for (int k = 0; k < lin.eigenvalues.size(); ++k) {
      if (std::abs(lin.eigenvalues[k]) < 1e-7)
        ++zeros;
      else
        EXPECT_LT(lin.eigenvalues[k].real(), -1.0) << sub << ": " << lin.eigenvalues[k];
    }
    EXPECT_EQ(zeros, 5) << sub;
  }
}

TEST(YawStability, ThousandSecondsStraightStayInStickAtBetaZero) {
  // The verification optima on all four substrates for 1000 s, sampled every 10 s.
  for (const char* sub : kSubstrates) {
    const ReplayFile rf = verification_replay(sub, {"duration=1000 s", "output_interval=10 s"});
    const ReplayResult r = run_replay(rf.input);
    ASSERT_EQ(r.samples.size(), 101u) << sub;
    EXPECT_TRUE(r.events.empty()) << sub;
    double worst = 0;
    for (const auto& s : r.samples) {
      EXPECT_EQ(s.regime[0], Regime::stick) << sub << " t = " << s.t;
      EXPECT_EQ(s.regime[1], Regime::stick) << sub << " t = " << s.t;
      worst = std::max(worst, std::abs(s.state[planar::beta]));
    }
    EXPECT_LT(worst, 1e-6) << sub;
    const Verification v = verify(r, rf.expect, true);
    EXPECT_TRUE(v.passed) << sub << ": " << (v.reasons.empty() ? "" : v.reasons[0]);
    std::cout << fmt::format("{:12s} 1000 s: max |beta| {:.3g} rad, {} steps\n", sub, worst, r.steps);
  }
}

TEST(YawStability, HeadingControlTurnsToItsReference) {
  // A 5 deg reference from rest: the rover settles on a constant heading in stick. Under a PD law the speed
  // integrators settle at zero error, so the drives keep the speed difference the heading error commands,
  // w_L - w_R = 2 (2 pi / P) kp (beta - beta_ref), and the rover crabs sideways at v = -r (w_L - w_R) / 2 (the
  // difference of the no-slip constraints at beta' = 0): the offset of a PD law that docs/replay.md explains.
  ReplayFile rf = verification_replay("snow", {"duration=60 s", "output_interval=5 s", "heading.reference=5 deg"});
  const ReplayResult r = run_replay(rf.input);
  const PlanarParameters& p = r.parameters;
  const HeadingControl& h = rf.input.heading;
  EXPECT_TRUE(r.events.empty());
  const PlanarState& s = r.samples.back().state;
  const double beta = s[planar::beta], wl = s[planar::theta_l_rate], wr = s[planar::theta_r_rate];
  EXPECT_NEAR(beta, h.reference, 0.05 * h.reference);
  EXPECT_LT(std::abs(s[planar::beta_rate]), 1e-10);
  EXPECT_NEAR(wl - wr, 2 * (2 * std::numbers::pi / p.pitch_length) * h.kp * (beta - h.reference), 1e-9);
  const double v = -s[planar::x_rate] * std::sin(beta) + s[planar::y_rate] * std::cos(beta);
  EXPECT_NEAR(v, -p.radius * (wl - wr) / 2, 1e-9);
  const Verification ver = verify(r, Expectation::stick, true);
  EXPECT_TRUE(ver.passed) << (ver.reasons.empty() ? "" : ver.reasons[0]);
}

TEST(YawStability, HeadingKeysOfTheReplayFile) {
  const HeadingControl h = verification_replay("snow", {"heading.reference=-2 deg", "heading.kd=0.3 m"}).input.heading;
  EXPECT_TRUE(h.enabled);
  EXPECT_DOUBLE_EQ(h.kp, 0.5);
  EXPECT_DOUBLE_EQ(h.kd, 0.3);
  EXPECT_NEAR(h.reference, -2 * std::numbers::pi / 180, 1e-15);
  EXPECT_DOUBLE_EQ(heading_speed_offset(h, 0.01, 0.002), 0.5 * (0.01 - h.reference) + 0.3 * 0.002);
  EXPECT_EQ(heading_speed_offset(HeadingControl{}, 0.01, 0.002), 0.0);  // off
  EXPECT_FALSE(load_replay(std::string(SCREWPROP_SOURCE_DIR) + "/problems/replays/verify_snow_turn.yaml").input.heading.enabled);
  EXPECT_THROW(verification_replay("snow", {"heading.kp=1 N m"}), ConfigError);  // not a speed
  EXPECT_THROW(verification_replay("snow", {"heading.gain=1 m/s"}), ConfigError);  // no such key
  EXPECT_THROW(verification_replay("snow", {"motors.both.mode=constant", "motors.both.torque=4 N m"}), ConfigError);
}

// ---------------------------------------------------------------------------------------------------------------
// The first sample: the start from rest, computed as the start-up decision sees it.

TEST(Replay, TheFirstSampleShowsTheStartNotTheFrictionlessRest) {
  // The snow optimum starts from rest under its steady feedforward torque. The t = 0 sample takes the contact
  // forces of the motion about to start (a creep of 1000 friction_speed along the screw): kinetic friction scaled
  // by the regularisation c / sqrt(c^2 + eps^2) at the creep's contact speed c = 1000 eps / cos(phi), so that
  // ClosedForm at that friction and the torque tau = r mu1 W / (cos phi - mu1 sin phi) gives N (a hair above
  // spec §3's steady N, as the regularised friction is a hair weaker than Coulomb's).
  const ReplayFile rf = verification_replay("snow");  // 30 s: steady at the end
  const ReplayResult r = run_replay(rf.input);
  const ReplaySample& s0 = r.samples.front();
  ASSERT_EQ(s0.t, 0.0);
  PlanarParameters p = r.parameters;
  const double tau = closed_form(p, 0).steady_torque;
  EXPECT_NEAR(s0.torque[0], tau, 1e-12 * tau);
  const double creep = 1e3 * p.friction_speed / std::cos(p.pitch_angle);
  p.mu_drive *= creep / std::sqrt(creep * creep + p.friction_speed * p.friction_speed);
  const double normal = closed_form(p, tau).normal;
  const SteadyState ss = steady_state(p.mass, p.pitch_angle, p.radius, p.pitch_length, rf.input.vehicle.contact.mu_drive);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(s0.regime[i], Regime::stick);
    EXPECT_NEAR(s0.normal[i], normal, 1e-9 * normal);
    EXPECT_NEAR(s0.normal[i], ss.normal_force, 1e-5 * ss.normal_force);
    EXPECT_LT(s0.utilization[i], 1.0);
    EXPECT_NEAR(s0.utilization[i], r.samples.back().utilization[i], 1e-5);  // = the steady U at the end
  }
}

TEST(Replay, UtilisationIsAtMostOneInEveryStickSampleOfTheReplays) {
  // Every problems/replays/verify_*.yaml, t = 0 included: a drive the substrate does not hold is not in stick.
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(SCREWPROP_SOURCE_DIR) + "/problems/replays")) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("verify_", 0) != 0 || entry.path().extension() != ".yaml") continue;
    ++files;
    const ReplayResult r = run_replay(load_replay(entry.path().string()).input);
    int stick = 0;
    for (const auto& s : r.samples)
      for (int i = 0; i < 2; ++i)
        if (s.regime[i] == Regime::stick) {
          ++stick;
          EXPECT_LE(s.utilization[i], 1.0) << name << " t = " << s.t << " drive " << i;
        }
    if (name.find("optimum") != std::string::npos) EXPECT_EQ(stick, 2 * static_cast<int>(r.samples.size())) << name;
  }
  EXPECT_EQ(files, 20);  // 16 of the paper model, 4 of the smooth slip law (no stick samples)
}

TEST(YawStability, AMillionSecondsStraightAreCheap) {
  // 1e6 s of the verification optima, sampled every 1e4 s: in stick, beta at roundoff, and few steps (the
  // Jacobian's increments keep the Newton iteration converging when beta and y sit at roundoff level).
  for (const char* sub : kSubstrates) {
    const ReplayFile rf = verification_replay(sub, {"duration=1e6 s", "output_interval=1e4 s"});
    const ReplayResult r = run_replay(rf.input);
    EXPECT_TRUE(r.events.empty()) << sub;
    double worst = 0;
    for (const auto& s : r.samples) worst = std::max(worst, std::abs(s.state[planar::beta]));
    EXPECT_LT(worst, 1e-6) << sub;
    EXPECT_LT(r.steps, 100000) << sub;
    EXPECT_TRUE(verify(r, rf.expect, true).passed) << sub;
    std::cout << fmt::format("{:12s} 1e6 s: max |beta| {:.3g} rad, {} steps\n", sub, worst, r.steps);
  }
}

// ---------------------------------------------------------------------------------------------------------------
// The smooth slip law of model.traction = janosi (docs/replay.md "Smooth slip"; docs/model.md §9.4, §9.6).

namespace {
// The paper's rover with the whole terramechanics tier on, on the tier's dry sand, towing 5 N.
Vehicle tier_vehicle(double payload) {
  Vehicle v = fixtures::paper_vehicle(payload);
  v.options.sinkage = SinkageModel::bekker;
  v.options.bearing_check = BearingCheck::on;
  v.options.motion_resistance = MotionResistance::compaction;
  v.options.traction = TractionModel::janosi;
  v.rover.drawbar_pull = 5;
  return v;
}

ReplayFile terramechanics_replay(const std::string& substrate, const std::vector<std::string>& sets = {}) {
  return load_replay(std::string(SCREWPROP_SOURCE_DIR) + "/problems/replays/verify_" + substrate + "_terramechanics.yaml",
                     sets);
}
}  // namespace

TEST(SmoothSlip, ForcesFollowTheSlipLawInAStraightLine) {
  // At any straight state (u, theta') the accelerations are explicit: x'' = (2 F(i) - 2 R_c - DP) / m with
  // i = 1 - u / (P theta' / 2 pi), and I_x theta'' = tau - r (N sin phi + mu1 (W + N) cos phi) with N of §9.3 at
  // T = F(i) (eq 50 with that N).
  const Vehicle v = tier_vehicle(10);
  const Substrate sub = fixtures::tier_substrates()[0];
  const PlanarParameters p = planar_parameters(v, sub, ReplaySettings{});
  ASSERT_TRUE(p.smooth_slip);
  const CheckResult cr = check_design(v, sub);
  EXPECT_DOUBLE_EQ(p.sinkage, cr.tier->sinkage);
  EXPECT_DOUBLE_EQ(p.thrust_max, cr.tier->gross_thrust_max);
  EXPECT_DOUBLE_EQ(p.resistance, cr.tier->compaction_resistance);
  EXPECT_GT(p.resistance, 0);
  const double omega = 20, V = p.pitch_length * omega / (2 * std::numbers::pi), tau = 1.3;
  for (double slip : {0.3, 0.01, 1e-4, -0.02}) {
    PlanarState s = PlanarState::Zero();
    s[planar::x_rate] = (1 - slip) * V;
    s[planar::theta_l_rate] = s[planar::theta_r_rate] = omega;
    const PlanarRates r = planar_rates(p, s, {Regime::smooth, Regime::smooth}, {tau, tau});
    const double F = (slip < 0 ? -1 : 1) * janosi_thrust(std::abs(slip), p.thrust_max, p.shear_modulus, p.length);
    double N = normal_force_with_thrust(F, p.drive_load, p.pitch_angle, p.mu_drive);
    const double sp = std::sin(p.pitch_angle), cp = std::cos(p.pitch_angle);
    if (N < 0) N = (F + p.mu_drive * p.drive_load * sp) / (cp + p.mu_drive * sp);  // the blades' back faces
    const double reaction = p.radius * (N * sp + p.mu_drive * (p.drive_load + std::abs(N)) * cp);
    const double spin = (tau - reaction) / p.spin_inertia;
    if (N >= 0) EXPECT_NEAR(reaction, motor_torque_with_thrust(N, p.drive_load, p.pitch_angle, p.radius, p.mu_drive), 1e-12);
    const double scale = std::max(std::abs(F), p.resistance) / p.mass;
    EXPECT_NEAR(r.slip[0], slip, 1e-12);
    EXPECT_NEAR(r.thrust[0], F, 1e-9 * std::abs(F));
    EXPECT_NEAR(r.normal[0], N, 1e-9 * std::abs(N));
    EXPECT_NEAR(r.state_rate[planar::x_rate], (2 * F - 2 * p.resistance - p.drawbar_pull) / p.mass, 1e-9 * scale) << slip;
    EXPECT_NEAR(r.state_rate[planar::theta_l_rate], spin, 1e-9 * std::abs(tau / p.spin_inertia)) << slip;
    EXPECT_NEAR(r.state_rate[planar::theta_r_rate], r.state_rate[planar::theta_l_rate], 1e-12 * std::abs(spin));
    EXPECT_NEAR(r.state_rate[planar::beta_rate], 0, 1e-12);
    EXPECT_NEAR(r.state_rate[planar::y_rate], 0, 1e-12);
    // Every power is accounted for: slip loss F i V per drive, resistance R_c u per drive plus DP u.
    EXPECT_NEAR(r.slip_power, 2 * F * slip * V, 1e-10 * std::abs(F * V));
    EXPECT_NEAR(r.resistance_power, (2 * p.resistance + p.drawbar_pull) * (1 - slip) * V, 1e-9);
    EXPECT_NEAR(r.blade_power, 0, 1e-9);
  }
}

TEST(SmoothSlip, RegularisedAtZeroSpin) {
  const PlanarParameters p = planar_parameters(tier_vehicle(10), fixtures::tier_substrates()[0], ReplaySettings{});
  PlanarState s = PlanarState::Zero();
  PlanarRates r = planar_rates(p, s, {Regime::smooth, Regime::smooth}, {0, 0});
  EXPECT_EQ(r.slip[0], 0.0);  // at rest: no slip, no thrust, no resistance
  EXPECT_EQ(r.thrust[0], 0.0);
  EXPECT_EQ(r.state_rate[planar::x_rate], 0.0);
  s[planar::x_rate] = 0.01;  // coasting on stopped drives: a full skid, the soil brakes with -F_max
  r = planar_rates(p, s, {Regime::smooth, Regime::smooth}, {0, 0});
  EXPECT_LT(r.slip[0], -1e4);
  EXPECT_NEAR(r.thrust[0], -p.thrust_max, 1e-3 * p.thrust_max);
  EXPECT_NEAR(r.state_rate[planar::x_rate], (2 * r.thrust[0] - 2 * p.resistance - p.drawbar_pull) / p.mass, 1e-9);
  // Well above the regularisation scale the slip is the exact one: 1 - u / V to eps^2 / 2 V^2.
  s[planar::theta_l_rate] = s[planar::theta_r_rate] = 1e-3;  // V ~ 2e-6 m/s, 20 eps
  r = planar_rates(p, s, {Regime::smooth, Regime::smooth}, {0, 0});
  const double V = p.pitch_length * 1e-3 / (2 * std::numbers::pi);
  EXPECT_NEAR(r.slip[0], 1 - 0.01 / V, 2e-3 * std::abs(1 - 0.01 / V));
  // The smooth normal force is continuous where the blades' back faces take over (N = 0).
  const double sp = std::sin(p.pitch_angle), F0 = -p.mu_drive * p.drive_load * sp;
  EXPECT_NEAR(smooth_normal_force(p, F0 * (1 + 1e-12), sp), 0, 1e-9);
  EXPECT_NEAR(smooth_normal_force(p, F0 * (1 - 1e-12), sp), 0, 1e-9);
  EXPECT_LT(smooth_normal_force(p, 2 * F0, sp), 0);
  EXPECT_NEAR(smooth_normal_force(p, 3.0, sp), normal_force_with_thrust(3.0, p.drive_load, p.pitch_angle, p.mu_drive), 1e-12);
}

TEST(SmoothSlip, VerificationReplaysReachTheOperatingSlipSpeedAndTorque) {
  // problems/replays/verify_*_terramechanics.yaml: the smooth slip law reaches docs/model.md §9.4's i0, N, tau and
  // (1 - i0) P omega / 2 pi to 1e-6 relative, with no events and the energy balance (slip work included) closed.
  for (const char* sub : kSubstrates) {
    const ReplayFile rf = terramechanics_replay(sub);
    const ReplayResult r = run_replay(rf.input);
    const Verification v = verify(r, rf.expect, true);
    EXPECT_EQ(rf.expect, Expectation::stick) << sub;
    EXPECT_TRUE(v.passed) << sub << ": " << (v.reasons.empty() ? "" : v.reasons[0]);
    EXPECT_TRUE(r.events.empty()) << sub;
    ASSERT_TRUE(r.smooth_steady && v.slip_error && v.speed_error && v.torque_error) << sub;
    const CheckResult cr = check_design(rf.input.vehicle, rf.input.substrate);
    EXPECT_DOUBLE_EQ(*v.slip_closed, cr.tier->slip) << sub;
    EXPECT_DOUBLE_EQ(*v.torque_closed, cr.steady.motor_torque) << sub;
    EXPECT_GT(*v.slip_closed, 0) << sub;  // the drawbar pull and R_c need thrust, so the drives slip
    EXPECT_LT(*v.slip_error, 1e-6) << sub;
    EXPECT_LT(*v.speed_error, 1e-6) << sub;
    EXPECT_LT(*v.torque_error, 1e-6) << sub;
    EXPECT_LT(*v.normal_force_error, 1e-6) << sub;
    EXPECT_LT(v.energy_residual, 1e-6) << sub;
    EXPECT_GT(r.samples.back().slip_work, 0) << sub;
    EXPECT_GT(r.samples.back().resistance_work, 0) << sub;
    EXPECT_LT(v.peak_utilization, 1) << sub;
    for (const auto& s : r.samples) EXPECT_EQ(s.regime[0], Regime::smooth);
    std::cout << fmt::format("{:12s} i0 {:.9g}: slip err {:.3g}, speed err {:.3g}, torque err {:.3g}, N err {:.3g}, "
                             "energy {:.3g}, {} steps\n",
                             sub, *v.slip_closed, *v.slip_error, *v.speed_error, *v.torque_error, *v.normal_force_error,
                             v.energy_residual, r.steps);
  }
}

TEST(SmoothSlip, EnergyBalanceClosesInATurn) {
  // Different speed commands: the contact points slide sideways too (blade work), the drives slip differently.
  const ReplayFile rf = terramechanics_replay("dry_sand", {"duration=10 s"});
  ReplayInput in = rf.input;
  in.heading = {};
  in.motors[1].target_speed *= 1.2;
  const ReplayResult r = run_replay(in);
  const Verification v = verify(r, Expectation::any, false);
  EXPECT_TRUE(v.passed) << (v.reasons.empty() ? "" : v.reasons[0]);
  EXPECT_LT(v.energy_residual, 1e-6);
  EXPECT_GT(std::abs(r.samples.back().state[planar::beta]), 1e-3);  // it turns
  EXPECT_NE(r.samples.back().slip[0], r.samples.back().slip[1]);
}

TEST(SmoothSlip, NoSlipTractionIgnoresTheSlipLaw) {
  // The paper's traction: no smooth-slip field is read, the replay is the stick/slip model.
  Vehicle v = tier_vehicle(10);
  v.options.traction = TractionModel::no_slip;
  const PlanarParameters p = planar_parameters(v, fixtures::tier_substrates()[0], ReplaySettings{});
  EXPECT_FALSE(p.smooth_slip);
  EXPECT_EQ(p.resistance, 0.0);
  EXPECT_EQ(p.thrust_max, 0.0);
}

TEST(SmoothSlip, LinearisedStraightRunIsStableWithHeadingControl) {
  // The slip is taken from the no-slip constraint's violation v . n (docs/replay.md "Smooth slip"): with the
  // forward speed alone the leading eigenvalue was +0.216 1/s on dry sand (a sideways drift). Five eigenvalues are
  // zero to the central differences' noise (~1e-6: the positions x, y, theta_L, theta_R, which no force depends on,
  // and one more); every other one decays at least as fast as the heading mode (about -1.3 1/s).
  for (const char* sub : kSubstrates) {
    const Linearization lin = linearize_straight(terramechanics_replay(sub).input);
    std::cout << fmt::format("{:12s} smooth slip, heading control:{}\n", sub, spectrum(lin.eigenvalues));
    EXPECT_LT(lin.eigenvalues[0].real(), 1e-4) << sub;
    EXPECT_LT(lin.eigenvalues[5].real(), -1.0) << sub;
  }
}

// The motion report says whether the design did what it was told, apart from the model's verification: the
// snow launch reaches its 0.3 m/s; with a 1 N m motor it never moves, though the model still verifies (energy
// balance, no expectation broken), and the report says so.
TEST(Replay, MotionReportSeparatesTheDesignFromTheModel) {
  const std::string file = std::string(SCREWPROP_SOURCE_DIR) + "/problems/replays/verify_snow_launch.yaml";
  const ReplayFile ok_file = load_replay(file, {});
  const ReplayResult ok = run_replay(ok_file.input);
  const MotionReport m = motion_report(ok, ok_file.input.motors);
  ASSERT_TRUE(m.commanded_speed);
  EXPECT_TRUE(m.reached);
  ASSERT_TRUE(m.time_to_speed);
  EXPECT_GT(*m.time_to_speed, 0);
  EXPECT_LT(*m.time_to_speed, ok_file.input.settings.duration);
  EXPECT_NEAR(m.final_speed, *m.commanded_speed, 0.01 * *m.commanded_speed);
  // The path of a straight run is the distance along x.
  EXPECT_NEAR(m.distance, ok.samples.back().state[planar::x] - ok.samples.front().state[planar::x], 1e-9 + 1e-9 * m.distance);

  const ReplayFile weak_file = load_replay(file, {"motors.both.torque_limit=1 N m"});
  const ReplayResult weak = run_replay(weak_file.input);
  const MotionReport w = motion_report(weak, weak_file.input.motors);
  EXPECT_FALSE(w.reached);
  EXPECT_FALSE(w.time_to_speed);
  EXPECT_GT(w.torque_limited_fraction, 0.9);
  EXPECT_LT(w.final_speed, 0.1 * *w.commanded_speed);
}
