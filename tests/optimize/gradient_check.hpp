#pragma once
// Checks an NlpProblem's analytic first and second derivatives against central differences, and says which
// entry is worst by the names the problem gives its rows and columns (Ceres's ProbeResults habit).
#include <algorithm>
#include <cmath>
#include <ostream>
#include <string>

#include "screwprop/optimize/nlp.hpp"

namespace screwprop::fixtures {

/// The worst entry of one derivative check.
struct DerivativeCheck {
  double error = 0;         ///< |analytic - central difference| / max(1, |analytic|) [-]
  int row = -1;             ///< constraint row (gradient check; -1: the objective) or variable (Hessian check)
  int column = -1;          ///< variable
  std::string row_name;     ///< "objective", the constraint's or the variable's name
  std::string column_name;  ///< the variable's name
  double analytic = 0, central_difference = 0;
};

inline std::ostream& operator<<(std::ostream& os, const DerivativeCheck& c) {
  return os << "worst entry d " << c.row_name << " / d " << c.column_name << " (row " << c.row << ", column "
            << c.column << "): analytic " << c.analytic << ", central difference " << c.central_difference
            << ", error " << c.error;
}

namespace detail {
inline void keep_worst(DerivativeCheck& worst, double analytic, double numeric, int row, int column) {
  const double e = std::abs(numeric - analytic) / std::max(1.0, std::abs(analytic));
  if (e > worst.error || worst.column < 0) {
    worst.error = e;
    worst.row = row;
    worst.column = column;
    worst.analytic = analytic;
    worst.central_difference = numeric;
  }
}
}  // namespace detail

/// The objective gradient and the constraint Jacobian against central differences of step h max(1, |x_i|).
inline DerivativeCheck check_gradient(const NlpProblem& p, const Eigen::VectorXd& x, double h = 1e-6) {
  const Eigen::VectorXd gf = p.objective_gradient(x);
  const Eigen::MatrixXd J = p.jacobian(x);
  DerivativeCheck worst;
  for (int i = 0; i < p.num_variables(); ++i) {
    const double step = h * std::max(1.0, std::abs(x[i]));
    Eigen::VectorXd a = x, b = x;
    a[i] += step;
    b[i] -= step;
    detail::keep_worst(worst, gf[i], (p.objective(a) - p.objective(b)) / (2 * step), -1, i);
    const Eigen::VectorXd dg = (p.constraints(a) - p.constraints(b)) / (2 * step);
    for (int j = 0; j < dg.size(); ++j) detail::keep_worst(worst, J(j, i), dg[j], j, i);
  }
  if (worst.column >= 0) {
    worst.row_name = worst.row < 0 ? "objective" : p.constraint_name(worst.row);
    worst.column_name = p.variable_name(worst.column);
  }
  return worst;
}

/// The Hessian of the Lagrangian against central differences of its exact gradient; row and column are
/// both variables.
inline DerivativeCheck check_hessian(const NlpProblem& p, const Eigen::VectorXd& x, double sigma,
                                     const Eigen::VectorXd& lambda, double h = 1e-6) {
  const Eigen::MatrixXd H = p.lagrangian_hessian(x, sigma, lambda);
  auto grad = [&](const Eigen::VectorXd& y) -> Eigen::VectorXd {
    return sigma * p.objective_gradient(y) + p.jacobian(y).transpose() * lambda;
  };
  DerivativeCheck worst;
  for (int i = 0; i < x.size(); ++i) {
    const double step = h * std::max(1.0, std::abs(x[i]));
    Eigen::VectorXd a = x, b = x;
    a[i] += step;
    b[i] -= step;
    const Eigen::VectorXd col = (grad(a) - grad(b)) / (2 * step);
    for (int j = 0; j < x.size(); ++j) detail::keep_worst(worst, H(j, i), col[j], j, i);
  }
  if (worst.column >= 0) {
    worst.row_name = p.variable_name(worst.row);
    worst.column_name = p.variable_name(worst.column);
  }
  return worst;
}

/// Wraps a problem and spoils one Jacobian entry (row >= 0) or one Hessian diagonal entry (row < 0) by a
/// relative `error`: the checker must catch it.
class WrongJacobian : public NlpProblem {
 public:
  WrongJacobian(const NlpProblem& p, int row, int col, double error) : p_(p), row_(row), col_(col), error_(error) {}
  int num_variables() const override { return p_.num_variables(); }
  int num_constraints() const override { return p_.num_constraints(); }
  void bounds(Eigen::VectorXd& a, Eigen::VectorXd& b) const override { p_.bounds(a, b); }
  void constraint_bounds(Eigen::VectorXd& a, Eigen::VectorXd& b) const override { p_.constraint_bounds(a, b); }
  Eigen::VectorXd start() const override { return p_.start(); }
  double objective(const Eigen::VectorXd& x) const override { return p_.objective(x); }
  Eigen::VectorXd objective_gradient(const Eigen::VectorXd& x) const override { return p_.objective_gradient(x); }
  Eigen::VectorXd constraints(const Eigen::VectorXd& x) const override { return p_.constraints(x); }
  Eigen::MatrixXd jacobian(const Eigen::VectorXd& x) const override {
    Eigen::MatrixXd J = p_.jacobian(x);
    if (row_ >= 0) J(row_, col_) *= 1 + error_;
    return J;
  }
  bool has_exact_hessian() const override { return p_.has_exact_hessian(); }
  // The Hessian is spoiled instead when row_ < 0: entry (col_, col_) off by `error_`.
  Eigen::MatrixXd lagrangian_hessian(const Eigen::VectorXd& x, double s, const Eigen::VectorXd& l) const override {
    Eigen::MatrixXd H = p_.lagrangian_hessian(x, s, l);
    if (row_ < 0) H(col_, col_) *= 1 + error_;
    return H;
  }
  std::string variable_name(int i) const override { return p_.variable_name(i); }
  std::string constraint_name(int j) const override { return p_.constraint_name(j); }

 private:
  const NlpProblem& p_;
  int row_, col_;
  double error_;
};

}  // namespace screwprop::fixtures
