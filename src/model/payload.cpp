#include "screwprop/model/payload.hpp"

#include <boost/math/tools/minima.hpp>
#include <boost/math/tools/roots.hpp>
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
double first_root(F&& f, double lo, double hi, double flo, double fhi, int& evaluations) {
  const std::uintmax_t cap = kSearchIterations;
  std::uintmax_t iterations = cap;
  auto tol = [](double a, double b) { return std::abs(b - a) <= std::max(kPayloadTolerance, 4e-16 * std::abs(b)); };
  auto counted = [&](double x) {
    ++evaluations;
    return f(x);
  };
  auto [a, b] = fhi == 0 ? std::pair{hi, hi} : boost::math::tools::toms748_solve(counted, lo, hi, flo, fhi, tol, iterations);
  (void)b;
  if (fhi != 0 && iterations >= cap)
    throw DesignError("", fmt::format("TOMS 748 did not reach the tolerance in {} iterations", kSearchIterations));
  for (double step = std::max(kPayloadTolerance, 4e-16 * std::abs(a)); a > lo && counted(a) >= 0; step *= 2)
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

PayloadResult max_payload(const Geometry& g, const Vehicle& v, const Substrate& sub) {
  const FailureCriterion criterion = v.options.failure_criterion;
  const MarginForm form = margin_form(sub, criterion);
  const double m_hd = drive_mass(g, v.drive.length, v.drive);
  auto tensor_at = [&](double payload) {
    const double W = drive_load(rover_mass(payload, m_hd));
    const double N = steady_normal_force(W, g.pitch_angle, v.contact.mu_drive);
    return element_stresses(g, W, N, v.contact, sub.density).tensor;
  };
  auto margin = [&](double payload) {
    const double m = failure_margin(principal_values(tensor_at(payload)), sub, criterion);
    if (!std::isfinite(m)) throw_non_finite(fmt::format("the failure margin at a payload of {:.6g} kg", payload), v, sub);
    return m;
  };
  // The tensor is affine in the payload (W, N, N_w all are); its slope decides boundedness.
  const Eigen::Matrix3d slope = tensor_at(1.0) - tensor_at(0.0);
  const auto ps = principal_values(slope);
  const double slope_margin = form.a * ps.values[2] - form.b * ps.values[0];

  PayloadResult out;
  const double m = first_failure(margin, form.convex(), slope_margin, out.evaluations);
  out.evaluations += 2;
  if (m < 0) {
    out.status = PayloadStatus::infeasible;
  } else if (!std::isfinite(m)) {
    out.status = PayloadStatus::unbounded;
    out.max_payload = std::numeric_limits<double>::infinity();
  } else {
    out.max_payload = m;
    out.utilization_at_max = utilization(principal_values(tensor_at(m)), sub, criterion);
  }
  return out;
}

PayloadResult max_payload(const Vehicle& v, const Substrate& sub) { return max_payload(valid_geometry(v), v, sub); }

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

}  // namespace screwprop
