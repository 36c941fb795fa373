#pragma once
// Every constraint of the design NLP (docs/optimize.md) at one design and payload, in physical units, and the
// largest payload they allow together: the optimiser's own rows (DesignProblem::constraints), read back for
// reports and plots (scripts/plot_optimum.py). No constraint is defined here.
#include <string>
#include <utility>
#include <vector>

#include "screwprop/optimize/design_problem.hpp"

namespace screwprop {

/// One inequality row of the NLP at a design: it holds when value <= limit (equivalently residual <= 0).
struct ConstraintValue {
  std::string name;        ///< the row's name, as optimize's active set names it ("substrate.snow", "flotation")
  ConstraintKind kind;
  int substrate = -1;      ///< index into the substrates, -1 for the rows of the whole rover
  double value = 0;        ///< [unit]: U (substrate, bearing), tau [N m], power [W], k m [kg], D + 2h [m], i0, z [m]
  double limit = 0;        ///< [unit]: 1/SF, the motor limits, the displaced water [kg], the envelope, max_slip, 2R
  std::string unit;
  double residual = 0;     ///< the optimiser's residual in its own unit (Pa, N m, W, kg, m, -): <= 0 holds
  /// value <= limit within the verification's tolerance (kVerifyTolerance of the larger of |value|, |limit|).
  bool holds = false;
};

/// A design: values [SI] of some of the spec's variables; the others keep the problem's values (clamped into
/// their bounds, as the optimiser's start).
using DesignValues = std::vector<std::pair<std::string, double>>;

class ConstraintReport {
 public:
  /// The NLP of `optimize` on these substrates (one: a per-substrate run; several: all-terrain). Throws
  /// DesignError as DesignProblem does.
  ConstraintReport(const Vehicle& base, std::vector<Substrate> substrates, OptimizeSpec spec);

  /// Every inequality row at the design carrying `payload` [kg], in row order. With the terramechanics tier the
  /// drive's state (sinkage, slip, N, tau) is the model's own at that design (check_design); where the model
  /// has none (buried, immobile) the rows of that substrate are NaN. Throws DesignError for a key that is not a
  /// variable of the spec.
  std::vector<ConstraintValue> at(const DesignValues& design, double payload) const;

  /// The largest payload within the spec's payload bounds for which every row holds, searched upward from the
  /// lower bound (a scan of 48 steps, then bisection to 1e-9 of the range); `binding` is the row that stops it
  /// (-1: the upper payload bound). NaN payload when the lower bound already fails (`binding`: the worst row).
  struct PayloadLimit {
    double payload = 0;
    int binding = -1;  ///< index into rows()
  };
  PayloadLimit max_payload(const DesignValues& design) const;

  /// The inequality rows, in the order of at()'s answer (names and kinds only).
  const std::vector<ConstraintRow>& rows() const { return rows_; }
  const DesignProblem& problem() const { return problem_; }

 private:
  Eigen::VectorXd point(const DesignValues& design, double payload) const;
  // The tier's state columns of z set to the model's state there; false for a substrate where it has none.
  std::vector<bool> fill_state(Eigen::VectorXd& z) const;
  // Scaled residuals of the inequality rows at z (NaN where the tier has no state), after fill_state(z).
  Eigen::VectorXd residuals(Eigen::VectorXd& z) const;

  DesignProblem problem_;
  std::vector<ConstraintRow> rows_;  // the inequality rows
  std::vector<int> row_index_;       // their indices among problem_.rows()
};

}  // namespace screwprop
