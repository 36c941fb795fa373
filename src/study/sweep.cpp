#include "screwprop/study/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iterator>
#include <thread>
#include <numbers>

#include "screwprop/config/problem_file.hpp"
#include "screwprop/config/quantity.hpp"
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
  auto bound = [&](const std::string& s) {
    if (is_factor_text(s)) {
      const auto f = parse_factor(s);
      if (!f) fail(axis.key, fmt::format("'{}' is not a factor of the file's value", s));
      return *f * base_value;
    }
    return parse_value(axis.key, s, option);
  };
  const double lo = bound(range.substr(0, c1)), hi = bound(range.substr(c1 + 1, c2 - c1 - 1));
  const int n = parse_axis_count(range.substr(c2 + 1));
  if (n < 1 || n > 100000) return fail(axis.key, fmt::format("N in '{}' must be a whole number from 1 to 100000", range));
  if (n == 1 && lo != hi) return fail(axis.key, "with N = 1, LO and HI must be equal");
  for (int i = 0; i < n; ++i) {
    const double v = n == 1 ? lo : lo + (hi - lo) * i / (n - 1);
    axis.values.push_back(v);
    axis.factors.push_back(base_value != 0 && std::isfinite(base_value) ? v / base_value : std::nan(""));
  }
  return axis;
}

void SweepSummary::add(const SweepPoint& p) {
  ++points;
  switch (p.status) {
    case SweepStatus::ok:
      ++ok;
      best_max_payload = std::max(best_max_payload, p.payload.max_payload);
      break;
    case SweepStatus::infeasible: ++infeasible; break;
    case SweepStatus::unbounded: ++unbounded; break;
    case SweepStatus::buried: ++buried; break;
    case SweepStatus::immobile: ++immobile; break;
    case SweepStatus::invalid: ++invalid; break;
  }
}

namespace {

// The batch side of a sweep's grid: its axes' keys, and the designs per slice (one round of chunks of every
// worker), the grid's values being made a slice at a time. A 1-D sweep (no y axis: an empty key) is one row
// of the grid, with x alone in the batch.
struct SweepGrid {
  bool one_d;
  std::size_t nx, n, key_count, slice;
  BatchKey keys[2];
  SweepGrid(const SweepAxis& x, const SweepAxis& y, int threads)
      : one_d(y.key.empty()),
        nx(x.values.size()),
        n(nx * (one_d ? 1 : y.values.size())),
        key_count(one_d ? 1 : 2),
        slice(kDesignChunk * (threads > 0 ? static_cast<std::size_t>(threads)
                                          : std::max(1u, std::thread::hardware_concurrency()))) {
    const std::optional<BatchKey> kx = batch_key(x.key), ky = one_d ? kx : batch_key(y.key);
    if (!kx || !ky) throw std::logic_error("run_sweep: an axis is not a numeric key");  // parse_axis checked them
    keys[0] = *kx;
    keys[1] = *ky;
  }
};

}  // namespace

SweepSummary stream_sweep(const Vehicle& base, const Substrate& sub, const SweepAxis& x, const SweepAxis& y,
                          const std::function<void(const SweepPoint&)>& row, int threads,
                          const std::atomic<bool>* cancel) {
  const SweepGrid grid(x, y, threads);
  const bool one_d = grid.one_d;
  const std::size_t nx = grid.nx, n = grid.n, slice = grid.slice, key_count = grid.key_count;
  const BatchKey* keys = grid.keys;
  std::vector<double> xs(std::min(slice, n)), ys(std::min(slice, n));
  SweepSummary summary;
  SweepPoint point;
  for (std::size_t first = 0; first < n; first += slice) {
    const std::size_t count = std::min(slice, n - first);
    for (std::size_t k = 0; k < count; ++k) {
      const std::size_t i = first + k;
      xs[k] = x.values[i % nx];
      ys[k] = one_d ? std::nan("") : y.values[i / nx];
    }
    const double* values[] = {xs.data(), ys.data()};
    const DesignBatch batch{&base, &sub, std::span(keys, key_count), std::span(values, key_count), count};
    for_each_payload_chunk(
        batch, threads,
        [&](std::size_t chunk_first, std::span<const PayloadPoint> pts) {
          for (std::size_t k = 0; k < pts.size(); ++k) {
            const std::size_t local = chunk_first + k, i = first + local;
            point.x = xs[local];
            point.y = ys[local];
            point.x_factor = x.factors[i % nx];
            point.y_factor = one_d ? std::nan("") : y.factors[i / nx];
            point.status = point_status(pts[k]);
            point.payload = pts[k].payload;
            point.message = pts[k].message;
            summary.add(point);
            row(point);
          }
        },
        cancel);
  }
  return summary;
}

