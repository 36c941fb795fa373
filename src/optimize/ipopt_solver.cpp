// The Ipopt adapter: NlpProblem as an Ipopt::TNLP. Exceptions from the problem never cross into Ipopt.
#include <IpIpoptApplication.hpp>
#include <IpIpoptData.hpp>
#include <IpTNLP.hpp>
#include <exception>
#include <mutex>

#include "screwprop/optimize/solver.hpp"

namespace screwprop {
namespace {

class TnlpAdapter : public Ipopt::TNLP {
 public:
  TnlpAdapter(const NlpProblem& p, const Eigen::VectorXd& x0, bool exact_hessian)
      : p_(p), x0_(x0), structure_(p.jacobian_structure()), exact_(exact_hessian && p.has_exact_hessian()) {}

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = p_.num_variables();
    m = p_.num_constraints();
    nnz_jac = static_cast<Ipopt::Index>(structure_.size());
    nnz_h = exact_ ? n * (n + 1) / 2 : 0;  // the lower triangle, or none with L-BFGS
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index m, Ipopt::Number* gl,
                       Ipopt::Number* gu) override {
    Eigen::VectorXd a, b, c, d;
    p_.bounds(a, b);
    p_.constraint_bounds(c, d);
    for (int i = 0; i < n; ++i) xl[i] = a[i], xu[i] = b[i];
    for (int j = 0; j < m; ++j) gl[j] = c[j], gu[j] = d[j];
    return true;
  }

  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool, Ipopt::Number*, Ipopt::Number*,
                          Ipopt::Index, bool, Ipopt::Number*) override {
    if (init_x)
      for (int i = 0; i < n; ++i) x[i] = x0_[i];
    return true;
  }

  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    return guarded([&] { f = p_.objective(map(n, x)); });
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* g) override {
    return guarded([&] { Eigen::Map<Eigen::VectorXd>(g, n) = p_.objective_gradient(map(n, x)); });
  }
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Number* g) override {
    return guarded([&] {
      ++evaluations;
      Eigen::Map<Eigen::VectorXd>(g, m) = p_.constraints(map(n, x));
    });
  }
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index, Ipopt::Index* rows,
                  Ipopt::Index* cols, Ipopt::Number* values) override {
    if (values == nullptr) {  // the sparsity pattern
      for (std::size_t k = 0; k < structure_.size(); ++k) rows[k] = structure_[k].first, cols[k] = structure_[k].second;
      return true;
    }
    return guarded([&] {
      const Eigen::MatrixXd J = p_.jacobian(map(n, x));
      for (std::size_t k = 0; k < structure_.size(); ++k) values[k] = J(structure_[k].first, structure_[k].second);
    });
  }

  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number sigma, Ipopt::Index m,
              const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* rows, Ipopt::Index* cols,
              Ipopt::Number* values) override {
    if (!exact_) return false;
    if (values == nullptr) {  // the lower triangle, row by row
      Ipopt::Index k = 0;
      for (Ipopt::Index i = 0; i < n; ++i)
        for (Ipopt::Index j = 0; j <= i; ++j) rows[k] = i, cols[k] = j, ++k;
      return true;
    }
    return guarded([&] {
      const Eigen::MatrixXd H = p_.lagrangian_hessian(map(n, x), sigma, Eigen::Map<const Eigen::VectorXd>(lambda, m));
      Ipopt::Index k = 0;
      for (Ipopt::Index i = 0; i < n; ++i)
        for (Ipopt::Index j = 0; j <= i; ++j) values[k++] = H(i, j);
    });
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index iter, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    iterations = iter;
    return !error;  // a captured exception stops the solve
  }

  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*,
                         Ipopt::Number obj, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x_final = map(n, x);
    objective = obj;
  }

  std::exception_ptr error;
  Eigen::VectorXd x_final;
  double objective = 0;
  int iterations = 0, evaluations = 0;

 private:
  static Eigen::VectorXd map(Ipopt::Index n, const Ipopt::Number* x) { return Eigen::Map<const Eigen::VectorXd>(x, n); }
  template <class F>
  bool guarded(F&& f) {
    if (error) return false;
    try {
      f();
      return true;
    } catch (...) {
      error = std::current_exception();
      return false;
    }
  }
  const NlpProblem& p_;
  Eigen::VectorXd x0_;
  std::vector<std::pair<int, int>> structure_;
  bool exact_;
};

}  // namespace

