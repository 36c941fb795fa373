#include "screwprop/optimize/reliability.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <optional>
#include <limits>
#include <numbers>

#include "screwprop/model/autodiff.hpp"
#include "screwprop/model/check.hpp"
#include "screwprop/model/design_batch.hpp"
#include "screwprop/model/steady_state.hpp"

namespace screwprop {

namespace {
constexpr double kInvSqrt2Pi = 0.3989422804014327;
constexpr double kSpreadFloor = 1e-9;  // s of smoothed_quantile: a sample without scatter still has a bandwidth
constexpr double kMaxOutsideDomain = 0.2;  // the share of draws outside the model's domain a sample may lose

template <class T>
double value_of_t(const T& x) {
  if constexpr (std::is_arithmetic_v<T>) return x;
  else return value_of_t(x.value());
}

template <class S>
S normal_pdf_t(const S& x) {
  using std::exp;
  return exp(-0.5 * x * x) * kInvSqrt2Pi;
}
// Phi on double and on (nested) AutoDiff: the value's Phi, each derivative times phi of the value.
template <class T>
T normal_cdf_t(const T& x) {
  if constexpr (std::is_arithmetic_v<T>) {
    return normal_cdf(x);
  } else {
    T r = x;
    r.value() = normal_cdf_t(x.value());
    const auto pdf = normal_pdf_t(x.value());
    for (Eigen::Index a = 0; a < r.derivatives().size(); ++a) r.derivatives()[a] = x.derivatives()[a] * pdf;
    return r;
  }
}
}  // namespace

template <class T>
T smoothed_quantile(const std::vector<T>& y, double level) {
  using std::sqrt;
  const double n = static_cast<double>(y.size());
  T mean = 0.0 * y.front();
  for (const T& v : y) mean += v;
  mean /= n;
  T var = 0.0 * y.front();
  for (const T& v : y) var += (v - mean) * (v - mean);
  var /= n;
  const double b = std::pow(n, -1.0 / 3.0), shrink = 1 / std::sqrt(1 + b * b);
  // Shrunk values (variance s^2/(1+b^2)) plus the kernel (h^2 = b^2 s^2/(1+b^2)) give the sample's s^2 exactly.
  const T h = b * shrink * sqrt(var + kSpreadFloor * kSpreadFloor);
  std::vector<T> ys(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) ys[i] = mean + (y[i] - mean) * shrink;
  // The root in double: F(q) = mean Phi((q - y'_i)/h) - level is increasing; bisection, then Newton.
  std::vector<double> yd(ys.size());
  for (std::size_t i = 0; i < ys.size(); ++i) yd[i] = value_of_t(ys[i]);
  const double hd = value_of_t(h);
  auto F = [&](double q) {
    double s = 0, ds = 0;
    for (double v : yd) s += normal_cdf((q - v) / hd), ds += kInvSqrt2Pi * std::exp(-0.5 * (q - v) * (q - v) / (hd * hd)) / hd;
    return std::pair{s / n - level, ds / n};
  };
  double lo = *std::min_element(yd.begin(), yd.end()) - 40 * hd, hi = *std::max_element(yd.begin(), yd.end()) + 40 * hd;
  double q = 0.5 * (lo + hi);
  for (int it = 0; it < 200; ++it) {
    const auto [f, df] = F(q);
    if (f > 0) hi = q; else lo = q;
    double next = df > 0 ? q - f / df : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - q) <= 1e-15 * std::max(1.0, std::abs(q)) || hi - lo <= 1e-15 * std::max(1.0, std::abs(q))) {
      q = next;
      break;
    }
    q = next;
  }
  if constexpr (std::is_arithmetic_v<T>) {
    return q;
  } else {
    // Two Newton steps in T from the root: exact first and second derivatives by the implicit function theorem.
    T qt = 0.0 * y.front() + q;
    for (int step = 0; step < 2; ++step) {
      T f = 0.0 * y.front(), df = 0.0 * y.front();
      for (const T& v : ys) {
        const T t = (qt - v) / h;
        f += normal_cdf_t(t);
        df += normal_pdf_t(t) / h;
      }
      qt = qt - (f / n - level) / (df / n);
    }
    return qt;
  }
}

PropertyDistributions distributions_for(const ReliabilitySpec& spec, const std::string& name) {
  PropertyDistributions d;
  const auto own = spec.substrate_distributions.find(name);
  for (int q = 0; q < kUncertainCount; ++q) {
    const std::string key(kUncertainProperties[q]);
    if (const auto it = spec.distributions.find(key); it != spec.distributions.end()) d[q] = it->second;
    else if (own != spec.substrate_distributions.end())
      if (const auto jt = own->second.find(key); jt != own->second.end()) d[q] = jt->second;
  }
  return d;
}

