#include "screwprop/simulate/replay.hpp"

#include <cvode/cvode.h>
#include <fmt/format.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>

#include "screwprop/model/check.hpp"
#include "screwprop/model/payload.hpp"
#include "screwprop/model/steady_state.hpp"

namespace screwprop {

namespace {
// CVODE's state vector: the ten mechanical states (planar::Index), the PI integrators of the two speed
// controllers (kIntegrator + drive), then the cumulative motor work, friction work and blade work; the smooth soil
// law (model.traction = janosi) adds the soil's slip work and the work against R_c and the drawbar pull. The paper's
// model keeps its kStates states (CVODE's error norm averages over them: its runs stay as they were).
enum StateIndex : int {
  kIntegrator = PlanarState::RowsAtCompileTime,
  kMotorWork = kIntegrator + 2,
  kFrictionWork,
  kBladeWork,
  kStates,
  kSlipWork = kStates,
  kResistanceWork,
  kSmoothStates
};
constexpr int kRoots = 4;  // two per drive
int state_count(const PlanarParameters& p) { return p.smooth_slip ? kSmoothStates : kStates; }

struct Integration {
  const ReplayInput* in;
  PlanarParameters p;
  std::array<Regime, 2> regime{Regime::stick, Regime::stick};
  std::exception_ptr error;
  void* cvode = nullptr;  ///< for the error weights and the step in jacobian()
  long rhs_calls = 0;     ///< every call of rhs(), the cross-check of CVODE's statistics (ReplayResult::rhs_calls)
};

PlanarState mechanical(const double* y) { return Eigen::Map<const PlanarState>(y); }

std::array<double, 2> torques(const Integration& c, double t, const double* y, std::array<double, 2>* rates);

// The planar model at state y under `regime`, with the motor torques of y. `motion`, when given, stands in for
// y's mechanical state in the contact forces: the start from rest (see run_replay).
PlanarRates evaluate(const Integration& c, double t, const double* y, const std::array<Regime, 2>& regime,
                     const PlanarState* motion = nullptr) {
  return planar_rates(c.p, motion ? *motion : mechanical(y), regime, torques(c, t, y, nullptr));
}

std::array<double, 2> torques(const Integration& c, double t, const double* y, std::array<double, 2>* rates) {
  std::array<double, 2> tau{};
  const double dv = heading_speed_offset(c.in->heading, y[planar::beta], y[planar::beta_rate]);
  for (int i = 0; i < 2; ++i) {
    const MotorOutput m = motor_torque(c.in->motors[i], t, y[planar::theta_rate(i)], y[kIntegrator + i],
                                       c.p.pitch_length, i == 0 ? dv : -dv);
    tau[i] = m.torque;
    if (rates) (*rates)[i] = m.integrator_rate;
  }
  return tau;
}

// The right-hand side of all kStates states: the planar model closed by the motor commands.
void closed_loop(const Integration& c, double t, const double* y, double* yd) {
  std::array<double, 2> irate{};
  const auto tau = torques(c, t, y, &irate);
  const PlanarRates r = planar_rates(c.p, mechanical(y), c.regime, tau);
  for (int k = 0; k < PlanarState::RowsAtCompileTime; ++k) yd[k] = r.state_rate[k];
  yd[kIntegrator + 0] = irate[0];
  yd[kIntegrator + 1] = irate[1];
  yd[kMotorWork] = tau[0] * y[planar::theta_l_rate] + tau[1] * y[planar::theta_r_rate];
  yd[kFrictionWork] = r.friction_power;
  yd[kBladeWork] = r.blade_power;
  if (c.p.smooth_slip) {
    yd[kSlipWork] = r.slip_power;
    yd[kResistanceWork] = r.resistance_power;
  }
}

int rhs(sunrealtype t, N_Vector yv, N_Vector ydot, void* data) {
  auto& c = *static_cast<Integration*>(data);
  ++c.rhs_calls;
  try {
    closed_loop(c, t, N_VGetArrayPointer(yv), N_VGetArrayPointer(ydot));
    return 0;
  } catch (...) {
    c.error = std::current_exception();
    return -1;  // unrecoverable: CVODE stops
  }
}

// The Jacobian of rhs: CVODE's own difference quotients (cvLsDenseDQJac) with a floor on the increment. CVODE
// takes a state's increment from sqrt(eps) |y_j| or, for a state near zero, from its error weight, i.e. from the
// absolute tolerance: on a long straight run beta, y, their rates and the PI integrators sit at roundoff level,
// their increments fall to 1e-20 and below, the columns become roundoff noise, and the Newton iteration fails
// over and over (steps of 0.01 s, and a 1e6 s replay that takes hours). The floor: 1e-4 friction_speed for the
// rates (the regularised friction bends on the scale friction_speed where a contact point is nearly at rest),
// sqrt(eps) for the other states (SI units).
int jacobian(sunrealtype t, N_Vector yv, N_Vector fy, SUNMatrix J, void* data, N_Vector tmp, N_Vector, N_Vector) {
  auto& c = *static_cast<Integration*>(data);
  try {
    const int n = state_count(c.p);
    std::array<double, kSmoothStates> y{}, f{};
    std::copy_n(N_VGetArrayPointer(yv), n, y.begin());
    const double* f0 = N_VGetArrayPointer(fy);
    // CVODE's increment (cvLsDenseDQJac): max(sqrt(eps) |y_j|, 1000 |h| eps N ||f||_wrms / ewt_j) ...
    double h = 0;
    CVodeGetCurrentStep(c.cvode, &h);
    CVodeGetErrWeights(c.cvode, tmp);
    const double* ewt = N_VGetArrayPointer(tmp);
    double fnorm = 0;
    for (int k = 0; k < n; ++k) fnorm += (f0[k] * ewt[k]) * (f0[k] * ewt[k]);
    fnorm = std::sqrt(fnorm / static_cast<double>(n));
    constexpr double eps = std::numeric_limits<double>::epsilon();
    const double sqrt_eps = std::sqrt(eps), min_inc = fnorm > 0 ? 1000 * std::abs(h) * eps * static_cast<double>(n) * fnorm : 1.0;
    for (int j = 0; j < n; ++j) {
      // ... and the floor.
      const bool rate = j >= planar::kCoordinates && j < PlanarState::RowsAtCompileTime;
      const double floor = rate ? 1e-4 * c.p.friction_speed : sqrt_eps;
      const double yj = y[j], inc = std::max({sqrt_eps * std::abs(yj), min_inc / ewt[j], floor});
      y[j] = yj + inc;
      closed_loop(c, t, y.data(), f.data());
      y[j] = yj;
      double* col = SUNDenseMatrix_Column(J, j);
      for (int k = 0; k < n; ++k) col[k] = (f[k] - f0[k]) / inc;
    }
    return 0;
  } catch (...) {
    c.error = std::current_exception();
    return -1;
  }
}

// Per drive: in stick, N - N_fail (rises through 0: thrust failure) and N (falls through 0: the rover
// overruns); in slip, v.n (returns to 0: the drive grips again) and a constant.
int roots(sunrealtype t, N_Vector yv, sunrealtype* g, void* data) {
  auto& c = *static_cast<Integration*>(data);
  try {
    const double* y = N_VGetArrayPointer(yv);
    const PlanarRates r = evaluate(c, t, y, c.regime);
    for (int i = 0; i < 2; ++i) {
      if (c.regime[i] == Regime::stick) {
        g[2 * i] = r.normal[i] - c.p.blade_capacity;
        g[2 * i + 1] = r.normal[i];
      } else {
        g[2 * i] = r.constraint[i];
        g[2 * i + 1] = 1;
      }
    }
    return 0;
  } catch (...) {
    c.error = std::current_exception();
    return -1;
  }
}

// The regime a drive takes at a switch, checked so that a new regime is consistent (no immediate re-switch).
Regime settle(Integration& c, double t, const double* y, int i, bool at_root, const PlanarState* motion = nullptr) {
  std::array<Regime, 2> trial = c.regime;
  trial[i] = Regime::stick;
  const PlanarRates r = evaluate(c, t, y, trial, motion);
  // At a root the crossing is located to the root tolerance, so compare with a relative margin.
  const double margin = at_root ? 1e-9 * std::max(1.0, c.p.blade_capacity) : 0.0;
  if (r.normal[i] >= c.p.blade_capacity - (c.regime[i] == Regime::stick ? margin : -margin)) return Regime::slip_thrust;
  if (at_root ? r.normal[i] < (c.regime[i] == Regime::stick ? margin : -margin) : r.normal[i] < 0) return Regime::slip_free;
  return Regime::stick;
}

// Roots count only in the direction that means a switch (see roots()).
void set_directions(void* mem, const std::array<Regime, 2>& regime) {
  int dir[kRoots];
  for (int i = 0; i < 2; ++i) {
    if (regime[i] == Regime::stick) {
      dir[2 * i] = 1;       // N rises through N_fail
      dir[2 * i + 1] = -1;  // N falls through 0
    } else {
      dir[2 * i] = regime[i] == Regime::slip_thrust ? 1 : -1;  // v.n back to 0 from below / above
      dir[2 * i + 1] = 0;
    }
  }
  CVodeSetRootDirection(mem, dir);
}

// The motor commands of a replay with `feedforward: steady` resolved: the steady torque of spec §3 at this mass.
// A speed controller may take its feedforward from the steady state of docs/model.md §3 at this mass.
// With the smooth soil law the steady torque is the tier's (docs/model.md §9.4), at the operating slip.
std::array<MotorCommand, 2> resolved_motors(const ReplayInput& in, const PlanarParameters& p,
                                            const std::optional<SmoothSteadyState>& smooth) {
  const double steady = p.smooth_slip && smooth
                            ? smooth->motor_torque
                            : steady_state(p.mass, p.pitch_angle, p.radius, p.pitch_length, p.mu_drive).motor_torque;
  std::array<MotorCommand, 2> motors = in.motors;
  for (auto& m : motors)
    if (m.mode == MotorCommand::Mode::speed && m.feedforward_steady) m.feedforward = steady;
  return motors;
}

// CVODE's own name for the failures a replay can meet (CVodeGetReturnFlagName returns memory to free).
const char* cvode_failure(int flag) {
  switch (flag) {
    case CV_TOO_MUCH_WORK: return "too much work: the step limit between two outputs";
    case CV_TOO_MUCH_ACC: return "the accuracy asked for is below the machine's";
    case CV_ERR_FAILURE: return "repeated error-test failures";
    case CV_CONV_FAILURE: return "repeated Newton convergence failures";
    default: return "failure";
  }
}

void check(int flag, const char* what) {
  if (flag < 0)
    throw IntegrationError(fmt::format("CVODE: {} failed ({}, flag {}): the tolerances, controller gains or time "
                                       "scales of this replay are beyond what the integrator can follow",
                                       what, cvode_failure(flag), flag));
}

struct Cvode {
  SUNContext ctx = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  ~Cvode() {
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (mem) CVodeFree(&mem);
    if (ctx) SUNContext_Free(&ctx);
  }
};
}  // namespace

double heading_speed_offset(const HeadingControl& h, double beta, double beta_rate) {
  return h.enabled ? h.kp * (beta - h.reference) + h.kd * beta_rate : 0.0;
}

std::optional<SmoothSteadyState> smooth_steady_state(const Vehicle& v, const Substrate& s) {
  if (v.options.traction != TractionModel::janosi)
    throw std::invalid_argument("smooth_steady_state: needs model.traction = janosi");
  const CheckResult cr = check_design(v, s);
  const TierState& t = *cr.tier;
  if (t.status == TierStatus::buried) throw DesignError("model.sinkage", t.reason);
  if (t.status == TierStatus::immobile) return std::nullopt;
  return SmoothSteadyState{t.slip, cr.steady.normal_force, cr.steady.motor_torque, t.speed_per_rev, t.required_thrust,
                           t.sinkage};
}

namespace {
// The geometry the replay's drives have: at the tier's sinkage under the smooth soil law, the file's otherwise.
Geometry replay_geometry(const Vehicle& v, const PlanarParameters& p) {
  return p.smooth_slip ? geometry_at_sinkage(v, p.sinkage) : valid_geometry(v);
}
}  // namespace

PlanarParameters planar_parameters(const Vehicle& v, const Substrate& s, const ReplaySettings& settings) {
  const bool smooth = v.options.traction == TractionModel::janosi;
  std::optional<CheckResult> tier;
  if (smooth) {
    if (!s.shear_deformation_modulus)
      throw DesignError("substrate.shear_deformation_modulus", "model.traction = janosi needs it");
    tier = check_design(v, s);  // the tier's sinkage, F_max and R_c (docs/model.md §9.1-9.4)
    if (tier->tier->status == TierStatus::buried) throw DesignError("model.sinkage", tier->tier->reason);
  }
  const Geometry g = smooth ? tier->geometry : valid_geometry(v);
  if (!(v.rover.half_track > 0) || !(v.rover.yaw_inertia > 0) || !(v.drive.inertia > 0))
    throw DesignError("", "rover.half_track, rover.yaw_inertia and drive.inertia are needed by the transient model");
  PlanarParameters p;
  p.mass = rover_mass(v.rover.payload, smooth ? tier->drive_mass : drive_mass(g, v.drive.length, v.drive));
  p.yaw_inertia = v.rover.yaw_inertia;
  p.spin_inertia = v.drive.inertia;
  p.half_track = v.rover.half_track;
  p.radius = g.effective_radius;
  p.pitch_angle = g.pitch_angle;
  p.pitch_length = g.pitch_length;
  p.mu_drive = v.contact.mu_drive;
  p.drive_load = drive_load(p.mass);
  p.blade_capacity = blade_force_window(g, p.drive_load, v.contact, s, v.options.failure_criterion).upper;
  p.friction_speed = settings.friction_speed;
  p.baumgarte = settings.baumgarte;
  if (smooth) {
    const TierState& t = *tier->tier;
    p.smooth_slip = true;
    p.thrust_max = t.gross_thrust_max;
    p.shear_modulus = *s.shear_deformation_modulus;
    p.length = v.drive.length;
    p.resistance = t.compaction_resistance;
    p.drawbar_pull = v.rover.drawbar_pull;
    p.sinkage = t.sinkage;
  }
  return p;
}

ReplayResult run_replay(const ReplayInput& input) {
  ReplayInput in = input;
  const ReplaySettings& st = in.settings;
  if (!(st.duration > 0 && st.output_interval > 0 && st.relative_tolerance > 0 && st.absolute_tolerance > 0))
    throw std::invalid_argument("replay: duration, output interval and tolerances must be positive");
  if (in.heading.enabled && (in.motors[0].mode != MotorCommand::Mode::speed || in.motors[1].mode != MotorCommand::Mode::speed))
    throw std::invalid_argument("replay: heading control needs both drives under speed control");
  Integration c{&in, planar_parameters(in.vehicle, in.substrate, st), {Regime::stick, Regime::stick}, nullptr, nullptr};
  ReplayResult out;
  out.parameters = c.p;
  const bool smooth = c.p.smooth_slip;
  if (smooth) {
    out.smooth_steady = smooth_steady_state(in.vehicle, in.substrate);
    c.regime = {Regime::smooth, Regime::smooth};
  }
  in.motors = resolved_motors(in, c.p, out.smooth_steady);
  const Geometry geometry = replay_geometry(in.vehicle, c.p);
  const int n_states = state_count(c.p);

  Cvode cv;
  check(SUNContext_Create(nullptr, &cv.ctx), "SUNContext_Create");
  cv.y = N_VNew_Serial(n_states, cv.ctx);
  N_VConst(0.0, cv.y);
  if (st.initial_speed > 0) {  // straight no-slip motion: x' = P theta' / 2 pi (smooth slip: at the steady slip)
    double* y = N_VGetArrayPointer(cv.y);
    y[planar::x_rate] = st.initial_speed;
    const double advance = smooth && out.smooth_steady ? 1 - out.smooth_steady->slip : 1.0;
    y[planar::theta_l_rate] = y[planar::theta_r_rate] = 2 * std::numbers::pi * st.initial_speed / (c.p.pitch_length * advance);
  }
  cv.mem = CVodeCreate(CV_BDF, cv.ctx);
  if (!cv.mem) throw std::runtime_error("CVODE: CVodeCreate failed");
  check(CVodeInit(cv.mem, rhs, 0.0, cv.y), "CVodeInit");
  check(CVodeSetUserData(cv.mem, &c), "CVodeSetUserData");
  c.cvode = cv.mem;
  check(CVodeSStolerances(cv.mem, st.relative_tolerance, st.absolute_tolerance), "CVodeSStolerances");
  cv.A = SUNDenseMatrix(n_states, n_states, cv.ctx);
  cv.LS = SUNLinSol_Dense(cv.y, cv.A, cv.ctx);
  check(CVodeSetLinearSolver(cv.mem, cv.LS, cv.A), "CVodeSetLinearSolver");
  check(CVodeSetJacFn(cv.mem, jacobian), "CVodeSetJacFn");
  if (!smooth) {  // the smooth soil law has no stick/slip switches
    check(CVodeRootInit(cv.mem, kRoots, roots), "CVodeRootInit");
    CVodeSetNoInactiveRootWarn(cv.mem);
  }
  check(CVodeSetMaxNumSteps(cv.mem, 1000000), "CVodeSetMaxNumSteps");

  std::vector<double> breaks;
  for (const auto& m : in.motors)
    for (double b : command_breakpoints(m))
      if (b > 0 && b < st.duration) breaks.push_back(b);
  std::sort(breaks.begin(), breaks.end());

  // CVodeReInit sets CVODE's counters to zero: add each integration's counts before it restarts.
  auto add_counts = [&] {
    long nst = 0, nfe = 0;
    CVodeGetNumSteps(cv.mem, &nst);
    CVodeGetNumRhsEvals(cv.mem, &nfe);
    out.steps += nst;
    out.rhs_evaluations += nfe;
  };

  auto sample = [&](double t, const PlanarState* motion = nullptr) {
    const double* y = N_VGetArrayPointer(cv.y);
    const auto tau = torques(c, t, y, nullptr);
    const PlanarState s = mechanical(y);
    const PlanarRates r = evaluate(c, t, y, c.regime, motion);
    ReplaySample smp{t, s, r.normal, {}, tau, {}, c.regime, y[kMotorWork], y[kFrictionWork], y[kBladeWork], kinetic_energy(c.p, s),
                     smooth ? y[kSlipWork] : 0.0, smooth ? y[kResistanceWork] : 0.0};
    const double u = s[planar::x_rate] * std::cos(s[planar::beta]) + s[planar::y_rate] * std::sin(s[planar::beta]);
    for (int i = 0; i < 2; ++i) {
      const auto e = element_stresses(geometry, c.p.drive_load, r.normal[i], in.vehicle.contact, in.substrate.density);
      smp.utilization[i] = utilization(principal_values(e.tensor), in.substrate, in.vehicle.options.failure_criterion);
      const double forward = u + (i == 0 ? -1 : 1) * c.p.half_track * s[planar::beta_rate];
      const double screw = c.p.pitch_length * s[planar::theta_rate(i)] / (2 * std::numbers::pi);
      smp.slip[i] = std::abs(screw) > 1e-12 ? 1 - forward / screw : 0.0;
      if (smooth) smp.slip[i] = r.slip[i];  // the smooth soil law's own (regularised) slip
    }
    out.samples.push_back(smp);
  };

  // Both drives start sticking unless the torque at rest already asks for more than the substrate holds.
  // At rest the direction of kinetic friction is undefined (the regularised friction vanishes, and with it the
  // friction the blades must overcome), so the question is asked of the motion about to start: a forward creep
  // of 1000 friction_speed along the screw, under the motors' torques at rest. The t = 0 sample shows the same
  // contact forces, so that it shows the start the regimes were decided on, not the frictionless rest.
  double t = 0;
  const bool from_rest = !(st.initial_speed > 0);
  PlanarState start = mechanical(N_VGetArrayPointer(cv.y));
  if (from_rest && !smooth) {
    const double creep = 1e3 * c.p.friction_speed / c.p.radius;  // spin rate of the creep [rad/s]
    start[planar::x_rate] = c.p.pitch_length * creep / (2 * std::numbers::pi);
    start[planar::theta_l_rate] = start[planar::theta_r_rate] = creep;
  }
  for (int i = 0; i < 2 && !smooth; ++i) {
    const Regime r0 = settle(c, 0.0, N_VGetArrayPointer(cv.y), i, false, &start);
    if (r0 != Regime::stick) {
      out.events.push_back({0.0, i, Regime::stick, r0, from_rest ? "the command at rest needs more blade force than N_fail(W)" : "at the start the motion needs more blade force than N_fail(W)"});
      c.regime[i] = r0;
    }
  }
  if (!smooth) set_directions(cv.mem, c.regime);
  sample(0.0, smooth ? nullptr : &start);
  std::size_t next_break = 0;
  const long n_out = std::lround(st.duration / st.output_interval);
  for (long k = 1; k <= n_out; ++k) {
    const double t_out = std::min(st.duration, static_cast<double>(k) * st.output_interval);
    while (t < t_out * (1 - 1e-15)) {
      while (next_break < breaks.size() && breaks[next_break] <= t) ++next_break;
      const double stop = next_break < breaks.size() ? std::min(t_out, breaks[next_break]) : t_out;
      check(CVodeSetStopTime(cv.mem, stop), "CVodeSetStopTime");
      const int flag = CVode(cv.mem, stop, cv.y, &t, CV_NORMAL);
      if (c.error) std::rethrow_exception(c.error);
      check(flag, "CVode");
      bool restart = flag == CV_TSTOP_RETURN && stop < t_out;  // a kink of a motor command
      if (flag == CV_ROOT_RETURN) {
        int found[kRoots] = {0, 0, 0, 0};
        check(CVodeGetRootInfo(cv.mem, found), "CVodeGetRootInfo");
        const double* y = N_VGetArrayPointer(cv.y);
        for (int i = 0; i < 2; ++i) {
          if (!found[2 * i] && !found[2 * i + 1]) continue;
          const Regime before = c.regime[i];
          const Regime after = settle(c, t, y, i, true);
          if (after == before) continue;
          c.regime[i] = after;
          const char* why = after == Regime::slip_thrust ? "blade force reached the capacity N_fail(W): the substrate fails"
                            : after == Regime::slip_free  ? "the no-slip constraint would need a negative blade force"
                                                          : "v.n returned to zero: the drive grips again";
          out.events.push_back({t, i, before, after, why});
          restart = true;
        }
        if (static_cast<int>(out.events.size()) >= st.max_events) {
          out.warning = fmt::format("stopped at t = {:.6g} s after {} stick/slip events", t, out.events.size());
          break;
        }
      }
      if (restart) {
        add_counts();
        check(CVodeReInit(cv.mem, t, cv.y), "CVodeReInit");
        if (!smooth) set_directions(cv.mem, c.regime);
      }
    }
    if (!out.warning.empty()) break;
    sample(t);
  }
  add_counts();
  out.rhs_calls = c.rhs_calls;
  return out;
}

Linearization linearize_straight(const ReplayInput& input) {
  ReplayInput in = input;
  Integration c{&in, planar_parameters(in.vehicle, in.substrate, in.settings), {Regime::stick, Regime::stick}, nullptr, nullptr};
  std::optional<SmoothSteadyState> smooth;
  if (c.p.smooth_slip) {
    smooth = smooth_steady_state(in.vehicle, in.substrate);
    if (!smooth) throw std::invalid_argument("linearize_straight: the drive is immobile: no steady state");
    c.regime = {Regime::smooth, Regime::smooth};
  }
  in.motors = resolved_motors(in, c.p, smooth);
  const MotorCommand& m = in.motors[0];
  if (m.mode != MotorCommand::Mode::speed || !(in.motors[0] == in.motors[1]))
    throw std::invalid_argument("linearize_straight: needs the same speed command on both drives");
  // The steady state (spec §3): both drives stick, N and tau of eq 50-51 at the controller's steady speed; with the
  // smooth soil law the tier's (docs/model.md §9.4): N and tau at the operating slip i0, speed (1 - i0) P omega / 2 pi.
  SteadyState ss = steady_state(c.p.mass, c.p.pitch_angle, c.p.radius, c.p.pitch_length, c.p.mu_drive);
  if (smooth) ss.motor_torque = smooth->motor_torque;
  const double two_pi = 2 * std::numbers::pi, omega_target = two_pi * m.target_speed / c.p.pitch_length;
  double omega = omega_target, integrator = 0;
  if (m.ki > 0)
    integrator = (ss.motor_torque - m.feedforward) / m.ki;  // the integrator holds the torque the feedforward lacks
  else if (m.kp > 0)
    omega = omega_target - (ss.motor_torque - m.feedforward) / m.kp;  // a P controller's speed offset
  else
    throw std::invalid_argument("linearize_straight: the speed controller has no gain");
  const double t = m.ramp_time;  // the end of the ramp: the target is the full speed from here on
  const MotorOutput out = motor_torque(m, t, omega, integrator, c.p.pitch_length);
  if (!(std::abs(out.torque - ss.motor_torque) <= 1e-9 * ss.motor_torque) || !(omega > 0))
    throw std::invalid_argument("linearize_straight: the controller cannot hold the steady state (torque limit)");
  std::array<double, kSmoothStates> y0{};
  const double speed = c.p.pitch_length * omega / two_pi * (smooth ? 1 - smooth->slip : 1.0);
  y0[planar::beta] = in.heading.enabled ? in.heading.reference : 0.0;
  y0[planar::x_rate] = speed * std::cos(y0[planar::beta]);
  y0[planar::y_rate] = speed * std::sin(y0[planar::beta]);
  y0[planar::theta_l_rate] = y0[planar::theta_r_rate] = omega;
  y0[kIntegrator + 0] = y0[kIntegrator + 1] = integrator;

  // Central differences with one Richardson step: (4 D(h/2) - D(h)) / 3, error O(h^4).
  Linearization lin;
  constexpr int n = Linearization::kStates;
  static_assert(n == kIntegrator + 2);
  for (int k = 0; k < n; ++k) lin.state[k] = y0[k];
  auto column = [&](int j, double h) {
    std::array<double, kSmoothStates> yp = y0, ym = y0, fp{}, fm{};
    yp[j] += h;
    ym[j] -= h;
    closed_loop(c, t, yp.data(), fp.data());
    closed_loop(c, t, ym.data(), fm.data());
    Eigen::Matrix<double, n, 1> d;
    for (int k = 0; k < n; ++k) d[k] = (fp[k] - fm[k]) / (2 * h);
    return d;
  };
  for (int j = 0; j < n; ++j) {
    const double h = 1e-5 * std::max(1.0, std::abs(y0[j]));
    lin.jacobian.col(j) = (4 * column(j, h / 2) - column(j, h)) / 3;
  }
  const Eigen::EigenSolver<Eigen::Matrix<double, n, n>> es(lin.jacobian, false);
  if (es.info() != Eigen::Success) throw std::runtime_error("linearize_straight: the eigenvalue solver failed");
  lin.eigenvalues = es.eigenvalues();
  std::sort(lin.eigenvalues.begin(), lin.eigenvalues.end(),
            [](const std::complex<double>& a, const std::complex<double>& b) { return a.real() > b.real(); });
  return lin;
}

}  // namespace screwprop
