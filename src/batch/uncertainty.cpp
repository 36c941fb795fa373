#include "screwprop/batch/uncertainty.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "screwprop/batch/limits.hpp"
#include "screwprop/model/check.hpp"
#include "screwprop/model/design_batch.hpp"
#include "screwprop/model/payload.hpp"
#include "screwprop/model/units.hpp"

namespace screwprop {

namespace {
// Draws evaluated together (payload_batch), and between two looks at the cancel flag.
constexpr std::size_t kChunk = 1024;

const char* const kBatchNames[] = {"substrate.cohesion", "substrate.friction_angle", "substrate.density", "contact.mu_drive",
                                   "contact.mu_substrate"};

PropertyDistributions distributions_of(const UncertaintySpec& spec) {
  PropertyDistributions d;
  for (int q = 0; q < kUncertainCount; ++q)
    if (const auto it = spec.distributions.find(std::string(kUncertainProperties[q])); it != spec.distributions.end()) d[q] = it->second;
  return d;
}

// `n` rows of the sampler (the rows of one draw and one payload at a time: the stream depends on the domain
// checks only, never on the model).
std::vector<PropertyValues> draw_rows(PropertySampler& sampler, std::size_t n) {
  std::vector<PropertyValues> rows(n);
  PropertyValues xi;
  for (auto& r : rows) sampler.next(r, xi);
  return rows;
}

// m* of every row through payload_batch, the uncertain keys only set; 0 for a draw the model rejects
// (DesignError: no motion, counted in `no_motion`), inf for an unbounded one.
std::vector<double> payloads_of(const Vehicle& v, const Substrate& s, const PropertyDistributions& d,
                                const std::vector<PropertyValues>& rows, int& no_motion, const std::atomic<bool>* cancel) {
  std::vector<BatchKey> keys;
  std::vector<int> which;
  for (int q = 0; q < kUncertainCount; ++q)
    if (d[q]) keys.push_back(*batch_key(kBatchNames[q])), which.push_back(q);
  std::vector<std::vector<double>> values(keys.size());
  std::vector<PayloadPoint> points(std::min(rows.size(), kChunk));
  std::vector<double> out;
  out.reserve(rows.size());
  for (std::size_t first = 0; first < rows.size(); first += kChunk) {
    const std::size_t count = std::min(kChunk, rows.size() - first);
    for (std::size_t c = 0; c < keys.size(); ++c) {
      values[c].clear();
      for (std::size_t k = first; k < first + count; ++k) values[c].push_back(rows[k][which[c]]);
    }
    if (cancel && cancel->load()) throw std::runtime_error("uncertainty study cancelled");
    std::vector<const double*> ptrs;
    for (const auto& col : values) ptrs.push_back(col.data());
    const DesignBatch batch{&v, &s, keys, ptrs, count};
    payload_batch(batch, 0, count, points.data());
    for (std::size_t i = 0; i < count; ++i) {
      PayloadResult r = points[i].payload;
      if (points[i].invalid) {
        // The scalar path for what the batch refused, so that a DesignError means no motion as before.
        Vehicle vv;
        Substrate ss;
        std::string why;
        try {
          if (!batch.design(i, vv, ss, why)) throw DesignError("", why);
          r = max_payload(vv, ss);
        } catch (const DesignError&) {
          out.push_back(0.0);  // e.g. a self-locking helix with this mu1: no motion at all
          ++no_motion;
          continue;
        }
      }
      out.push_back(r.status == PayloadStatus::ok ? r.max_payload
                    : r.status == PayloadStatus::unbounded ? std::numeric_limits<double>::infinity() : 0.0);
    }
  }
  return out;
}
}  // namespace

double ReliabilityResult::probability_of_failure(double payload) const {
  const auto it = std::upper_bound(sample_payloads.begin(), sample_payloads.end(), payload);
  return static_cast<double>(it - sample_payloads.begin()) / static_cast<double>(sample_payloads.size());
}

std::optional<std::vector<std::pair<double, double>>> sobol_indices(const std::vector<double>& f_a, const std::vector<double>& f_b,
                                                                   const std::vector<std::vector<double>>& f_ab) {
  const std::size_t n = f_a.size();
  auto finite = [](const std::vector<double>& f) { return std::all_of(f.begin(), f.end(), [](double x) { return std::isfinite(x); }); };
  if (n < 2 || f_b.size() != n || !finite(f_a) || !finite(f_b)) return std::nullopt;
  double mean = 0;
  for (std::size_t j = 0; j < n; ++j) mean += f_a[j] + f_b[j];
  mean /= 2.0 * static_cast<double>(n);
  double var = 0;
  for (std::size_t j = 0; j < n; ++j) var += (f_a[j] - mean) * (f_a[j] - mean) + (f_b[j] - mean) * (f_b[j] - mean);
  var /= 2.0 * static_cast<double>(n);
  if (!(var > 0)) return std::nullopt;
  std::vector<std::pair<double, double>> out;
  for (const auto& f : f_ab) {
    if (f.size() != n || !finite(f)) return std::nullopt;
    double first = 0, total = 0;
    for (std::size_t j = 0; j < n; ++j) {
      first += f_b[j] * (f[j] - f_a[j]);            // Saltelli 2010
      total += (f_a[j] - f[j]) * (f_a[j] - f[j]);  // Jansen 1999
    }
    out.emplace_back(first / static_cast<double>(n) / var, total / (2.0 * static_cast<double>(n)) / var);
  }
  return out;
}

ReliabilityResult reliability_study(const Vehicle& v, const Substrate& s, const UncertaintySpec& spec,
                                    const std::atomic<bool>* cancel) {
  ReliabilityResult out;
  const PayloadResult nominal = max_payload(v, s);
  out.nominal_payload = nominal.status == PayloadStatus::ok ? nominal.max_payload : nominal.status == PayloadStatus::unbounded ? INFINITY : 0;
  const PropertyDistributions d = distributions_of(spec);
  const PropertyValues centre{s.cohesion, s.friction_angle, s.density, v.contact.mu_drive, v.contact.mu_substrate};
  const std::size_t samples = static_cast<std::size_t>(spec.samples);
  PropertySampler sampler(d, centre, samples, spec.seed, spec.sampling, kMaxRedraws);
  out.inputs = draw_rows(sampler, samples);
  out.rejected = sampler.rejected();
  out.truncated_mass = sampler.truncated_mass();
  const double rate = spec.sampling == Sampling::latin_hypercube
                          ? out.truncated_mass
                          : static_cast<double>(out.rejected) / static_cast<double>(out.rejected + spec.samples);
  if (rate > kMaxRejectionRate)
    throw std::runtime_error(fmt::format("{:.1f}% of the draws fell outside the model's domain (limit {:.0f}%): the distributions are too "
                                         "wide for this substrate, and the redrawn samples would not follow them",
                                         100 * rate, 100 * kMaxRejectionRate));
  out.draw_payloads = payloads_of(v, s, d, out.inputs, out.no_motion, cancel);
  out.sample_payloads = out.draw_payloads;
  std::sort(out.sample_payloads.begin(), out.sample_payloads.end());
  // P(failure at m) = #{m*_i <= m} / n stays <= 1 - R exactly while m < m*_(k), the (k+1)-th smallest sample,
  // k = floor((1 - R) n): that sample is the reliable payload (a supremum, approached from below).
  const std::size_t n = out.sample_payloads.size();
  const std::size_t k = static_cast<std::size_t>(std::floor((1 - spec.reliability) * static_cast<double>(n)));
  out.reliable_payload = out.sample_payloads[std::min(k, n - 1)];
  out.probability_at_nominal = out.probability_of_failure(out.nominal_payload);
  if (!spec.sobol) return out;
  // Pick-freeze: an independent sample B of the same kind, and per uncertain property A with its column from B.
  PropertySampler second(d, centre, samples, derived_seed(spec.seed, 2), spec.sampling, kMaxRedraws);
  const std::vector<PropertyValues> b = draw_rows(second, samples);
  int ignored = 0;
  const std::vector<double> f_b = payloads_of(v, s, d, b, ignored, cancel);
  std::vector<std::vector<double>> f_ab;
  std::vector<std::string> names;
  for (int q = 0; q < kUncertainCount; ++q) {
    if (!d[q]) continue;
    std::vector<PropertyValues> mixed = out.inputs;
    for (std::size_t j = 0; j < samples; ++j) mixed[j][q] = b[j][q];
    f_ab.push_back(payloads_of(v, s, d, mixed, ignored, cancel));
    names.emplace_back(kUncertainProperties[q]);
  }
  if (const auto idx = sobol_indices(out.draw_payloads, f_b, f_ab)) {
    out.sobol.emplace();
    for (std::size_t i = 0; i < names.size(); ++i) out.sobol->push_back({names[i], (*idx)[i].first, (*idx)[i].second});
  }
  return out;
}

std::string reliability_csv(const ReliabilityResult& r) {
  double top = 0;
  for (double m : r.sample_payloads)
    if (std::isfinite(m)) top = std::max(top, m);
  top = std::max(top, std::isfinite(r.nominal_payload) ? r.nominal_payload : 0.0) * 1.5;
  std::string out = "payload_kg,probability_of_failure\n";
  for (int i = 0; i <= 200; ++i) {
    const double m = top * i / 200;
    out += fmt::format("{:.10g},{:.10g}\n", m, r.probability_of_failure(m));
  }
  return out;
}

std::string samples_csv(const ReliabilityResult& r) {
  std::string out = "draw,cohesion_pa,friction_angle_deg,density_kgm3,mu_drive,mu_substrate,max_payload_kg\n";
  for (std::size_t i = 0; i < r.inputs.size(); ++i) {
    const PropertyValues& x = r.inputs[i];
    out += fmt::format("{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}\n", i + 1, x[0], x[1] * kDegreesPerRadian, x[2],
                       x[3], x[4], r.draw_payloads[i]);
  }
  return out;
}

}  // namespace screwprop