ReliabilityConstraint::ReliabilityConstraint(ReliabilitySpec spec, const std::vector<Substrate>& substrates,
                                             const Contact& contact)
    : spec_(std::move(spec)) {
  if (!(spec_.target > 0 && spec_.target < 1))
    throw DesignError("optimize.reliability.target", fmt::format("must lie in (0, 1) (got {})", spec_.target));
  if (spec_.samples < 10) throw DesignError("optimize.reliability.samples", fmt::format("must be at least 10 (got {})", spec_.samples));
  if (spec_.verification_samples < 1)
    throw DesignError("optimize.reliability.verification_samples", "must be at least 1");
  for (const auto& [key, d] : spec_.distributions)
    if (std::find(kUncertainProperties.begin(), kUncertainProperties.end(), key) == kUncertainProperties.end())
      throw DesignError("optimize.reliability.distributions." + key,
                        fmt::format("not an uncertain property: one of {}", fmt::join(kUncertainProperties, " | ")));
  for (const auto& s : substrates) {
    const PropertyDistributions d = distributions_for(spec_, s.name);
    if (std::none_of(d.begin(), d.end(), [](const auto& x) { return x.has_value(); }))
      throw DesignError("optimize.reliability.distributions",
                        fmt::format("no property of substrate {} is uncertain: name at least one of {}", s.name,
                                    fmt::join(kUncertainProperties, " | ")));
    const PropertyValues nominal{s.cohesion, s.friction_angle, s.density, contact.mu_drive, contact.mu_substrate};
    std::vector<PropertyValues> xi(spec_.samples), x(spec_.samples);
    std::optional<PropertySampler> made;
    try {
      made.emplace(d, nominal, static_cast<std::size_t>(spec_.samples), spec_.seed, spec_.sampling);
      for (int i = 0; i < spec_.samples; ++i) made->next(x[i], xi[i]);
    } catch (const std::runtime_error& e) {
      throw DesignError("optimize.reliability.distributions", fmt::format("substrate {}: {}", s.name, e.what()));
    }
    PropertySampler& sampler = *made;
    // The uncertainty study's limit (batch/limits.hpp, kMaxRejectionRate): beyond it the sample would describe
    // the redraw rule rather than the distributions.
    const double rate = spec_.sampling == Sampling::latin_hypercube
                            ? sampler.truncated_mass()
                            : sampler.rejected() / static_cast<double>(sampler.rejected() + spec_.samples);
    if (rate > kMaxOutsideDomain)
      throw DesignError("optimize.reliability.distributions",
                        fmt::format("substrate {}: {:.1f}% of the draws fall outside the model's domain (limit {:.0f}%): the "
                                    "distributions are too wide for it", s.name, 100 * rate, 100 * kMaxOutsideDomain));
    dists_.push_back(d);
    variates_.push_back(std::move(xi));
    values_.push_back(std::move(x));
  }
}

template <class T>
T ReliabilityConstraint::log_quantile(const GeometryT<T>& g, const T& drive_load, const SubstrateT<T>& soil,
                                      const ContactT<T>& contact, const T& safety_factor, int k,
                                      FailureCriterion criterion) const {
  using std::log;
  const PropertyDistributions& d = dists_.at(k);
  const std::vector<PropertyValues>& xi = variates_.at(k);
  // Strength floor: a draw whose strength is not positive fails at any load; its y is held at the floor's.
  const double floor = 1e-9 * std::max(value_of_t(soil.cohesion), 100.0);
  std::vector<T> y;
  y.reserve(xi.size());
  for (const PropertyValues& v : xi) {
    SubstrateT<T> s;
    s.cohesion = soil.cohesion, s.friction_angle = soil.friction_angle, s.density = soil.density;
    ContactT<T> c = contact;
    if (d[0]) s.cohesion = realize(*d[0], soil.cohesion, v[0]);
    if (d[1]) s.friction_angle = realize(*d[1], soil.friction_angle, v[1]);
    if (d[2]) s.density = realize(*d[2], soil.density, v[2]);
    if (d[3]) c.mu_drive = realize(*d[3], contact.mu_drive, v[3]);
    if (d[4]) c.mu_substrate = realize(*d[4], contact.mu_substrate, v[4]);
    const T N = steady_normal_force(drive_load, g.pitch_angle, c.mu_drive);  // eq 51 with this draw's mu1
    const auto e = element_stresses(g, drive_load, N, c, s.density);
    const auto [lmin, lmax] = extreme_eigenvalues(e.tensor);
    const T tau = max_shear(lmin, lmax);                                                        // eq 64
    T strength = shear_strength<T>(normal_stress_at_max_shear(lmin, lmax), s, criterion);       // eq 65-66
    if (!(value_of_t(strength) > floor)) strength = 0.0 * strength + floor;
    y.push_back(log(safety_factor * tau) - log(strength));
  }
  return smoothed_quantile(y, spec_.target);
}