std::vector<SweepPoint> run_sweep(const Vehicle& base, const Substrate& sub, const SweepAxis& x, const SweepAxis& y,
                                  const std::atomic<bool>* cancel) {
  std::vector<SweepPoint> out;
  out.reserve(x.values.size() * (y.key.empty() ? 1 : y.values.size()));
  stream_sweep(base, sub, x, y, [&](const SweepPoint& p) { out.push_back(p); }, 1, cancel);
  return out;
}

std::string sweep_csv_header(const SweepAxis& x, const SweepAxis& y, bool tier_columns) {
  const std::string tier = tier_columns ? ",limit,sinkage_m,slip,bearing_utilization" : "";
  if (y.key.empty())  // a 1-D sweep: no y columns
    return fmt::format("{}{},x_factor,max_payload_kg,status,utilization_at_max,message{}\n", x.key, unit_suffix(x.key), tier);
  return fmt::format("{}{},{}{},x_factor,y_factor,max_payload_kg,status,utilization_at_max,message{}\n", x.key,
                     unit_suffix(x.key), y.key, unit_suffix(y.key), tier);
}

void append_sweep_csv_row(std::string& out, const SweepAxis& x, const SweepAxis& y, const SweepPoint& p,
                          bool tier_columns) {
  const bool ok = p.payload.status == PayloadStatus::ok && p.status == SweepStatus::ok;
  std::string msg = p.message.empty() ? p.payload.reason : p.message;
  for (auto& ch : msg)
    if (ch == ',' || ch == '\n') ch = ';';
  auto it = std::back_inserter(out);
  if (y.key.empty())
    fmt::format_to(it, "{:.17g},{:.6g},", display(x.key, p.x), p.x_factor);
  else
    fmt::format_to(it, "{:.17g},{:.17g},{:.6g},{:.6g},", display(x.key, p.x), display(y.key, p.y), p.x_factor, p.y_factor);
  if (ok) fmt::format_to(it, "{:.17g}", p.payload.max_payload);
  fmt::format_to(it, ",{},", sweep_status_name(p.status));
  if (ok) fmt::format_to(it, "{:.17g}", p.payload.utilization_at_max);
  fmt::format_to(it, ",{}", msg);
  if (tier_columns) {
    const bool known = p.status != SweepStatus::invalid && p.status != SweepStatus::unbounded;
    const auto& at = p.payload.at_max;
    out += ',';
    if (known) out += limit_name(p.payload.limit);
    out += ',';
    if (at) fmt::format_to(it, "{:.17g}", at->tier->sinkage);
    out += ',';
    if (at) fmt::format_to(it, "{:.17g}", at->tier->slip);
    out += ',';
    if (at) fmt::format_to(it, "{:.17g}", at->tier->bearing.utilization);
  }
  out += '\n';
}

std::string sweep_csv(const SweepAxis& x, const SweepAxis& y, const std::vector<SweepPoint>& points, bool tier_columns) {
  std::string out = sweep_csv_header(x, y, tier_columns);
  for (const auto& p : points) append_sweep_csv_row(out, x, y, p, tier_columns);
  return out;
}

namespace {

constexpr std::size_t kCsvFlush = std::size_t{1} << 20;  // bytes handed to `write` at a time

// "{:.17g}" of fmt (printf's %.17g), by std::to_chars: the same characters, several times faster.
void append_g17(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17);
  out.append(buf, r.ptr);
}

