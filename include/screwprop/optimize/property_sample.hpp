#pragma once
// Seeded samples of the uncertain soil and contact properties (c, phi_F, rho, mu1, mu2) around their nominal
// values: plain Monte Carlo or Latin hypercube, the same numbers on every platform. One sampler for the
// uncertainty study (docs/batch.md) and the reliability-based design (docs/optimize.md).
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <string_view>
#include <vector>

namespace screwprop {

/// A distribution of one uncertain property, around its nominal value.
struct Distribution {
  enum class Shape { normal, lognormal, uniform } shape = Shape::normal;
  double cv = 0;        ///< relative spread: sd / nominal (normal, lognormal), half width / nominal (uniform)
  double sd = 0;        ///< absolute sd (normal) in SI, used instead of cv when > 0
};

/// How the draws are spread: independent draws, or one draw in each of n equal-probability strata of every
/// property, the strata paired at random (McKay, Beckman and Conover 1979).
enum class Sampling { monte_carlo, latin_hypercube };

/// The properties that can be uncertain, in the order they are drawn.
inline constexpr int kUncertainCount = 5;
inline constexpr std::array<std::string_view, kUncertainCount> kUncertainProperties{
    "cohesion", "friction_angle", "density", "mu_drive", "mu_substrate"};
using PropertyValues = std::array<double, kUncertainCount>;
/// Per property its distribution, or none: the property stays at its nominal value.
using PropertyDistributions = std::array<std::optional<Distribution>, kUncertainCount>;

/// u in [0, 1) from 53 random bits, and a standard normal by Box-Muller: the same numbers on every platform
/// (std:: distributions are implementation-defined).
double uniform01(std::mt19937_64& rng);
double standard_normal(std::mt19937_64& rng);
/// Standard normal distribution function and its inverse (Acklam's rational start, one Halley step: ~1e-15).
double normal_cdf(double x);
double normal_quantile(double p);

/// The absolute spread of `d` around `nominal` (>= 0): sd, or cv x |nominal|.
double spread(const Distribution& d, double nominal);

/// The value of a property of distribution `d` around `nominal` whose standard variate is xi (a standard normal
/// for normal and lognormal, uniform on [-1, 1] for uniform). On T for derivatives in the nominal value (the
/// variate held fixed); nominal values are >= 0 in the model's domain.
template <class T>
T realize(const Distribution& d, const T& nominal, double xi) {
  using std::exp;
  using std::log;
  using std::sqrt;
  const double nom = [&] {
    if constexpr (std::is_arithmetic_v<T>) return nominal;
    else if constexpr (std::is_arithmetic_v<typename T::Scalar>) return nominal.value();
    else return nominal.value().value();
  }();
  if (!(d.sd > 0) && !(d.cv * nom != 0)) return nominal;  // no spread (and no 0/0 in the lognormal's cv)
  const T sd = d.sd > 0 ? T(0.0 * nominal + d.sd) : T((nom < 0 ? -d.cv : d.cv) * nominal);
  switch (d.shape) {
    case Distribution::Shape::normal: return nominal + sd * xi;
    case Distribution::Shape::lognormal: {
      // Mean `nominal`, coefficient of variation sd / nominal.
      const T cv = sd / nominal, s2 = log(1.0 + cv * cv);
      return nominal * exp(-0.5 * s2 + sqrt(s2) * xi);
    }
    case Distribution::Shape::uniform: return nominal + sd * xi;
  }
  return nominal;
}

/// The model's domain of the properties: c >= 0, 0 < phi_F < 90 deg, rho > 0, mu1 >= 0, mu2 >= 0.
bool in_property_domain(const PropertyValues& x);

/// Draws of the five properties, one row at a time (draw k = 0 .. n - 1 in order).
///
/// monte_carlo: per row, five draws in the fixed order of kUncertainProperties from one mt19937_64 (a property
/// without a distribution draws too and keeps its nominal value, so a row does not depend on which properties
/// are uncertain); a row outside the model's domain is drawn again (`rejected` counts those), at most
/// `max_redraws` times in a row (then std::runtime_error).
/// latin_hypercube: for each uncertain property a seeded random permutation of the n strata; row k takes
/// u = (stratum + U) / n with U uniform in (0, 1), mapped through the distribution truncated to the model's
/// domain (the same conditional distribution rejection gives, stratum by stratum); `truncated_mass` is the
/// probability the truncation removes (the expected rejection rate of Monte Carlo).
class PropertySampler {
 public:
  PropertySampler(PropertyDistributions dists, PropertyValues nominal, std::size_t n, std::uint64_t seed, Sampling sampling,
                  int max_redraws = 100);
  /// The next row: its values and standard variates (0 for a property without a distribution).
  void next(PropertyValues& values, PropertyValues& variates);
  int rejected() const { return rejected_; }
  double truncated_mass() const { return truncated_mass_; }
  std::size_t drawn() const { return row_; }

 private:
  PropertyDistributions dists_;
  PropertyValues nominal_;
  std::size_t n_;
  Sampling sampling_;
  int max_redraws_;
  std::mt19937_64 rng_;
  std::size_t row_ = 0;
  int rejected_ = 0;
  double truncated_mass_ = 0;
  std::array<std::vector<std::uint32_t>, kUncertainCount> strata_;  // latin_hypercube: stratum of row k
  std::array<double, kUncertainCount> cdf_lo_{}, cdf_hi_{};       // latin_hypercube: the domain in u
};

/// A seed for an independent stream derived from `seed` (splitmix64), e.g. a verification sample's.
std::uint64_t derived_seed(std::uint64_t seed, std::uint64_t stream);

}  // namespace screwprop
