#pragma once
// The `optimize:` section of a problem file.
#include <optional>
#include <string>
#include <vector>

#include "screwprop/config/problem_file.hpp"
#include "screwprop/optimize/design_problem.hpp"
#include "screwprop/optimize/solver.hpp"

namespace screwprop {

struct OptimizeSection {
  OptimizeSpec spec;
  std::optional<SolverKind> solver;  ///< the file's default solver
  std::optional<int> starts;
  std::optional<unsigned> seed;
  std::optional<bool> exact_hessian;  ///< `hessian: exact | lbfgs` (Ipopt)
};

/// Reads `optimize:` of a loaded problem. Throws ConfigError naming the key and line; a problem without the
/// section is an error too (there is nothing to optimise).
OptimizeSection read_optimize_section(const Problem& p);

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