ReliabilityReport reliability_report(const ReliabilityConstraint& c, const Vehicle& v, const Substrate& s, int k,
                                     double safety_factor) {
  const ReliabilitySpec& spec = c.spec();
  ReliabilityReport r;
  r.substrate = s.name;
  r.target = spec.target;
  r.samples = spec.samples;
  r.sampling = spec.sampling == Sampling::latin_hypercube ? "lhs" : "monte_carlo";
  r.nominal_utilization = check_design(v, s).utilization;
  const char* const names[] = {"substrate.cohesion", "substrate.friction_angle", "substrate.density", "contact.mu_drive",
                               "contact.mu_substrate"};
  std::vector<BatchKey> keys;
  for (const char* n : names) keys.push_back(*batch_key(n));
  // SF U per draw of `rows` by the model's check; +inf for a draw outside the model's domain (it fails).
  auto utilizations = [&](const std::vector<PropertyValues>& rows) {
    std::vector<std::vector<double>> cols(kUncertainCount, std::vector<double>(rows.size()));
    for (std::size_t i = 0; i < rows.size(); ++i)
      for (int q = 0; q < kUncertainCount; ++q) cols[q][i] = rows[i][q];
    std::vector<const double*> ptrs;
    for (const auto& col : cols) ptrs.push_back(col.data());
    const DesignBatch batch{&v, &s, keys, ptrs, rows.size()};
    std::vector<double> u(rows.size());
    std::vector<unsigned char> state(rows.size());
    CheckColumns out;
    out.state = state.data();
    out.utilization = u.data();
    check_batch(batch, 0, rows.size(), out);
    for (std::size_t i = 0; i < rows.size(); ++i)
      u[i] = state[i] == kInvalidState || !std::isfinite(u[i]) || u[i] < 0 ? std::numeric_limits<double>::infinity()
                                                                           : safety_factor * u[i];
    return u;
  };
  auto holding = [](const std::vector<double>& u) {
    return static_cast<double>(std::count_if(u.begin(), u.end(), [](double x) { return x <= 1.0; })) /
           static_cast<double>(u.size());
  };
  const std::vector<double> u = utilizations(c.values(k));
  r.sample_reliability = holding(u);
  std::vector<double> y(u.size());
  const double cap = std::log(1e9);  // the row's floor on the strength, as a bound on ln(SF U)
  for (std::size_t i = 0; i < u.size(); ++i) y[i] = std::isfinite(u[i]) && u[i] > 0 ? std::min(std::log(u[i]), cap) : cap;
  r.quantile_utilization = std::exp(smoothed_quantile(y, spec.target));
  r.sample_standard_error = std::sqrt(spec.target * (1 - spec.target) / spec.samples);
  // The fresh Monte Carlo: an independent stream (derived_seed), plain draws.
  r.fresh_samples = spec.verification_samples;
  r.fresh_seed = derived_seed(spec.seed, 1);
  const PropertyValues nominal{s.cohesion, s.friction_angle, s.density, v.contact.mu_drive, v.contact.mu_substrate};
  PropertySampler fresh(distributions_for(spec, s.name), nominal, static_cast<std::size_t>(r.fresh_samples), r.fresh_seed,
                        Sampling::monte_carlo);
  std::vector<PropertyValues> rows(r.fresh_samples);
  PropertyValues xi;
  for (auto& row : rows) fresh.next(row, xi);
  r.fresh_reliability = holding(utilizations(rows));
  r.fresh_standard_error = std::sqrt(r.fresh_reliability * (1 - r.fresh_reliability) / r.fresh_samples);
  // An active row aims at the target; an inactive one (another substrate of an all-terrain run) only has to
  // reach it.
  r.active = std::abs(r.quantile_utilization - 1) <= 1e-6;
  const double bound = 3 * std::hypot(r.sample_standard_error, r.fresh_standard_error);
  r.within_sampling_error = r.active ? std::abs(r.fresh_reliability - r.target) <= bound : r.fresh_reliability >= r.target - bound;
  return r;
}

template double smoothed_quantile<double>(const std::vector<double>&, double);
template AutoDiff smoothed_quantile<AutoDiff>(const std::vector<AutoDiff>&, double);
template AutoDiff2 smoothed_quantile<AutoDiff2>(const std::vector<AutoDiff2>&, double);
#define SCREWPROP_LOG_QUANTILE(T)                                                                                        \
  template T ReliabilityConstraint::log_quantile<T>(const GeometryT<T>&, const T&, const SubstrateT<T>&, const ContactT<T>&, \
                                                    const T&, int, FailureCriterion) const;
SCREWPROP_LOG_QUANTILE(double)
SCREWPROP_LOG_QUANTILE(AutoDiff)
SCREWPROP_LOG_QUANTILE(AutoDiff2)
#undef SCREWPROP_LOG_QUANTILE

}  // namespace screwprop
