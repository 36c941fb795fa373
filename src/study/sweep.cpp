#include "screwprop/study/sweep.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "screwprop/config/problem_file.hpp"
#include "screwprop/model/check.hpp"
#include "screwprop/model/units.hpp"
#include "screwprop/study/design_points.hpp"

namespace screwprop {

namespace {
std::string unit_suffix(const std::string& key) {
  const KeySpec* spec = find_problem_key(key);
  if (!spec) return "";
  const auto& d = spec->dimension;
  if (d == dim::length) return "_m";
  if (d == dim::mass) return "_kg";
  if (d == dim::angle) return "_deg";
  if (d == dim::inertia) return "_kgm2";
  return "";
}
double display(const std::string& key, double si) {
  const KeySpec* spec = find_problem_key(key);
  return spec && spec->dimension == dim::angle ? si * kDegreesPerRadian : si;
}
}  // namespace

std::string_view sweep_status_name(SweepStatus s) {
  switch (s) {
    case SweepStatus::ok: return "ok";
    case SweepStatus::infeasible: return "infeasible";
    case SweepStatus::unbounded: return "unbounded";
    case SweepStatus::invalid: return "invalid";
    case SweepStatus::buried: return "buried";
    case SweepStatus::immobile: return "immobile";
  }
  return "?";
}

SweepStatus sweep_status(PayloadStatus s) {
  switch (s) {
    case PayloadStatus::ok: return SweepStatus::ok;
    case PayloadStatus::infeasible: return SweepStatus::infeasible;
    case PayloadStatus::unbounded: return SweepStatus::unbounded;
    case PayloadStatus::buried: return SweepStatus::buried;
    case PayloadStatus::immobile: return SweepStatus::immobile;
  }
  return SweepStatus::invalid;
}

SweepAxis parse_axis(const std::string& text, const Vehicle& base, const std::string& option) {
  const auto eq = text.find('=');
  auto fail = [&](const std::string& key, const std::string& msg) -> SweepAxis {
    throw ConfigError(option, key, 0, msg);
  };
  if (eq == std::string::npos) return fail(text, "takes KEY=LO:HI:N, e.g. drive.blade_height=0.5x:3x:6");
  SweepAxis axis;
  axis.key = text.substr(0, eq);
  const std::string range = text.substr(eq + 1);
  const auto c1 = range.find(':'), c2 = range.rfind(':');
  if (c1 == std::string::npos || c1 == c2) return fail(axis.key, fmt::format("range '{}' is not LO:HI:N", range));
  if (!find_problem_key(axis.key)) parse_value(axis.key, "0", option);  // throws with a did-you-mean
  if ((axis.key == "drive.pitch_length" && base.options.pitch_mode == PitchMode::fixed_angle) ||
      (axis.key == "drive.pitch_angle" && base.options.pitch_mode == PitchMode::fixed_length))
    return fail(axis.key, fmt::format("does not hold under model.pitch_mode = {}; set the other pitch mode",
                                      option_name(base.options.pitch_mode)));
  const double base_value = get_value(base, axis.key);
  auto bound = [&](std::string s) {
    if (!s.empty() && (s.back() == 'x' || s.back() == 'X')) {
      s.pop_back();
      try {
        std::size_t used = 0;
        const double f = std::stod(s, &used);
        if (used != s.size() || !std::isfinite(f)) throw std::invalid_argument(s);
        return f * base_value;
      } catch (const std::exception&) {
        fail(axis.key, fmt::format("'{}x' is not a factor of the file's value", s));
      }
    }
    return parse_value(axis.key, s, option);
  };
  const double lo = bound(range.substr(0, c1)), hi = bound(range.substr(c1 + 1, c2 - c1 - 1));
  int n = 0;
  try {
    std::size_t used = 0;
    n = std::stoi(range.substr(c2 + 1), &used);
    if (used != range.size() - c2 - 1) n = 0;
  } catch (const std::exception&) {
    n = 0;
  }
  if (n < 1 || n > 100000) return fail(axis.key, fmt::format("N in '{}' must be a whole number from 1 to 100000", range));
  if (n == 1 && lo != hi) return fail(axis.key, "with N = 1, LO and HI must be equal");
  for (int i = 0; i < n; ++i) {
    const double v = n == 1 ? lo : lo + (hi - lo) * i / (n - 1);
    axis.values.push_back(v);
    axis.factors.push_back(base_value != 0 && std::isfinite(base_value) ? v / base_value : std::nan(""));
  }
  return axis;
}

std::vector<SweepPoint> run_sweep(const Vehicle& base, const Substrate& sub, const SweepAxis& x, const SweepAxis& y,
                                  const std::atomic<bool>* cancel) {
  const std::size_t nx = x.values.size(), n = nx * y.values.size();
  std::vector<double> xs(n), ys(n);
  for (std::size_t i = 0; i < n; ++i) xs[i] = x.values[i % nx], ys[i] = y.values[i / nx];
  const std::optional<BatchKey> kx = batch_key(x.key), ky = batch_key(y.key);
  if (!kx || !ky) throw std::logic_error("run_sweep: an axis is not a numeric key");  // parse_axis checked them
  const BatchKey keys[] = {*kx, *ky};
  const double* values[] = {xs.data(), ys.data()};
  const DesignBatch batch{&base, &sub, keys, values, n};
  std::vector<SweepPoint> out;
  out.reserve(n);
  for_each_payload_chunk(
      batch, 1,
      [&](std::size_t first, std::span<const PayloadPoint> pts) {
        for (std::size_t k = 0; k < pts.size(); ++k) {
          const std::size_t i = first + k;
          out.push_back({xs[i], ys[i], x.factors[i % nx], y.factors[i / nx], point_status(pts[k]), pts[k].payload,
                         pts[k].message});
        }
      },
      cancel);
  return out;
}

std::string sweep_csv(const SweepAxis& x, const SweepAxis& y, const std::vector<SweepPoint>& points, bool tier_columns) {
  std::string out = fmt::format("{}{},{}{},x_factor,y_factor,max_payload_kg,status,utilization_at_max,message{}\n",
                                x.key, unit_suffix(x.key), y.key, unit_suffix(y.key),
                                tier_columns ? ",limit,sinkage_m,slip,bearing_utilization" : "");
  for (const auto& p : points) {
    const bool ok = p.payload.status == PayloadStatus::ok && p.status == SweepStatus::ok;
    std::string msg = p.message.empty() ? p.payload.reason : p.message;
    for (auto& ch : msg)
      if (ch == ',' || ch == '\n') ch = ';';
    out += fmt::format("{:.17g},{:.17g},{:.6g},{:.6g},{},{},{},{}", display(x.key, p.x), display(y.key, p.y),
                       p.x_factor, p.y_factor, ok ? fmt::format("{:.17g}", p.payload.max_payload) : "",
                       sweep_status_name(p.status), ok ? fmt::format("{:.17g}", p.payload.utilization_at_max) : "", msg);
    if (tier_columns) {
      const bool known = p.status != SweepStatus::invalid && p.status != SweepStatus::unbounded;
      const auto& at = p.payload.at_max;
      out += fmt::format(",{},{},{},{}", known ? limit_name(p.payload.limit) : "",
                         at ? fmt::format("{:.17g}", at->tier->sinkage) : "",
                         at ? fmt::format("{:.17g}", at->tier->slip) : "",
                         at ? fmt::format("{:.17g}", at->tier->bearing.utilization) : "");
    }
    out += "\n";
  }
  return out;
}

}  // namespace screwprop
