#include "screwprop/batch/uncertainty.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "screwprop/batch/limits.hpp"
#include "screwprop/model/check.hpp"
#include "screwprop/model/design_batch.hpp"
#include "screwprop/model/payload.hpp"

namespace screwprop {

namespace {
// Draws evaluated together (payload_batch), and between two looks at the cancel flag.
constexpr std::size_t kChunk = 1024;

// Uniform in [0, 1) and standard normal from 53-bit integers: the same numbers on every platform
// (std:: distributions are implementation-defined).
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
double standard_normal(std::mt19937_64& rng) {
  double u1 = uniform01(rng);
  while (u1 <= 0) u1 = uniform01(rng);
  const double u2 = uniform01(rng);
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);  // Box-Muller
}
double draw(const Distribution& d, double nominal, std::mt19937_64& rng) {
  const double sd = d.sd > 0 ? d.sd : d.cv * std::abs(nominal);
  switch (d.shape) {
    case Distribution::Shape::normal: return nominal + sd * standard_normal(rng);
    case Distribution::Shape::lognormal: {
      // Mean `nominal`, coefficient of variation sd / nominal.
      const double cv = sd / nominal, s2 = std::log(1 + cv * cv);
      return nominal * std::exp(-0.5 * s2 + std::sqrt(s2) * standard_normal(rng));
    }
    case Distribution::Shape::uniform: return nominal + sd * (2 * uniform01(rng) - 1);
  }
  return nominal;
}
}  // namespace

double ReliabilityResult::probability_of_failure(double payload) const {
  const auto it = std::upper_bound(sample_payloads.begin(), sample_payloads.end(), payload);
  return static_cast<double>(it - sample_payloads.begin()) / static_cast<double>(sample_payloads.size());
}

ReliabilityResult reliability_study(const Vehicle& v, const Substrate& s, const UncertaintySpec& spec,
                                    const std::atomic<bool>* cancel) {
  ReliabilityResult out;
  const PayloadResult nominal = max_payload(v, s);
  out.nominal_payload = nominal.status == PayloadStatus::ok ? nominal.max_payload : nominal.status == PayloadStatus::unbounded ? INFINITY : 0;
  std::mt19937_64 rng(spec.seed);
  auto get = [&](const char* key) -> const Distribution* {
    const auto it = spec.distributions.find(key);
    return it == spec.distributions.end() ? nullptr : &it->second;
  };
  // A chunk of draws, then their maximum payloads through payload_batch (the random stream depends on the
  // domain checks only, never on the model, so the samples are those of one draw and one payload at a time).
  const char* const names[] = {"cohesion", "friction_angle", "density", "mu_drive", "mu_substrate"};
  const char* const batch_names[] = {"substrate.cohesion", "substrate.friction_angle", "substrate.density", "contact.mu_drive",
                                     "contact.mu_substrate"};
  std::vector<BatchKey> keys;
  std::vector<std::vector<double>> values;
  for (int q = 0; q < 5; ++q)
    if (get(names[q])) keys.push_back(*batch_key(batch_names[q])), values.emplace_back();
  const std::size_t samples = static_cast<std::size_t>(spec.samples);
  std::vector<PayloadPoint> points(std::min(samples, kChunk));
  out.sample_payloads.reserve(samples);
  for (std::size_t first = 0; first < samples; first += kChunk) {
    const std::size_t count = std::min(kChunk, samples - first);
    for (auto& col : values) col.clear();
    for (std::size_t k = first; k < first + count; ++k) {
      for (int attempt = 0;; ++attempt) {
        // Always five draws in the same order, so a sample does not depend on which properties are uncertain.
        const double draws[] = {draw(get("cohesion") ? *get("cohesion") : Distribution{}, s.cohesion, rng),
                                draw(get("friction_angle") ? *get("friction_angle") : Distribution{}, s.friction_angle, rng),
                                draw(get("density") ? *get("density") : Distribution{}, s.density, rng),
                                draw(get("mu_drive") ? *get("mu_drive") : Distribution{}, v.contact.mu_drive, rng),
                                draw(get("mu_substrate") ? *get("mu_substrate") : Distribution{}, v.contact.mu_substrate, rng)};
        const double centre[] = {s.cohesion, s.friction_angle, s.density, v.contact.mu_drive, v.contact.mu_substrate};
        double x[5];
        for (int q = 0; q < 5; ++q) x[q] = get(names[q]) ? draws[q] : centre[q];
        const bool valid = x[0] >= 0 && x[1] > 0 && x[1] < std::numbers::pi / 2 && x[2] > 0 && x[3] >= 0 && x[4] >= 0;
        if (!valid) {
          ++out.rejected;
          if (attempt + 1 >= kMaxRedraws)
            throw std::runtime_error(fmt::format("sample {}: {} draws in a row fell outside the model's domain; the distributions are too wide "
                                                 "for this substrate", k + 1, kMaxRedraws));
          continue;
        }
        std::size_t col = 0;
        for (int q = 0; q < 5; ++q)
          if (get(names[q])) values[col++].push_back(x[q]);
        break;
      }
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
          out.sample_payloads.push_back(0.0);  // e.g. a self-locking helix with this mu1: no motion at all
          ++out.no_motion;
          continue;
        }
      }
      out.sample_payloads.push_back(r.status == PayloadStatus::ok ? r.max_payload
                                    : r.status == PayloadStatus::unbounded ? std::numeric_limits<double>::infinity() : 0.0);
    }
  }
  const double rate = static_cast<double>(out.rejected) / static_cast<double>(out.rejected + spec.samples);
  if (rate > kMaxRejectionRate)
    throw std::runtime_error(fmt::format("{:.1f}% of the draws fell outside the model's domain (limit {:.0f}%): the distributions are too "
                                         "wide for this substrate, and the redrawn samples would not follow them",
                                         100 * rate, 100 * kMaxRejectionRate));
  std::sort(out.sample_payloads.begin(), out.sample_payloads.end());
  // P(failure at m) = #{m*_i <= m} / n stays <= 1 - R exactly while m < m*_(k), the (k+1)-th smallest sample,
  // k = floor((1 - R) n): that sample is the reliable payload (a supremum, approached from below).
  const std::size_t n = out.sample_payloads.size();
  const std::size_t k = static_cast<std::size_t>(std::floor((1 - spec.reliability) * static_cast<double>(n)));
  out.reliable_payload = out.sample_payloads[std::min(k, n - 1)];
  out.probability_at_nominal = out.probability_of_failure(out.nominal_payload);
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

}  // namespace screwprop
