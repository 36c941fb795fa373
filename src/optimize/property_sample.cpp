#include "screwprop/optimize/property_sample.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace screwprop {

double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

double standard_normal(std::mt19937_64& rng) {
  double u1 = uniform01(rng);
  while (u1 <= 0) u1 = uniform01(rng);
  const double u2 = uniform01(rng);
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);  // Box-Muller
}

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

double normal_quantile(double p) {
  if (!(p > 0)) return -std::numeric_limits<double>::infinity();
  if (!(p < 1)) return std::numeric_limits<double>::infinity();
  // Acklam's rational approximation (relative error 1.15e-9), then one Halley step on Phi(x) - p.
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                                 1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01,  -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                 -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                 3.754408661907416e+00};
  constexpr double low = 0.02425;
  double x;
  if (p < low) {
    const double q = std::sqrt(-2 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p <= 1 - low) {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  } else {
    const double q = std::sqrt(-2 * std::log1p(-p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  // Halley: e = Phi(x) - p, u = e / phi(x), x -= u / (1 + x u / 2); in the upper half e = (1 - p) - (1 - Phi(x)),
  // which keeps the digits of a tail.
  const double e = p < 0.5 ? normal_cdf(x) - p : (1 - p) - 0.5 * std::erfc(x / std::numbers::sqrt2);
  const double u = e * std::sqrt(2 * std::numbers::pi) * std::exp(0.5 * x * x);
  return x - u / (1 + 0.5 * x * u);
}

double spread(const Distribution& d, double nominal) { return d.sd > 0 ? d.sd : d.cv * std::abs(nominal); }

bool in_property_domain(const PropertyValues& x) {
  return x[0] >= 0 && x[1] > 0 && x[1] < std::numbers::pi / 2 && x[2] > 0 && x[3] >= 0 && x[4] >= 0;
}

namespace {
// The domain of property q as [lower, upper] (open or closed ends do not matter for a continuous law).
std::pair<double, double> property_domain(int q) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (q == 1) return {0.0, std::numbers::pi / 2};
  return {0.0, inf};
}

// The standard variate at which `d` around `nominal` takes the value x (inverse of realize).
double variate_of(const Distribution& d, double nominal, double x) {
  const double sd = spread(d, nominal);
  switch (d.shape) {
    case Distribution::Shape::normal:
    case Distribution::Shape::uniform: return (x - nominal) / sd;
    case Distribution::Shape::lognormal: {
      const double cv = sd / nominal, s2 = std::log(1 + cv * cv);
      return x <= 0 ? -std::numeric_limits<double>::infinity() : (std::log(x / nominal) + 0.5 * s2) / std::sqrt(s2);
    }
  }
  return 0;
}
// Distribution function of the standard variate: Phi, or uniform on [-1, 1].
double variate_cdf(const Distribution& d, double xi) {
  if (d.shape == Distribution::Shape::uniform) return std::clamp(0.5 * (xi + 1), 0.0, 1.0);
  return normal_cdf(xi);
}
double variate_quantile(const Distribution& d, double u) {
  if (d.shape == Distribution::Shape::uniform) return 2 * u - 1;
  return normal_quantile(u);
}
}  // namespace

PropertySampler::PropertySampler(PropertyDistributions dists, PropertyValues nominal, std::size_t n, std::uint64_t seed,
                                 Sampling sampling, int max_redraws)
    : dists_(dists), nominal_(nominal), n_(n), sampling_(sampling), max_redraws_(max_redraws), rng_(seed) {
  // A lognormal scatters a positive value by a factor: around 0 (a cohesionless soil) it has no meaning, and its
  // formulas give NaN draws, which would reach the model as values.
  for (int q = 0; q < kUncertainCount; ++q)
    if (dists_[q] && dists_[q]->shape == Distribution::Shape::lognormal && !(nominal_[q] > 0))
      throw std::runtime_error(fmt::format("{}: a lognormal distribution needs a positive nominal value (it is {}): "
                                           "use normal or uniform", kUncertainProperties[q], nominal_[q]));
  if (sampling_ != Sampling::latin_hypercube) return;
  double kept = 1;
  for (int q = 0; q < kUncertainCount; ++q) {
    if (!dists_[q] || !(spread(*dists_[q], nominal_[q]) > 0)) continue;
    // A random pairing of the strata: Fisher-Yates with indices from 53-bit uniforms.
    auto& s = strata_[q];
    s.resize(n_);
    for (std::size_t k = 0; k < n_; ++k) s[k] = static_cast<std::uint32_t>(k);
    for (std::size_t k = n_; k > 1; --k) {
      const auto j = static_cast<std::size_t>(uniform01(rng_) * static_cast<double>(k));
      std::swap(s[k - 1], s[std::min(j, k - 1)]);
    }
    const auto [lo, hi] = property_domain(q);
    cdf_lo_[q] = variate_cdf(*dists_[q], variate_of(*dists_[q], nominal_[q], lo));
    cdf_hi_[q] = std::isfinite(hi) ? variate_cdf(*dists_[q], variate_of(*dists_[q], nominal_[q], hi)) : 1.0;
    kept *= cdf_hi_[q] - cdf_lo_[q];
  }
  truncated_mass_ = 1 - kept;
}

void PropertySampler::next(PropertyValues& values, PropertyValues& variates) {
  const std::size_t k = row_++;
  if (sampling_ == Sampling::latin_hypercube) {
    if (k >= n_) throw std::logic_error("PropertySampler: more rows than the Latin hypercube has strata");
    for (int q = 0; q < kUncertainCount; ++q) {
      values[q] = nominal_[q], variates[q] = 0;
      if (strata_[q].empty()) continue;
      // (0, 1) strictly: half a unit of the 53-bit grid off each end.
      const double within = (static_cast<double>(rng_() >> 11) + 0.5) * 0x1.0p-53;
      const double u = (static_cast<double>(strata_[q][k]) + within) / static_cast<double>(n_);
      variates[q] = variate_quantile(*dists_[q], cdf_lo_[q] + u * (cdf_hi_[q] - cdf_lo_[q]));
      values[q] = realize(*dists_[q], nominal_[q], variates[q]);
    }
    // The inverse distribution function can round onto an open end of the domain: clamp inside it.
    values[1] = std::clamp(values[1], std::nextafter(0.0, 1.0), std::nextafter(std::numbers::pi / 2, 0.0));
    for (int q : {0, 3, 4}) values[q] = std::max(values[q], 0.0);
    values[2] = std::max(values[2], std::numeric_limits<double>::min());
    for (int q = 0; q < kUncertainCount; ++q)
      if (!std::isfinite(values[q]))
        throw std::runtime_error(fmt::format("{}: a draw is not a finite number", kUncertainProperties[q]));
    return;
  }
  for (int attempt = 0;; ++attempt) {
    // Always five draws in the same order, so a row does not depend on which properties are uncertain.
    PropertyValues xi{};
    for (int q = 0; q < kUncertainCount; ++q) {
      const Distribution d = dists_[q].value_or(Distribution{});
      xi[q] = d.shape == Distribution::Shape::uniform ? 2 * uniform01(rng_) - 1 : standard_normal(rng_);
      values[q] = dists_[q] ? realize(d, nominal_[q], xi[q]) : nominal_[q];
      variates[q] = dists_[q] ? xi[q] : 0.0;
    }
    if (in_property_domain(values)) return;
    ++rejected_;
    if (attempt + 1 >= max_redraws_)
      throw std::runtime_error(fmt::format("sample {}: {} draws in a row fell outside the model's domain; the distributions are too wide "
                                           "for this substrate", k + 1, max_redraws_));
  }
}

std::uint64_t derived_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);  // splitmix64
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace screwprop
