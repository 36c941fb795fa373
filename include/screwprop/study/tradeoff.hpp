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

/// The solver a request uses: its own, else the problem file's, else kDefaultSolver.
SolverKind tradeoff_solver(const TradeoffRequest& req, const OptimizeSection& section);

/// The fronts: one per substrate, or one all-terrain front. `progress(done, total)` after every point.
std::vector<TradeoffFront> run_tradeoff(const TradeoffRequest& req, const TradeoffAxis& axis,
                                        const std::function<void(std::size_t, std::size_t)>& progress = {});

/// A two-objective Pareto front by the epsilon-constraint method (docs/optimize.md#pareto-fronts): the
/// payload maximised subject to objective2 <= epsilon, for each epsilon of a sweep, warm-started along it.
/// A default range's ends: this fraction of the range above objective2's minimum, and above its value at the
/// payload optimum.
inline constexpr double kParetoEndOffset = 1e-4;

struct ParetoSpec {
  DesignObjective objective = DesignObjective::drive_mass;  ///< the second objective (minimised)
  /// epsilon's range; none: from objective2's own minimum to its value at the payload optimum (each end moved
  /// by kParetoEndOffset of the range).
  std::optional<std::pair<double, double>> eps;
  int points = 9;  ///< epsilon values, >= 2
};

/// The second objective of `--objectives payload,NAME` (cost_of_transport | drive_mass); ConfigError naming
/// `option` otherwise.
DesignObjective parse_objectives(const std::string& text, const std::string& option);
/// A Pareto front's spec from its texts: `objectives` (payload,NAME), `eps` (LO:HI:N in the objective's unit,
/// kg or bare; empty: the default range) and `points` (the default range's count). ConfigError naming the
/// option (--objectives, --eps, or a manifest's key) at fault.
ParetoSpec parse_pareto(const std::string& objectives, const std::string& eps, int points,
                        const std::string& objectives_option, const std::string& eps_option);
/// The objective's name ("cost_of_transport", "drive_mass") and unit ("-", "kg").
std::string objective_name(DesignObjective o);
std::string objective_unit(DesignObjective o);
/// The objective at a result's design, in its unit: the drive mass m_HD of one drive, or the cost of transport
/// (the largest over the substrates under the terramechanics tier, as the constraint rows hold each).
double objective_value(const DesignResult& r, DesignObjective o);

struct ParetoPoint {
  double epsilon = 0;     ///< the bound on objective2 [its unit]
  double objective = 0;   ///< objective2 at the optimum (<= epsilon) [its unit]
  DesignResult result;
  bool warm = false;
  bool dominated = false;  ///< another converged point of the front has no less payload and no more objective2
};

struct ParetoFront {
  std::string label;
  /// The two ends: the payload optimum (no epsilon) and objective2's own minimum (what it was minimised to);
  /// both solved only when the range is the default one.
  std::optional<DesignResult> payload_optimum, objective_optimum;
  std::vector<ParetoPoint> points;  ///< epsilon ascending
};

/// The fronts: one per substrate, or one all-terrain front. `progress(done, total)` after every point.
std::vector<ParetoFront> run_pareto(const TradeoffRequest& req, const ParetoSpec& spec,
                                    const std::function<void(std::size_t, std::size_t)>& progress = {});

/// The CSV of `tradeoff --vary` (tradeoff.csv) and of `tradeoff --objectives` (pareto.csv): one row per point,
/// the design variables in the units their columns name (m, deg, kg).
std::string tradeoff_csv(const TradeoffAxis& axis, const std::vector<TradeoffFront>& fronts,
                         const std::vector<DesignVariable>& variables);
std::string pareto_csv(DesignObjective objective, const std::vector<ParetoFront>& fronts,
                       const std::vector<DesignVariable>& variables);

/// What binds at a point: its active inequality limits joined by '+' ("motor_torque_max+flotation"), not the
/// equalities (active everywhere) nor variable bounds; "bounds" when only bounds are active.
std::string binding_constraint(const DesignResult& r);

}  // namespace screwprop
