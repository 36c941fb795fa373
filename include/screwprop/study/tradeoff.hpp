#pragma once
// Trade-off fronts (`screwprop tradeoff`): the optimum re-found for each value of one limit or parameter,
// warm-started from the previous point of the front (docs/optimize.md#trade-off-fronts).
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "screwprop/config/optimize_section.hpp"
#include "screwprop/optimize/design_optimizer.hpp"

namespace screwprop {

/// KEY=LO:HI:N over a problem key, a substrate key (substrate.KEY, NAME.KEY) or a numeric optimize limit
/// (optimize.motor_torque_max, ...). LO and HI take units ("3 N m"), bare SI, or a factor of the file's
/// value ("0.5x", problem and substrate keys).
struct TradeoffAxis {
  std::string key;
  std::string unit;                  ///< the unit of `values`: "m", "deg", "N m", "-", or "x" for factors
  std::vector<double> values;        ///< in `unit` (deg for angles, else SI; the factor for a factor axis)
  std::vector<std::string> settings; ///< the --set value of each point
};

/// Parses the axis against the loaded problem; ConfigError naming `option` (--vary) and the key.
TradeoffAxis parse_tradeoff_axis(const std::string& text, const Problem& p, const std::string& option);

struct TradeoffPoint {
  double value = 0;       ///< the axis value [axis unit]
  DesignResult result;
  bool warm = false;      ///< started from the previous point's optimum (else from the file's design)
};

/// One front: its substrates' label ("snow", "all_terrain") and the points in axis order.
struct TradeoffFront {
  std::string label;
  std::vector<TradeoffPoint> points;
};

struct TradeoffRequest {
  std::string problem;                  ///< the problem file
  std::vector<std::string> sets;        ///< --set overrides applied at every point
  std::vector<std::string> substrates;  ///< --substrate (none: the problem's)
  bool all_terrain = false;             ///< one front for all substrates at once
  std::optional<SolverKind> solver;     ///< none: the file's, else the default
  SolveOptions options;
};

/// The solver a request uses: its own, else the problem file's, else Ipopt.
SolverKind tradeoff_solver(const TradeoffRequest& req, const OptimizeSection& section);

/// The fronts: one per substrate, or one all-terrain front. `progress(done, total)` after every point.
std::vector<TradeoffFront> run_tradeoff(const TradeoffRequest& req, const TradeoffAxis& axis,
                                        const std::function<void(std::size_t, std::size_t)>& progress = {});

/// What binds at a point: its active inequality limits joined by '+' ("motor_torque_max+flotation"), not the
/// equalities (active everywhere) nor variable bounds; "bounds" when only bounds are active.
std::string binding_constraint(const DesignResult& r);

}  // namespace screwprop
