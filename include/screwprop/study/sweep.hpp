#pragma once
// A two-axis grid of maximum payloads (`screwprop sweep`, the paper's Figs 7-10).
#include <string>
#include <vector>

#include "screwprop/config/problem_file.hpp"
#include "screwprop/model/payload.hpp"

namespace screwprop {

/// One axis "KEY=LO:HI:N"; LO and HI take units ("24 mm") or a factor of the file's value ("0.5x").
struct SweepAxis {
  std::string key;
  std::vector<double> values;   ///< SI
  std::vector<double> factors;  ///< value / the file's value
};

/// Parses an axis against the problem's vehicle. Throws ConfigError naming `option` (e.g. "--x").
SweepAxis parse_axis(const std::string& text, const Vehicle& base, const std::string& option);

struct SweepPoint {
  double x = 0, y = 0, x_factor = 0, y_factor = 0;
  std::string status;  ///< ok | infeasible | unbounded | invalid
  PayloadResult payload;
  std::string message;  ///< why a point is invalid
};

/// Maximum payload at every (x, y) of the grid, x varying fastest.
std::vector<SweepPoint> run_sweep(const Vehicle& base, const Substrate& sub, const SweepAxis& x, const SweepAxis& y);

/// CSV text of a sweep: one row per point.
std::string sweep_csv(const SweepAxis& x, const SweepAxis& y, const std::vector<SweepPoint>& points);

}  // namespace screwprop
