#pragma once
// The `optimize:` section of a problem file.
#include <optional>
#include <string>
#include <vector>

#include "screwprop/config/problem_file.hpp"
#include "screwprop/model/payload.hpp"
#include "screwprop/optimize/design_problem.hpp"
#include "screwprop/optimize/solver.hpp"

namespace screwprop {

/// The solver of `optimize`, of batches and of the Python module when neither the command line nor the file
/// names one: SLSQP, chosen by measurement (docs/benchmarks.md "Solver survey", scripts/solver_survey.py): on
/// every example problem, per substrate and all-terrain, from the file's start and from seeded multi-starts, it
/// finds the same optimum as Ipopt (to 1.5e-7 relative) in every case Ipopt does, at a fifth of its CPU time.
inline constexpr SolverKind kDefaultSolver = SolverKind::slsqp;

struct OptimizeSection {
  OptimizeSpec spec;
  std::optional<SolverKind> solver;  ///< the file's `optimize.solver`, else kDefaultSolver (always set)
  std::optional<int> starts;
  std::optional<unsigned> seed;
  std::optional<bool> exact_hessian;  ///< `hessian: exact | lbfgs` (Ipopt)
};

/// Reads `optimize:` of a loaded problem. Throws ConfigError naming the key and line; a problem without the
/// section is an error too (there is nothing to optimise).
OptimizeSection read_optimize_section(const Problem& p);

/// Whether the problem file has an `optimize:` section at all.
bool has_optimize_section(const Problem& p);

/// The top of the payload-window scan (docs/model.md §9.5): the section's payload bound, else 100 x the
/// empty rover's mass.
double window_scan_top(const Problem& p);

/// add_payload_window at the problem's scan top, read only when r wants a window (a payload case that holds
/// empty pays nothing): what `payload`, batch payload cases and Python's payload() call.
void add_payload_window(PayloadResult& r, const Problem& p, const Substrate& sub);

/// One key of the `optimize:` section as `screwprop keys` and docs/config.md list it.
struct SectionKeyDoc {
  std::string key, unit, default_value, meaning;
};
/// Every key of the section, with its default.
const std::vector<SectionKeyDoc>& optimize_section_keys();

/// The dimension of a numeric limit of the section ("optimize.motor_torque_max": torque), nullopt for any
/// other key (a trade-off front varies these like problem keys).
std::optional<Dimension> optimize_limit_dimension(const std::string& key);

}  // namespace screwprop