// An axis's cells of every row, formatted once per value: "value," and "factor,". The absent y axis of a
// 1-D sweep (an empty key) has one value with empty cells: its rows have no y columns.
struct AxisCells {
  std::vector<std::string> value, factor;
  explicit AxisCells(const SweepAxis& a) {
    if (a.key.empty()) value = factor = {""};
    for (std::size_t i = 0; i < a.values.size() && !a.key.empty(); ++i) {
      value.push_back(fmt::format("{:.17g},", display(a.key, a.values[i])));
      factor.push_back(fmt::format("{:.6g},", a.factors[i]));
    }
  }
};

}  // namespace

SweepSummary stream_sweep_csv(const Vehicle& base, const Substrate& sub, const SweepAxis& x, const SweepAxis& y,
                              const std::function<void(std::string_view)>& write, int threads,
                              const std::atomic<bool>* cancel) {
  std::string out;
  out.reserve(kCsvFlush + 4096);
  auto flush_if_full = [&] {
    if (out.size() >= kCsvFlush) {
      write(out);
      out.clear();
    }
  };
  SweepSummary summary;
  if (tier_on(base)) {  // the tier's columns need the whole PayloadResult
    summary = stream_sweep(
        base, sub, x, y,
        [&](const SweepPoint& p) {
          append_sweep_csv_row(out, x, y, p, true);
          flush_if_full();
        },
        threads, cancel);
  } else {
    const SweepGrid grid(x, y, threads);  // a slice at a time, as stream_sweep goes
    const bool one_d = grid.one_d;
    const std::size_t nx = grid.nx, n = grid.n, slice = grid.slice, key_count = grid.key_count;
    const BatchKey* keys = grid.keys;
    std::vector<double> xs(std::min(slice, n)), ys(std::min(slice, n));
    const double* values[] = {xs.data(), ys.data()};
    const AxisCells cx(x), cy(y);
    SweepPoint counted;  // status and max_payload only, for SweepSummary::add
    std::string msg;
    for (std::size_t start = 0; start < n; start += slice) {
      const std::size_t in_slice = std::min(slice, n - start);
      for (std::size_t k = 0; k < in_slice; ++k)
        xs[k] = x.values[(start + k) % nx], ys[k] = one_d ? std::nan("") : y.values[(start + k) / nx];
      for_each_payload_column_chunk(
          DesignBatch{&base, &sub, std::span(keys, key_count), std::span(values, key_count), in_slice}, threads,
          [&](std::size_t first, std::size_t count, const PayloadColumns& c) {
            std::size_t next = 0;  // the next of the chunk's messages
            for (std::size_t k = 0; k < count; ++k) {
              const std::size_t i = start + first + k, ix = i % nx, iy = i / nx;
              const bool invalid = c.state[k] == kInvalidState;
              const SweepStatus st = invalid ? SweepStatus::invalid : sweep_status(PayloadStatus(c.state[k]));
              counted.status = st;
              counted.payload.max_payload = c.max_payload[k];
              summary.add(counted);
              out += cx.value[ix];
              out += cy.value[iy];
              out += cx.factor[ix];
              out += cy.factor[iy];
              if (st == SweepStatus::ok) append_g17(out, c.max_payload[k]);
              out += ',';
              out += sweep_status_name(st);
              out += ',';
              if (st == SweepStatus::ok) append_g17(out, c.utilization[k]);
              out += ',';
              if (invalid && next < c.messages->size() && (*c.messages)[next].first == k) {
                // (without the tier only an invalid design has a message: no payload answer has a reason)
                msg = (*c.messages)[next++].second;
                for (auto& ch : msg)
                  if (ch == ',' || ch == '\n') ch = ';';
                out += msg;
              }
              out += '\n';
              flush_if_full();
            }
          },
          cancel);
    }
  }
  if (!out.empty()) write(out);
  return summary;
}

}  // namespace screwprop
