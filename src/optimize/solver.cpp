#include "screwprop/optimize/solver.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

namespace screwprop {

std::vector<std::pair<int, int>> NlpProblem::jacobian_structure() const {
  std::vector<std::pair<int, int>> all;
  for (int j = 0; j < num_constraints(); ++j)
    for (int i = 0; i < num_variables(); ++i) all.emplace_back(j, i);
  return all;
}

const SolverInfo& solver_info(SolverKind k) {
  for (const auto& s : kSolvers)
    if (s.kind == k) return s;
  return kSolvers[0];
}

std::optional<SolverKind> parse_solver(std::string_view name) {
  for (const auto& s : kSolvers)
    if (s.name == name) return s.kind;
  return std::nullopt;
}

std::string solver_names() {
  std::string out;
  for (const auto& s : kSolvers) out += (out.empty() ? "" : " | ") + std::string(s.name);
  return out;
}

std::string_view status_name(SolveStatus s) {
  switch (s) {
    case SolveStatus::converged: return "converged";
    case SolveStatus::infeasible: return "infeasible";
    case SolveStatus::iteration_limit: return "iteration_limit";
    case SolveStatus::error: return "error";
    case SolveStatus::failed_verification: return "failed_verification";
  }
  return "?";
}

double max_violation(const NlpProblem& p, const Eigen::VectorXd& x) {
  Eigen::VectorXd xl, xu, gl, gu;
  p.bounds(xl, xu);
  p.constraint_bounds(gl, gu);
  double v = 0;
  for (int i = 0; i < x.size(); ++i) v = std::max({v, xl[i] - x[i], x[i] - xu[i]});
  const Eigen::VectorXd g = p.constraints(x);
  for (int j = 0; j < g.size(); ++j) {
    if (!std::isfinite(g[j])) return std::numeric_limits<double>::infinity();
    v = std::max({v, gl[j] - g[j], g[j] - gu[j]});
  }
  return v;
}

SolveResult solve(const NlpProblem& problem, SolverKind kind, const SolveOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  Eigen::VectorXd xl, xu;
  problem.bounds(xl, xu);
  for (int i = 0; i < xl.size(); ++i)
    if (!(xl[i] <= xu[i])) {
      SolveResult empty;
      empty.status = SolveStatus::infeasible;
      empty.message = fmt::format("the bounds of {} are empty ({} > {})", problem.variable_name(i), xl[i], xu[i]);
      return empty;
    }

  std::mt19937_64 rng(options.seed);
  SolveResult best;
  int evaluations = 0, iterations = 0;
  const int starts = std::max(1, options.starts);
  for (int s = 0; s < starts; ++s) {
    Eigen::VectorXd x0 = problem.start();
    if (s > 0) {
      for (int i = 0; i < x0.size(); ++i) {
        const double lo = xl[i] > -kNoBound ? xl[i] : x0[i] - 1.0, hi = xu[i] < kNoBound ? xu[i] : x0[i] + 1.0;
        x0[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
      }
    }
    SolveResult r = kind == SolverKind::ipopt ? solve_ipopt(problem, x0, options) : solve_nlopt(problem, kind, x0, options);
    r.start_index = s;
    evaluations += r.evaluations;
    iterations += r.iterations;
    auto rank = [](const SolveResult& a) { return a.status == SolveStatus::converged ? 0 : a.status == SolveStatus::iteration_limit ? 1 : 2; };
    if (s == 0 || rank(r) < rank(best) || (rank(r) == rank(best) && r.objective < best.objective - 1e-12 * std::abs(best.objective)))
      best = std::move(r);
  }
  best.evaluations = evaluations;
  best.iterations = iterations;
  best.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (best.x.size() == problem.num_variables()) best.max_violation = max_violation(problem, best.x);
  return best;
}

}  // namespace screwprop
