#pragma once
// Maximum payload over the drive geometry: solve the DesignProblem, then read off the design, the active
// constraints with their multipliers, and the sensitivities of the optimum to the parameters.
#include <string>
#include <vector>

#include "screwprop/model/payload.hpp"
#include "screwprop/optimize/design_problem.hpp"
#include "screwprop/optimize/solver.hpp"

namespace screwprop {

struct ActiveConstraint {
  /// What the entry is: an equality (eq 50-51, the tier's balances: active at every point), an inequality
  /// limit at its bound, or a variable at one of its bounds (the name then ends "(lower bound)"/"(upper bound)").
  enum class Kind { equality, inequality, bound };
  std::string name;
  double multiplier;  ///< KKT multiplier of the scaled constraint (>= 0 for an active upper bound)
  Kind kind = Kind::inequality;
};

struct Sensitivity {
  std::string parameter;
  std::string unit;
  double value;       ///< the parameter's value [unit]
  double derivative;  ///< d(max payload)/d(parameter) [kg/unit]
  double elasticity;  ///< (p / m*) d m* / d p [-]
};

/// One constraint of the design recomputed in physical units at the returned design, independently of the
/// solver's scaled rows: it holds when lower - tol <= value <= upper + tol, tol = kVerifyTolerance x the size
/// of the limit (docs/optimize.md#verification).
struct VerifiedRow {
  std::string name;   ///< e.g. "substrate.snow", "flotation", "bound drive.blade_height", "kkt_stationarity"
  double value = 0;   ///< [unit]
  double lower = 0;   ///< [unit] (-inf when none)
  double upper = 0;   ///< [unit] (+inf when none)
  std::string unit;
  bool holds = true;
};

/// Relative tolerance of the verification rows.
inline constexpr double kVerifyTolerance = 1e-6;
/// Absolute tolerance of the KKT rows (scaled problem, where the objective's gradient has unit norm).
inline constexpr double kKktTolerance = 1e-4;

struct DesignResult {
  SolveResult solve;
  SolverKind solver = SolverKind::ipopt;
  Formulation formulation = Formulation::simultaneous;
  std::vector<Substrate> substrates;
  Vehicle design;              ///< the optimum, payload included
  double max_payload = 0;      ///< [kg]
  double normal_force = 0;     ///< [N]
  double motor_torque = 0;     ///< [N m]
  double drive_mass = 0;       ///< [kg]
  std::vector<double> utilization;            ///< per substrate, at the optimum
  std::vector<PayloadResult> payload_check;   ///< `payload` recomputed at the optimum design, per substrate
  std::vector<CheckResult> tier_check;        ///< the tier's check at the optimum, per substrate (tier runs only)
  std::vector<ActiveConstraint> active;       ///< constraints and bounds active at the optimum
  std::vector<Sensitivity> sensitivities;     ///< ranked by |elasticity|
  std::vector<VerifiedRow> verification;      ///< every constraint and bound, recomputed (converged and infeasible runs)
  /// An infeasible run: the limits of the spec that cannot be met together, a smallest such set found by a
  /// deletion filter (docs/optimize.md#infeasible-problems), e.g. {"optimize.motor_torque_max"}; with the
  /// rows of `verification` that do not hold at the solver's last point, in physical units.
  std::vector<std::string> conflicting_limits;
  /// A reliability-based design (spec.reliability): per substrate, the design's reliability on the fixed
  /// sample and by a fresh independent Monte Carlo (docs/optimize.md "Reliability-based design").
  std::vector<ReliabilityReport> reliability;
};

/// The formulation a solver needs: solvers without equality constraints get `reduced`.
Formulation formulation_for(SolverKind kind, Formulation requested);

DesignResult optimize_design(const Vehicle& base, const std::vector<Substrate>& substrates, OptimizeSpec spec,
                             SolverKind solver, const SolveOptions& options = {});

/// Recomputes every constraint, bound and the KKT conditions at the result's design in physical units
/// (model functions, not the solver's scaled rows). A converged result whose rows do not all hold becomes
/// `failed_verification`.
std::vector<VerifiedRow> verify_design(const DesignProblem& problem, const DesignResult& r);

/// KKT multipliers at z by least squares on the active set (solver independent); fills `active`.
/// Returns d(max payload)/d(parameter) in parameters() order.
Eigen::VectorXd payload_parameter_derivatives(const DesignProblem& problem, const Eigen::VectorXd& z,
                                              std::vector<ActiveConstraint>* active = nullptr);

}  // namespace screwprop
