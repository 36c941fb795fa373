#pragma once
// A two-axis grid of maximum payloads (`screwprop sweep`, the paper's Figs 7-10).
#include <atomic>
#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "screwprop/config/problem_file.hpp"
#include "screwprop/model/payload.hpp"

namespace screwprop {

/// One axis "KEY=LO:HI:N"; LO and HI take units ("24 mm") or a factor of the file's value ("0.5x"). A y axis
/// with an empty key is none: the sweep is 1-D over x (its CSV has no y columns).
struct SweepAxis {
  std::string key;
  std::vector<double> values;   ///< SI
  std::vector<double> factors;  ///< value / the file's value
};

/// Parses an axis against the problem's vehicle. Throws ConfigError naming `option` (e.g. "--x").
SweepAxis parse_axis(const std::string& text, const Vehicle& base, const std::string& option);

/// What one grid point gave: the payload's status, or `invalid` for a design outside the model's domain.
enum class SweepStatus { ok, infeasible, unbounded, invalid, buried, immobile };
std::string_view sweep_status_name(SweepStatus s);
/// The point status of a payload result.
SweepStatus sweep_status(PayloadStatus s);

struct SweepPoint {
  double x = 0, y = 0, x_factor = 0, y_factor = 0;
  SweepStatus status = SweepStatus::invalid;
  PayloadResult payload;
  std::string message;  ///< why a point is invalid
};

/// Maximum payload at every (x, y) of the grid, x varying fastest. `cancel`, when given and set, stops the
/// sweep between two chunks of points (study/design_points.hpp) by throwing std::runtime_error (a batch case past its time limit).
std::vector<SweepPoint> run_sweep(const Vehicle& base, const Substrate& sub, const SweepAxis& x, const SweepAxis& y,
                                  const std::atomic<bool>* cancel = nullptr);

/// What a sweep gave, counted as its points come (the summary of `screwprop sweep`).
struct SweepSummary {
  std::size_t points = 0, ok = 0, infeasible = 0, unbounded = 0, invalid = 0, buried = 0, immobile = 0;
  double best_max_payload = 0;  ///< the largest finite maximum payload of an ok point [kg]
  void add(const SweepPoint& p);
};

/// The sweep of run_sweep streamed: `row(point)` for every point in grid order (x fastest), computed a few
/// chunks at a time on `threads` workers (study/design_points.hpp), so that memory does not grow with the
/// grid. Returns the counts. An error of the model or of `row` is rethrown; `cancel` as in run_sweep.
SweepSummary stream_sweep(const Vehicle& base, const Substrate& sub, const SweepAxis& x, const SweepAxis& y,
                          const std::function<void(const SweepPoint&)>& row, int threads = 1,
                          const std::atomic<bool>* cancel = nullptr);

/// The CSV header line of sweep_csv, and one point's row appended to `out` (both with their newline).
std::string sweep_csv_header(const SweepAxis& x, const SweepAxis& y, bool tier_columns = false);
void append_sweep_csv_row(std::string& out, const SweepAxis& x, const SweepAxis& y, const SweepPoint& p,
                          bool tier_columns = false);

/// The CSV rows of stream_sweep (append_sweep_csv_row's bytes, `tier_columns` as tier_on(base)) handed to
/// `write` a buffer of about a megabyte at a time, in grid order. Without the tier the rows are made from the
/// batch's column answers (no SweepPoint per point) and each axis value's cells are formatted once. Returns
/// the counts; errors and `cancel` as in stream_sweep.
SweepSummary stream_sweep_csv(const Vehicle& base, const Substrate& sub, const SweepAxis& x, const SweepAxis& y,
                              const std::function<void(std::string_view)>& write, int threads = 1,
                              const std::atomic<bool>* cancel = nullptr);
/// CSV text of a sweep: one row per point. `tier_columns` adds what binds and the terramechanics tier's
/// sinkage, slip and bearing utilisation at the maximum payload (docs/model.md §9).
std::string sweep_csv(const SweepAxis& x, const SweepAxis& y, const std::vector<SweepPoint>& points,
                      bool tier_columns = false);

}  // namespace screwprop
