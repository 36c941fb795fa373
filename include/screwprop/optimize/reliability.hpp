#pragma once
// Reliability-based design (docs/optimize.md "Reliability-based design"): the soil check of every substrate
// must hold with a stated probability over the scatter of c, phi_F, rho, mu1 and mu2. A fixed seeded sample
// of N draws turns the probability into a smooth function of the design (sample-average approximation): the
// kernel-smoothed upper quantile of ln(SF U_i) over the draws, <= 0, with exact derivatives through the
// model's own formulas. A fresh independent Monte Carlo at the optimum reports what reliability the design has.
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

#include "screwprop/model/geometry.hpp"
#include "screwprop/model/parameters.hpp"
#include "screwprop/optimize/property_sample.hpp"

namespace screwprop {

/// The `optimize.reliability:` block.
struct ReliabilitySpec {
  double target = 0.95;            ///< P(SF U <= 1) the design must reach on every substrate, in (0, 1)
  int samples = 200;               ///< N, the draws of the fixed sample (>= 10)
  std::uint64_t seed = 1;          ///< the fixed sample's seed
  Sampling sampling = Sampling::monte_carlo;
  int verification_samples = 10000;  ///< draws of the fresh Monte Carlo at the optimum
  /// Per property name of kUncertainProperties; a substrate file's own `distributions:` stand in for the
  /// soil keys this leaves out (substrate_distributions, by substrate name).
  std::map<std::string, Distribution> distributions;
  std::map<std::string, std::map<std::string, Distribution>> substrate_distributions;
};

/// The distributions of the five properties on substrate `name` (nullopt: not uncertain).
PropertyDistributions distributions_for(const ReliabilitySpec& spec, const std::string& name);

/// The kernel-smoothed upper quantile at `level` of the values y: the root q of
///   (1/N) sum_i Phi((q - y'_i) / h) = level,   y'_i = m + (y_i - m) / sqrt(1 + b^2),   h = b s / sqrt(1 + b^2),
/// m and s^2 the sample's mean and variance (s floored at 1e-9), b = N^(-1/3). The shrink of y'_i towards m
/// and the bandwidth together keep the smoothed distribution's variance equal to the sample's (s^2/(1+b^2) + h^2 = s^2) (a plain kernel estimate adds h^2 and
/// biases an upper quantile upwards). Smooth in the y_i; on AutoDiff types its derivatives are exact: the root
/// is found in double, then two Newton steps in T give its first and second derivatives (each Newton step
/// doubles the number of correct Taylor orders).
template <class T>
T smoothed_quantile(const std::vector<T>& y, double level);

/// The fixed sample of a run: per substrate, N draws as standard variates (and values, at the nominal
/// properties), and the smoothed-quantile row on them.
class ReliabilityConstraint {
 public:
  /// Throws DesignError naming the optimize.reliability key at fault.
  ReliabilityConstraint(ReliabilitySpec spec, const std::vector<Substrate>& substrates, const Contact& contact);

  const ReliabilitySpec& spec() const { return spec_; }
  int samples() const { return spec_.samples; }
  /// The draws' property values on substrate k (at the nominal values the problem was built with).
  const std::vector<PropertyValues>& values(int k) const { return values_.at(k); }

  /// The row of substrate k: the smoothed `target` quantile of ln(SF tau_max_i / tau_sub_i) over the draws
  /// (eq 61-66 per draw, N_i by eq 51 with the draw's mu1), <= 0. The draws follow the nominal values
  /// (`soil`, `contact`) with their standard variates held fixed, so the parameter derivatives are those of
  /// the fixed-variate sample.
  template <class T>
  T log_quantile(const GeometryT<T>& g, const T& drive_load, const SubstrateT<T>& soil, const ContactT<T>& contact,
                 const T& safety_factor, int k, FailureCriterion criterion) const;

 private:
  ReliabilitySpec spec_;
  std::vector<PropertyDistributions> dists_;            // per substrate
  std::vector<std::vector<PropertyValues>> variates_;   // per substrate, per draw
  std::vector<std::vector<PropertyValues>> values_;     // per substrate, per draw
};

/// What a design's reliability on one substrate is.
struct ReliabilityReport {
  std::string substrate;
  double target = 0;
  int samples = 0;                ///< N of the fixed sample
  std::string sampling;           ///< monte_carlo | lhs
  double quantile_utilization = 0;  ///< SF x the smoothed target-quantile of U over the fixed sample (<= 1 at a design that holds)
  double sample_reliability = 0;  ///< the fraction of the fixed sample's draws with SF U <= 1
  double sample_standard_error = 0;  ///< sqrt(target (1 - target) / N): the sampling error of the fixed sample
  int fresh_samples = 0;          ///< draws of the fresh independent Monte Carlo
  std::uint64_t fresh_seed = 0;
  double fresh_reliability = 0;   ///< the fraction of the fresh draws with SF U <= 1
  double fresh_standard_error = 0;  ///< sqrt(R (1 - R) / n) of the fresh estimate
  bool active = false;  ///< the chance row binds: quantile_utilization = 1 to 1e-6
  /// Active: |fresh - target| <= 3 sqrt(sample_se^2 + fresh_se^2), the target is hit to the sampling error;
  /// inactive: fresh >= target - that bound, the target is reached.
  bool within_sampling_error = false;
  double nominal_utilization = 0;  ///< U at the nominal properties
};

/// The reliability of design `v` on substrate k: the fixed sample's draws recomputed with the model's check
/// (check_batch; a draw outside the model's domain counts as a failure), the smoothed quantile from those U,
/// and a fresh Monte Carlo of spec.verification_samples draws from an independent stream.
ReliabilityReport reliability_report(const ReliabilityConstraint& c, const Vehicle& v, const Substrate& s, int k,
                                     double safety_factor);

}  // namespace screwprop
