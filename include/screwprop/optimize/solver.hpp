#pragma once
// Solvers for NlpProblem: one table of names, one options struct, one result struct.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "screwprop/optimize/nlp.hpp"

namespace screwprop {

enum class SolverKind { ipopt, slsqp, mma, cobyla, isres };

struct SolverInfo {
  SolverKind kind;
  std::string_view name;
  std::string_view library;
  bool gradient_based;
  bool equality_constraints;  ///< handles gl = gu rows directly
  bool global;
  std::string_view meaning;
};

// NLopt's MLSL takes bound constraints only, so the global method is ISRES (the issue allows either).
inline constexpr std::array<SolverInfo, 5> kSolvers{{
    {SolverKind::ipopt, "ipopt", "Ipopt", true, true, false, "interior point, exact gradients, L-BFGS Hessian"},
    {SolverKind::slsqp, "slsqp", "NLopt", true, true, false, "sequential least squares QP (LD_SLSQP)"},
    {SolverKind::mma, "mma", "NLopt", true, false, false, "method of moving asymptotes (LD_MMA), inequalities only"},
    {SolverKind::cobyla, "cobyla", "NLopt", false, true, false, "derivative-free linear approximations (LN_COBYLA)"},
    {SolverKind::isres, "isres", "NLopt", false, true, true, "global evolution strategy (GN_ISRES), then SLSQP polish"},
}};

const SolverInfo& solver_info(SolverKind k);
std::optional<SolverKind> parse_solver(std::string_view name);
std::string solver_names();

/// `failed_verification`: the solver said converged, but the independent check of its answer (the design
/// optimiser recomputes every constraint in physical units and the KKT conditions) did not pass.
enum class SolveStatus { converged, infeasible, iteration_limit, error, failed_verification };
std::string_view status_name(SolveStatus s);

struct SolveOptions {
  int max_iterations = 1000;
  double tolerance = 1e-10;        ///< relative tolerance on x and f (NLopt), tol (Ipopt)
  double constraint_tolerance = 1e-9;
  int starts = 1;                  ///< multi-start: the file's start, then seeded uniform points in the bounds
  unsigned seed = 1;
  int global_evaluations = 20000;  ///< budget of the global methods
  bool verbose = false;
  bool exact_hessian = false;      ///< Ipopt: the problem's exact Hessian instead of L-BFGS (when it has one)
};

struct SolveResult {
  SolveStatus status = SolveStatus::error;
  std::string message;
  Eigen::VectorXd x;
  double objective = 0;
  Eigen::VectorXd constraints;
  int iterations = 0;
  int evaluations = 0;  ///< objective + constraint evaluations (each with its gradient where used)
  int start_index = 0;  ///< which multi-start produced x
  double seconds = 0;
  double max_violation = 0;  ///< of constraints and bounds at x
};

/// Solves `problem` with `kind`. Exceptions thrown by the problem's callbacks are caught inside the solver
/// callback, stop the solver, and are rethrown from here after the solver has returned.
SolveResult solve(const NlpProblem& problem, SolverKind kind, const SolveOptions& options = {});

/// Largest violation of bounds and constraint bounds at x.
double max_violation(const NlpProblem& problem, const Eigen::VectorXd& x);

// One attempt from one start, per library (internal; solve() adds multi-start and timing).
SolveResult solve_ipopt(const NlpProblem& problem, const Eigen::VectorXd& x0, const SolveOptions& options);
SolveResult solve_nlopt(const NlpProblem& problem, SolverKind kind, const Eigen::VectorXd& x0,
                        const SolveOptions& options);

}  // namespace screwprop
