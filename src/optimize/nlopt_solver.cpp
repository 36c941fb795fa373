// The NLopt adapter: lb <= g <= ub rows become NLopt's g - ub <= 0, lb - g <= 0 and g - lb = 0 constraints.
// Exceptions from the problem are captured, stop the solver (force_stop) and are rethrown after it returns.
#include <nlopt.hpp>

#include <exception>
#include <mutex>
#include <fmt/format.h>

#include "screwprop/optimize/solver.hpp"

namespace screwprop {
namespace {

struct Context {
  const NlpProblem* problem;
  nlopt::opt* opt;
  std::exception_ptr error;
  int evaluations = 0;
  // rows of the NLopt constraint vectors: (row of g, sign, offset): value = sign * (g[row] - offset)
  std::vector<std::tuple<int, double, double>> inequality, equality;
};

template <class F>
void guarded(Context& c, F&& f) {
  if (c.error) return;
  try {
    f();
  } catch (...) {
    c.error = std::current_exception();
    c.opt->force_stop();
  }
}

double objective_cb(unsigned n, const double* x, double* grad, void* data) {
  auto& c = *static_cast<Context*>(data);
  double f = 0;
  guarded(c, [&] {
    const Eigen::Map<const Eigen::VectorXd> xv(x, n);
    f = c.problem->objective(xv);
    if (grad) Eigen::Map<Eigen::VectorXd>(grad, n) = c.problem->objective_gradient(xv);
  });
  return f;
}

void rows_cb(const std::vector<std::tuple<int, double, double>>& rows, Context& c, unsigned m, double* result,
             unsigned n, const double* x, double* grad) {
  guarded(c, [&] {
    ++c.evaluations;
    const Eigen::Map<const Eigen::VectorXd> xv(x, n);
    const Eigen::VectorXd g = c.problem->constraints(xv);
    Eigen::MatrixXd J;
    if (grad) J = c.problem->jacobian(xv);
    for (unsigned k = 0; k < m; ++k) {
      const auto [row, sign, offset] = rows[k];
      result[k] = sign * (g[row] - offset);
      if (grad)
        for (unsigned i = 0; i < n; ++i) grad[k * n + i] = sign * J(row, i);
    }
  });
}

void inequality_cb(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  auto& c = *static_cast<Context*>(data);
  rows_cb(c.inequality, c, m, result, n, x, grad);
}
void equality_cb(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  auto& c = *static_cast<Context*>(data);
  rows_cb(c.equality, c, m, result, n, x, grad);
}

nlopt::algorithm algorithm_of(SolverKind k) {
  switch (k) {
    case SolverKind::slsqp: return nlopt::LD_SLSQP;
    case SolverKind::mma: return nlopt::LD_MMA;
    case SolverKind::cobyla: return nlopt::LN_COBYLA;
    case SolverKind::isres: return nlopt::GN_ISRES;
    case SolverKind::ipopt: break;
  }
  throw std::invalid_argument("not an NLopt solver");
}

SolveResult run(const NlpProblem& problem, nlopt::algorithm algorithm, const Eigen::VectorXd& x0,
                const SolveOptions& options, bool global) {
  const int n = problem.num_variables();
  Eigen::VectorXd xl, xu, gl, gu;
  problem.bounds(xl, xu);
  problem.constraint_bounds(gl, gu);
  // MMA takes inequalities only: with equality rows it runs inside NLopt's augmented Lagrangian (AUGLAG),
  // which takes every constraint and leaves MMA the bounds. (AUGLAG_EQ, passing the inequalities on to MMA,
  // stalled on HS071; splitting an equality into two inequalities stops MMA at a wrong point.)
  bool has_equality = false;
  for (int j = 0; j < gl.size(); ++j) has_equality = has_equality || gl[j] == gu[j];
  const bool wrap_in_auglag = algorithm == nlopt::LD_MMA && has_equality;
  nlopt::opt opt(wrap_in_auglag ? nlopt::AUGLAG : algorithm, static_cast<unsigned>(n));
  if (wrap_in_auglag) {
    nlopt::opt local(nlopt::LD_MMA, static_cast<unsigned>(n));
    local.set_xtol_rel(options.tolerance);
    local.set_ftol_rel(options.tolerance * 1e-2);
    local.set_maxeval(options.max_iterations);
    opt.set_local_optimizer(local);
  }
  Context c{&problem, &opt, nullptr, 0, {}, {}};
  opt.set_lower_bounds(std::vector<double>(xl.data(), xl.data() + n));
  opt.set_upper_bounds(std::vector<double>(xu.data(), xu.data() + n));
  for (int j = 0; j < gl.size(); ++j) {
    if (gl[j] == gu[j]) {
      c.equality.emplace_back(j, 1.0, gl[j]);
      continue;
    }
    if (gu[j] < kNoBound) c.inequality.emplace_back(j, 1.0, gu[j]);
    if (gl[j] > -kNoBound) c.inequality.emplace_back(j, -1.0, gl[j]);
  }
  opt.set_min_objective(objective_cb, &c);
  if (!c.inequality.empty())
    opt.add_inequality_mconstraint(inequality_cb, &c, std::vector<double>(c.inequality.size(), options.constraint_tolerance));
  if (!c.equality.empty())
    opt.add_equality_mconstraint(equality_cb, &c, std::vector<double>(c.equality.size(), options.constraint_tolerance));
  if (global) {
    opt.set_maxeval(options.global_evaluations);
    opt.set_population(0);
  } else {
    opt.set_xtol_rel(options.tolerance);
    opt.set_ftol_rel(options.tolerance * 1e-2);
    opt.set_maxeval(algorithm == nlopt::LN_COBYLA || wrap_in_auglag ? 50 * options.max_iterations : options.max_iterations);
  }
  std::vector<double> x(x0.data(), x0.data() + n);
  for (int i = 0; i < n; ++i) x[i] = std::clamp(x[i], xl[i], xu[i]);
  double f = 0;
  nlopt::result status = nlopt::FAILURE;
  SolveResult r;
  try {
    status = opt.optimize(x, f);
  } catch (const nlopt::forced_stop&) {
    status = nlopt::FORCED_STOP;
  } catch (const nlopt::roundoff_limited&) {
    status = nlopt::ROUNDOFF_LIMITED;
  } catch (const std::exception& e) {
    if (c.error) std::rethrow_exception(c.error);
    r.message = std::string("NLopt: ") + e.what();
  }
  if (c.error) std::rethrow_exception(c.error);
  r.x = Eigen::Map<Eigen::VectorXd>(x.data(), n);
  r.objective = problem.objective(r.x);
  r.constraints = problem.constraints(r.x);
  r.evaluations = opt.get_numevals();
  r.iterations = r.evaluations;  // NLopt counts evaluations, not iterations
  const double violation = max_violation(problem, r.x);
  const bool feasible = violation <= 1e3 * options.constraint_tolerance;
  const std::string name = nlopt::algorithm_name(algorithm);
  switch (status) {
    case nlopt::SUCCESS:
    case nlopt::FTOL_REACHED:
    case nlopt::XTOL_REACHED:
    case nlopt::STOPVAL_REACHED:
    case nlopt::ROUNDOFF_LIMITED:
      r.status = feasible ? SolveStatus::converged : SolveStatus::infeasible;
      r.message = fmt::format("NLopt {}: {}{}", name, nlopt_result_to_string(static_cast<nlopt_result>(status)),
                              feasible ? "" : fmt::format(", constraints violated by {:.3g}", violation));
      break;
    case nlopt::MAXEVAL_REACHED:
    case nlopt::MAXTIME_REACHED:
      r.status = global && feasible ? SolveStatus::converged : SolveStatus::iteration_limit;
      r.message = fmt::format("NLopt {}: evaluation limit", name);
      break;
    default:
      r.status = SolveStatus::error;
      if (r.message.empty()) r.message = fmt::format("NLopt {}: failed ({})", name, static_cast<int>(status));
  }
  return r;
}

}  // namespace

SolveResult solve_nlopt(const NlpProblem& problem, SolverKind kind, const Eigen::VectorXd& x0,
                        const SolveOptions& options) {
  if (kind == SolverKind::isres) {
    // A global search, then a local SLSQP polish from its best point (ISRES alone converges slowly).
    // NLopt's random numbers come from one process-wide generator, seeded from the clock unless told
    // otherwise: seed it from the options so that a run is reproducible, and let one ISRES search draw from
    // it at a time (batch threads would otherwise interleave their draws).
    static std::mutex generator;
    SolveResult global;
    {
      std::lock_guard<std::mutex> lock(generator);
      nlopt::srand(options.seed);
      global = run(problem, nlopt::GN_ISRES, x0, options, true);
    }
    SolveResult local = run(problem, nlopt::LD_SLSQP, global.x, options, false);
    local.evaluations += global.evaluations;
    local.iterations += global.iterations;
    local.message = global.message + "; then " + local.message;
    return local;
  }
  return run(problem, algorithm_of(kind), x0, options, false);
}

}  // namespace screwprop