SolveResult solve_ipopt(const NlpProblem& problem, const Eigen::VectorXd& x0, const SolveOptions& options) {
  // Debian's Ipopt uses sequential MUMPS, whose Fortran state is global: two solves at once in one process
  // crash. Batch threads therefore take turns here (NLopt and CVODE need no such lock).
  static std::mutex mumps;
  std::lock_guard<std::mutex> lock(mumps);
  const bool exact = options.exact_hessian && problem.has_exact_hessian();
  Ipopt::SmartPtr<TnlpAdapter> nlp = new TnlpAdapter(problem, x0, exact);
  SolveResult r;
  // One application for the quiet solves of the process (under the lock above): creating one registers all of
  // Ipopt's ~300 options and initialising it sets up its journalists, about a fifth of a small solve here
  // (docs/benchmarks.md "Ipopt per solve"). Every option a solve depends on is set again below, each time.
  static Ipopt::SmartPtr<Ipopt::IpoptApplication> quiet;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = options.verbose ? nullptr : quiet;
  const bool fresh = !Ipopt::IsValid(app);
  if (fresh) app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", options.verbose ? 5 : 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("hessian_approximation", exact ? "exact" : "limited-memory");
  app->Options()->SetNumericValue("tol", options.tolerance);
  app->Options()->SetNumericValue("constr_viol_tol", options.constraint_tolerance);
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  // These problems have a handful of variables: the solve time is MUMPS's set-up, not the iterations.
  // A monotone barrier (one factorisation per iteration, not adaptive mu's several) and a small MUMPS
  // workspace cut it by a quarter (HS071: 21 -> 15 ms here).
  app->Options()->SetStringValue("mu_strategy", "monotone");
  app->Options()->SetIntegerValue("mumps_mem_percent", 1);
  // Every MUMPS call costs its own bookkeeping (MUMPS 5.5 sizes its save/restore structure on each call, most of
  // a call on these tiny systems): no iterative-refinement solve where the first solve's residual already meets
  // Ipopt's residual test (it still refines when it does not).
  app->Options()->SetIntegerValue("min_refinement_steps", 0);
  // Initialize("") reads no options file: a stray ipopt.opt in the working directory must neither change an
  // optimum nor, with an option this Ipopt does not know, stop it.
  if (fresh) {
    if (app->Initialize("") != Ipopt::Solve_Succeeded) {
      r.message = "Ipopt failed to initialise";
      r.x = x0;
      return r;
    }
    if (!options.verbose) quiet = app;
  }
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
  if (nlp->error) std::rethrow_exception(nlp->error);
  r.x = nlp->x_final.size() ? nlp->x_final : x0;
  r.objective = nlp->objective;
  r.iterations = nlp->iterations;
  r.evaluations = nlp->evaluations;
  switch (status) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
      r.status = SolveStatus::converged;
      r.message = status == Ipopt::Solve_Succeeded ? "Ipopt: optimal solution found" : "Ipopt: solved to acceptable level";
      break;
    case Ipopt::Infeasible_Problem_Detected:
      r.status = SolveStatus::infeasible;
      r.message = "Ipopt: the problem is locally infeasible";
      break;
    case Ipopt::Maximum_Iterations_Exceeded:
    case Ipopt::Maximum_CpuTime_Exceeded:
      r.status = SolveStatus::iteration_limit;
      r.message = "Ipopt: iteration or time limit";
      break;
    default:
      r.status = SolveStatus::error;
      r.message = "Ipopt stopped with status " + std::to_string(static_cast<int>(status));
  }
  if (r.x.size()) r.constraints = problem.constraints(r.x);
  return r;
}

}  // namespace screwprop
