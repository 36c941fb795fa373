#include "screwprop/model/payload.hpp"

#include <boost/math/tools/minima.hpp>
#include <boost/math/tools/roots.hpp>
#include <array>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "screwprop/model/check.hpp"

namespace screwprop {

std::string_view status_name(PayloadStatus s) {
  switch (s) {
    case PayloadStatus::ok: return "ok";
    case PayloadStatus::infeasible: return "infeasible";
    case PayloadStatus::unbounded: return "unbounded";
    case PayloadStatus::buried: return "buried";
    case PayloadStatus::immobile: return "immobile";
  }
  return "?";
}

std::string_view limit_name(PayloadLimit l) {
  switch (l) {
    case PayloadLimit::none: return "none";
    case PayloadLimit::element: return "element";
    case PayloadLimit::bearing: return "bearing";
    case PayloadLimit::slip: return "slip";
    case PayloadLimit::buried: return "buried";
    case PayloadLimit::immobile: return "immobile";
  }
  return "?";
}

namespace {

// Every search loop has a cap: far beyond what a well-posed design needs (a few dozen), so reaching it means
// the inputs are out of the model's domain, and it says so instead of looping.
constexpr int kSearchIterations = 400;

// margin = a lambda3 - b lambda1 - c0 for both criteria (eq 64-66), with the strength line
// tau_sub = c0 - k sigma_ms of stress.hpp (k = tan phi_F, c0 = c for paper; k = sin phi_F, c0 = c cos phi_F for
// mohr_coulomb): a = (1 + k)/2, b = (1 - k)/2.
// lambda3 is convex and lambda1 concave in the tensor, so the margin is convex along any line of tensors
// whenever b >= 0: always for mohr_coulomb, for paper while phi_F <= 45 deg.
struct MarginForm {
  double a, b, c0;
  bool convex() const { return b >= 0; }
};

MarginForm margin_form(const Substrate& sub, FailureCriterion criterion) {
  const StrengthLine line = strength_line(sub, criterion);
  return {(1 + line.slope) / 2, (1 - line.slope) / 2, line.intercept};
}

// Root of f on [lo, hi] with f(lo) < 0 <= f(hi), by TOMS 748. Returns a point on the f < 0 side within the
// tolerance of the root: the solver may land on an exact zero, which counts as failure, so step back.
template <class F>
double first_root(F&& f, double lo, double hi, double flo, double fhi, int& evaluations,
                  double floor = kPayloadTolerance) {
  const std::uintmax_t cap = kSearchIterations;
  std::uintmax_t iterations = cap;
  auto tol = [floor](double a, double b) { return std::abs(b - a) <= std::max(floor, 4e-16 * std::abs(b)); };
  auto counted = [&](double x) {
    ++evaluations;
    return f(x);
  };
  auto [a, b] = fhi == 0 ? std::pair{hi, hi} : boost::math::tools::toms748_solve(counted, lo, hi, flo, fhi, tol, iterations);
  (void)b;
  if (fhi != 0 && iterations >= cap)
    throw DesignError("", fmt::format("TOMS 748 did not reach the tolerance in {} iterations", kSearchIterations));
  for (double step = std::max(floor, 4e-16 * std::abs(a)); a > lo && counted(a) >= 0; step *= 2)
    a = std::max(lo, a - step);
  return a;
}

// Largest t in [0, t_max] with f < 0 on [0, t] for a margin f(t) that is affine in the tensor along t.
// Returns nullopt-like negative when f(0) >= 0, +inf when unbounded.
template <class F>
double first_failure(F&& f, bool convex, double slope_margin, int& evaluations) {
  const double f0 = f(0.0);
  ++evaluations;
  if (f0 >= 0) return -1.0;
  if (convex) {
    // A convex margin whose asymptotic slope is <= 0 never increases: no failure at any load.
    if (slope_margin <= 0) return std::numeric_limits<double>::infinity();
    double lo = 0, flo = f0, hi = 1.0;
    double fhi = f(hi);
    ++evaluations;
    while (fhi < 0) {
      lo = hi;
      flo = fhi;
      hi *= 4;
      if (hi > 1e15) return std::numeric_limits<double>::infinity();
      fhi = f(hi);
      ++evaluations;
    }
    return first_root(f, lo, hi, flo, fhi, evaluations);
  }
  // Not provably convex (paper criterion with phi_F > 45 deg): scan a fine geometric grid for the first
  // sign change, so that an early crossing is not stepped over.
  double lo = 0, flo = f0;
  for (double t = 1e-3; t <= kUnboundedPayload * 1.0000001; t *= std::pow(10.0, 1.0 / 64)) {
    const double ft = f(t);
    ++evaluations;
    if (ft >= 0) return first_root(f, lo, t, flo, ft, evaluations);
    lo = t;
    flo = ft;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace

namespace {

// The element limit alone, for a fixed geometry and a net thrust per drive T that does not depend on the
// payload (0 without the tier): the tensor is then affine in the payload, so its slope decides boundedness.
PayloadResult element_payload_limit(const Geometry& g, const Vehicle& v, const Substrate& sub, double m_hd, double thrust) {
  const FailureCriterion criterion = v.options.failure_criterion;
  const MarginForm form = margin_form(sub, criterion);
  auto tensor_at = [&](double payload) {
    const double W = drive_load(rover_mass(payload, m_hd));
    const double N = normal_force_with_thrust(thrust, W, g.pitch_angle, v.contact.mu_drive);  // eq 51 (+ §9.3)
    return element_stresses(g, W, N, v.contact, sub.density).tensor;
  };
  auto margin = [&](double payload) {
    const double m = failure_margin(principal_values(tensor_at(payload)), sub, criterion);
    if (!std::isfinite(m)) throw_non_finite(fmt::format("the failure margin at a payload of {:.6g} kg", payload), v, sub);
    return m;
  };
  const Eigen::Matrix3d slope = tensor_at(1.0) - tensor_at(0.0);
  const auto ps = principal_values(slope);
  const double slope_margin = form.a * ps.values[2] - form.b * ps.values[0];

  PayloadResult out;
  const double m = first_failure(margin, form.convex(), slope_margin, out.evaluations);
  out.evaluations += 2;
  if (m < 0) {
    out.status = PayloadStatus::infeasible;
    out.reason = fmt::format("the substrate element fails already without payload (U = {:.6g})",
                             utilization(principal_values(tensor_at(0.0)), sub, criterion));
  } else if (!std::isfinite(m)) {
    out.status = PayloadStatus::unbounded;
    out.max_payload = std::numeric_limits<double>::infinity();
  } else {
    out.max_payload = m;
    out.utilization_at_max = utilization(principal_values(tensor_at(m)), sub, criterion);
  }
  return out;
}

// The tier's limits at one state as margins that hold while negative (docs/model.md §9.5), in the order
// element, bearing, slip, immobile; a disabled limit is -inf.
constexpr int kTierLimits = 4;
constexpr PayloadLimit kTierLimitNames[kTierLimits] = {PayloadLimit::element, PayloadLimit::bearing, PayloadLimit::slip,
                                                       PayloadLimit::immobile};
using TierMargins = std::array<double, kTierLimits>;

TierMargins tier_margins(const CheckResult& c, const Vehicle& v, const Substrate& sub) {
  constexpr double off = -std::numeric_limits<double>::infinity();
  const TierState& t = *c.tier;
  TierMargins m{failure_margin(c.principal, sub, v.options.failure_criterion), off, off, off};
  if (v.options.bearing_check == BearingCheck::on) m[1] = t.bearing.utilization - 1.0;
  if (v.options.traction == TractionModel::janosi) {
    const double K = *sub.shear_deformation_modulus, L = v.drive.length;
    // With max_slip = 1 the slip limit is the immobility limit itself: name it so.
    if (v.options.max_slip < 1) m[2] = t.required_thrust - janosi_thrust(v.options.max_slip, t.gross_thrust_max, K, L);
    m[3] = t.required_thrust - janosi_thrust(1.0, t.gross_thrust_max, K, L);
  }
  return m;
}

// The first limit that fails in a margin vector, or -1.
int failing_limit(const TierMargins& m) {
  for (int k = 0; k < kTierLimits; ++k)
    if (m[k] >= 0) return k;
  return -1;
}

std::string failing_reason(PayloadLimit limit, const CheckResult& c, const Vehicle& v) {
  const TierState& t = *c.tier;
  switch (limit) {
    case PayloadLimit::element: return fmt::format("the substrate element fails already without payload (U = {:.6g})", c.utilization);
    case PayloadLimit::bearing:
      return fmt::format("the contact pressure of the empty rover, {:.6g} Pa, exceeds the bearing capacity {:.6g} Pa",
                         t.bearing.pressure, t.bearing.ultimate);
    case PayloadLimit::slip:
      return fmt::format("the empty rover needs more slip than model.max_slip = {:.6g} to give its thrust of {:.6g} N",
                         v.options.max_slip, t.required_thrust);
    default: return t.reason;
  }
}

// The tier's search with a fixed sinkage: the geometry and the thrust do not move with the payload, so the
// element limit is the core search with that thrust, the bearing limit is linear in W (a closed form), and the
// slip limits only relax as W adds friction: they hold for every payload if they hold for none.
PayloadResult tier_payload_fixed_sinkage(const Geometry& g, const Vehicle& v, const Substrate& sub, double m_hd) {
  // (check_tier_at takes the load, not v.rover.payload)
  const CheckResult c0 = check_tier_at(g, v, sub, m_hd, drive_load(rover_mass(0.0, m_hd)), v.drive.sinkage);
  PayloadResult out;
  out.evaluations = 1;
  const TierMargins m0 = tier_margins(c0, v, sub);
  if (c0.tier->status == TierStatus::immobile) {
    out.status = PayloadStatus::immobile;
    out.limit = PayloadLimit::immobile;
    out.reason = c0.tier->reason;
    return out;
  }
  if (const int k = failing_limit(m0); k >= 0) {
    out.status = PayloadStatus::infeasible;
    out.limit = kTierLimitNames[k];
    out.reason = failing_reason(out.limit, c0, v);
    return out;
  }
  PayloadResult element = element_payload_limit(g, v, sub, m_hd, c0.tier->required_thrust);
  out.evaluations += element.evaluations;
  double best = element.status == PayloadStatus::ok ? element.max_payload : std::numeric_limits<double>::infinity();
  out.limit = element.status == PayloadStatus::ok ? PayloadLimit::element : PayloadLimit::none;
  if (v.options.bearing_check == BearingCheck::on) {
    // U_b = W / (B L' q_ult) with q_ult fixed by the sinkage: U_b = 1 at W = q_ult B L'.
    const BearingCapacity& q = c0.tier->bearing;
    const double W = q.ultimate * q.width * q.length;
    const double m = 2.0 * W / kGravity - 2.0 * m_hd;
    if (m < best) {
      best = m;
      out.limit = PayloadLimit::bearing;
    }
  }
  if (!std::isfinite(best)) {
    out.status = PayloadStatus::unbounded;
    out.max_payload = best;
    out.limit = PayloadLimit::none;
    return out;
  }
  out.max_payload = best;
  const CheckResult at = check_tier_at(g, v, sub, m_hd, drive_load(rover_mass(best, m_hd)), v.drive.sinkage);
  out.utilization_at_max = at.utilization;
  out.at_max = at;
  return out;
}

// The tier's search with the Bekker sinkage: every limit moves with z, so the search runs in z itself (the
// payload is explicit in it, m(z) = 2 W(z) / g - 2 m_HD): a scan from the empty rover's sinkage to 2R that
// brackets the first limit to fail, then TOMS 748 on that limit's margin.
PayloadResult tier_payload_bekker(const Geometry& g0, const Vehicle& v, const Substrate& sub, double m_hd) {
  const BekkerSoil soil = bekker_soil(sub);
  const double R = bearing_radius(g0, v.options.sinkage_reference), L = v.drive.length;
  PayloadResult out;
  const double W0 = drive_load(rover_mass(0.0, m_hd));
  const auto z0 = bekker_sinkage(W0, R, L, soil);
  if (!z0) {
    out.status = PayloadStatus::buried;
    out.limit = PayloadLimit::buried;
    out.reason = buried_reason("the empty rover's drive load", W0, R, L, soil);
    return out;
  }
  auto state_at = [&](double z, double W, bool operating_point = false) {
    ++out.evaluations;
    return check_tier_at(geometry_at_sinkage(v, z), v, sub, m_hd, W, z, operating_point);
  };
  auto payload_of = [&](double W) { return 2.0 * W / kGravity - 2.0 * m_hd; };
  const CheckResult c0 = state_at(*z0, W0, true);
  if (c0.tier->status == TierStatus::immobile) {
    out.status = PayloadStatus::immobile;
    out.limit = PayloadLimit::immobile;
    out.reason = c0.tier->reason;
    return out;
  }
  if (const int k = failing_limit(tier_margins(c0, v, sub)); k >= 0) {
    out.status = PayloadStatus::infeasible;
    out.limit = kTierLimitNames[k];
    out.reason = failing_reason(out.limit, c0, v);
    return out;
  }
  // Scan points denser near z0, where stiff soils put the whole range of payloads.
  constexpr int kScan = 16;
  const double top = 2.0 * R;
  double z_prev = *z0;
  TierMargins m_prev = tier_margins(c0, v, sub);
  for (int k = 1; k <= kScan; ++k) {
    const double u = double(k) / kScan;
    // z reaches 2R only as a limit (buried there): the last point stays a hair inside.
    const double z = k == kScan ? top * (1 - 1e-12) : *z0 + (top - *z0) * u * u;
    const CheckResult c = state_at(z, bekker_load(z, R, L, soil));
    const TierMargins m = tier_margins(c, v, sub);
    if (failing_limit(m) < 0) {
      z_prev = z;
      m_prev = m;
      continue;
    }
    // Every limit that fails at z: its first root after z_prev; the smallest binds.
    double z_star = z;
    int binding = -1;
    for (int j = 0; j < kTierLimits; ++j) {
      if (m[j] < 0) continue;
      auto f = [&](double zz) { return tier_margins(state_at(zz, bekker_load(zz, R, L, soil)), v, sub)[j]; };
      // The sinkage to 4 ulps (the payload moves steeply with it on stiff soil), not to the payload's 1e-12 m.
      int roots = 0;
      const double root = first_root(f, z_prev, z, m_prev[j], m[j], roots, 1e-15 * top);
      if (root < z_star || binding < 0) {
        z_star = root;
        binding = j;
      }
    }
    out.limit = kTierLimitNames[binding];
    const double W = bekker_load(z_star, R, L, soil);
    out.max_payload = payload_of(W);
    out.at_max = state_at(z_star, W, true);
    out.utilization_at_max = out.at_max->utilization;
    return out;
  }
  // No limit before the cylinder is buried: that is the limit.
  out.limit = PayloadLimit::buried;
  out.max_payload = payload_of(bekker_load(top, R, L, soil));
  out.at_max = state_at(z_prev, bekker_load(z_prev, R, L, soil), true);
  out.utilization_at_max = out.at_max->utilization;
  return out;
}

}  // namespace

PayloadResult max_payload(const Geometry& g, const Vehicle& v, const Substrate& sub) {
  const double m_hd = drive_mass(g, v.drive.length, v.drive);
  if (!tier_on(v)) return element_payload_limit(g, v, sub, m_hd, 0.0);
  PayloadResult out = v.options.sinkage == SinkageModel::fixed ? tier_payload_fixed_sinkage(g, v, sub, m_hd)
                                                                : tier_payload_bekker(g, v, sub, m_hd);
  out.tier = true;
  return out;
}

PayloadResult max_payload(const Vehicle& v, const Substrate& sub) { return max_payload(valid_geometry(v), v, sub); }

std::optional<PayloadLimit> failing_limit_at(const Vehicle& v, const Substrate& sub, double payload) {
  Vehicle at = v;
  at.rover.payload = payload;
  CheckResult c;
  try {
    c = check_design(at, sub);
  } catch (const DesignError& e) {
    // A Bekker sinkage that leaves the element's geometry (geometry.cpp's domain check): the surface over the
    // ballast's top under more weight (the drive is buried), or with blade_tip the tips less than h deep under
    // less (the ballast is out of the soil: the element has no top, so the element is what fails).
    if (e.key() != "model.sinkage") throw;
    return e.detail().find("buries the drive") != std::string::npos ? PayloadLimit::buried : PayloadLimit::element;
  }
  if (!c.tier) {
    if (c.fails) return PayloadLimit::element;
    return std::nullopt;
  }
  if (c.tier->status == TierStatus::buried) return PayloadLimit::buried;
  if (c.tier->status == TierStatus::immobile) return PayloadLimit::immobile;
  const int k = failing_limit(tier_margins(c, v, sub));
  if (k >= 0) return kTierLimitNames[k];
  return std::nullopt;
}

double default_window_scan_top(const Vehicle& v) {
  return 100.0 * rover_mass(0.0, drive_mass(valid_geometry(v), v.drive.length, v.drive));
}

namespace {

// The edge between a failing payload a and a holding payload b (either order), by bisection on whether every
// limit holds, to kWindowTolerance relative: returns the holding side.
double window_edge(const Vehicle& v, const Substrate& sub, double fails, double holds) {
  for (int it = 0; it < kSearchIterations; ++it) {
    if (std::abs(holds - fails) <= kWindowTolerance * std::max(std::abs(holds), std::abs(fails)) ||
        std::abs(holds - fails) <= kPayloadTolerance)
      return holds;
    const double mid = 0.5 * (holds + fails);
    (failing_limit_at(v, sub, mid) ? fails : holds) = mid;
  }
  throw DesignError("", "the payload window's edge was not refined in the iteration cap");
}

}  // namespace

std::optional<PayloadWindow> payload_window(const Vehicle& v, const Substrate& sub, double scan_top) {
  if (!(std::isfinite(scan_top) && scan_top > 0))
    throw DesignError("optimize.payload", fmt::format("the payload window's scan needs a positive finite top, got {}", scan_top));
  if (!failing_limit_at(v, sub, 0.0)) return std::nullopt;   // the window starts at 0: status and max payload say it
  PayloadWindow w;
  w.scan_top = scan_top;
  w.resolution = scan_top / kWindowScanSteps;
  auto at = [&](int k) { return scan_top * k / kWindowScanSteps; };
  int k = 1;
  while (k <= kWindowScanSteps && failing_limit_at(v, sub, at(k))) ++k;
  if (k > kWindowScanSteps) return w;                          // nothing holds on the scan
  w.found = true;
  w.lower = window_edge(v, sub, at(k - 1), at(k));
  // What fails just below the window: the first failing limit a tolerance under its edge.
  const double below = w.lower * (1 - 2 * kWindowTolerance) - kPayloadTolerance;
  w.limit_below = failing_limit_at(v, sub, std::max(0.0, below)).value_or(PayloadLimit::element);
  int j = k + 1;
  while (j <= kWindowScanSteps && !failing_limit_at(v, sub, at(j))) ++j;
  if (j > kWindowScanSteps) {
    w.upper = scan_top;
    w.open_above = true;
    return w;
  }
  w.upper = window_edge(v, sub, at(j), std::max(w.lower, at(j - 1)));
  w.limit_above = failing_limit_at(v, sub, w.upper * (1 + 2 * kWindowTolerance) + kPayloadTolerance)
                      .value_or(PayloadLimit::element);
  for (int q = j + 1; q <= kWindowScanSteps && !w.more_windows; ++q) w.more_windows = !failing_limit_at(v, sub, at(q));
  return w;
}

bool wants_window(const PayloadResult& r) {
  return r.status == PayloadStatus::infeasible || r.status == PayloadStatus::immobile;
}

void add_payload_window(PayloadResult& r, const Vehicle& v, const Substrate& sub, double scan_top) {
  if (wants_window(r)) r.window = payload_window(v, sub, scan_top);
}

BladeForceWindow blade_force_window(const Geometry& g, double drive_load, const Contact& contact,
                                    const Substrate& sub, FailureCriterion criterion) {
  if (!(std::isfinite(drive_load) && drive_load >= 0))
    throw DesignError("rover.payload", fmt::format("gives a drive load W = {} N: the blade-force window needs a finite "
                                                   "load", drive_load));
  auto margin = [&](double N) {
    const double m = failure_margin(principal_values(element_stresses(g, drive_load, N, contact, sub.density).tensor),
                                    sub, criterion);
    if (!std::isfinite(m))
      throw DesignError("", fmt::format("the failure margin at a blade force of {:.6g} N (drive load {:.6g} N) is not "
                                        "finite on substrate {}: the inputs overflow the model", N, drive_load, sub.name));
    return m;
  };
  // The margin is convex in N (see margin_form) and grows without bound, so it has one minimum: bracket it
  // by doubling until the margin rises, then Brent's method (both capped: kSearchIterations).
  double hi = std::max(1.0, drive_load);
  for (int it = 0; margin(2 * hi) <= margin(hi) && hi < 1e12; ++it) {
    if (it == kSearchIterations) throw DesignError("", "blade-force window: the margin's minimum was not bracketed");
    hi *= 2;
  }
  hi *= 2;
  std::uintmax_t brent_iterations = kSearchIterations;
  // (a pair, not a structured binding: the lambdas below capture n_min, which clang 14 cannot do with a binding)
  const std::pair<double, double> minimum = boost::math::tools::brent_find_minima(margin, 0.0, hi, 24, brent_iterations);
  const double n_min = minimum.first, m_min = minimum.second;
  if (brent_iterations >= static_cast<std::uintmax_t>(kSearchIterations))
    throw DesignError("", fmt::format("blade-force window: Brent's minimiser did not converge in {} iterations",
                                      kSearchIterations));
  BladeForceWindow w;
  if (m_min >= 0) return w;
  w.holds = true;
  int evaluations = 0;
  const double m0 = margin(0.0);
  // Lower edge: the root between 0 and the minimum, when the element fails at N = 0.
  if (m0 >= 0) {
    // In the reflected variable t = n_min - N the margin rises through zero as t goes from 0 to n_min.
    auto reflected = [&](double t) { return margin(n_min - t); };
    w.lower = n_min - first_root(reflected, 0.0, n_min, m_min, m0, evaluations);
  }
  // Upper edge: N_fail(W), by doubling from the minimum.
  double lo = n_min, flo = m_min, top = std::max(2 * n_min, 1.0);
  double ftop = margin(top);
  for (int it = 0; ftop < 0; ++it) {
    if (it == kSearchIterations) throw DesignError("", "blade-force window: the upper edge was not bracketed");
    lo = top;
    flo = ftop;
    top *= 4;
    ftop = margin(top);
  }
  w.upper = first_root(margin, lo, top, flo, ftop, evaluations);
  return w;
}

std::optional<double> motor_torque_at_max(const Vehicle& v, const Substrate& sub, const PayloadResult& r) {
  if (r.status != PayloadStatus::ok) return std::nullopt;
  if (r.at_max) return r.at_max->steady.motor_torque;
  Vehicle at = v;
  at.rover.payload = r.max_payload;
  return check_design(at, sub).steady.motor_torque;
}

}  // namespace screwprop
