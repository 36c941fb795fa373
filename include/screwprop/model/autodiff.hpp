#pragma once
// Exact first derivatives through the model: Eigen's forward-mode AutoDiffScalar for the smooth formulas,
// and first-order eigenvalue perturbation (d lambda_i = v_i' dS v_i) for the principal stresses.
#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>
#include <type_traits>
#include <utility>
#include <vector>

#include "screwprop/model/stress.hpp"

namespace screwprop {

using AutoDiff = Eigen::AutoDiffScalar<Eigen::VectorXd>;

/// Forward over forward: first and second derivatives (for the exact Hessian of the Lagrangian).
using AutoDiff2 = Eigen::AutoDiffScalar<Eigen::Matrix<AutoDiff, Eigen::Dynamic, 1>>;

inline AutoDiff2 ad2_variable(double v, int size, int index) {
  AutoDiff2 r;
  r.value() = AutoDiff(v, size, index);
  r.derivatives().resize(size);
  for (int k = 0; k < size; ++k) r.derivatives()[k] = AutoDiff(k == index ? 1.0 : 0.0, Eigen::VectorXd::Zero(size));
  return r;
}
inline AutoDiff2 ad2_constant(double v, int size) {
  AutoDiff2 r;
  r.value() = AutoDiff(v, Eigen::VectorXd::Zero(size));
  r.derivatives().resize(size);
  for (int k = 0; k < size; ++k) r.derivatives()[k] = AutoDiff(0.0, Eigen::VectorXd::Zero(size));
  return r;
}

/// A variable with value v that is direction `index` of `size`.
inline AutoDiff ad_variable(double v, int size, int index) { return AutoDiff(v, size, index); }
/// A constant (no derivative).
inline AutoDiff ad_constant(double v, int size) { return AutoDiff(v, Eigen::VectorXd::Zero(size)); }

/// (lambda_min, lambda_max) of a symmetric 3x3 tensor.
inline std::pair<double, double> extreme_eigenvalues(const Eigen::Matrix3d& S) {
  const auto p = principal_values(S);
  return {p.values[0], p.values[2]};
}

/// The same with derivatives. Valid where lambda_min and lambda_max are simple eigenvalues (they are unless the
/// tensor is isotropic in the plane of maximum shear, which no element under load is).
inline std::pair<AutoDiff, AutoDiff> extreme_eigenvalues(const Matrix3T<AutoDiff>& S) {
  Eigen::Matrix3d value;
  Eigen::Index size = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      value(i, j) = S(i, j).value();
      size = std::max(size, S(i, j).derivatives().size());
    }
  const PrincipalStresses p = principal_stresses(value);
  auto lambda = [&](int k) {
    const Eigen::Vector3d v = p.vectors.col(k);
    Eigen::VectorXd d = Eigen::VectorXd::Zero(size);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (S(i, j).derivatives().size() == size) d += v[i] * v[j] * S(i, j).derivatives();
    return AutoDiff(p.values[k], d);
  };
  return {lambda(0), lambda(2)};
}

/// The same with second derivatives, by second-order perturbation of a simple eigenvalue:
///   d2 lambda_k / da db = v_k' S_ab v_k + 2 sum_{j != k} (v_k' S_a v_j)(v_j' S_b v_k) / (lambda_k - lambda_j).
inline std::pair<AutoDiff2, AutoDiff2> extreme_eigenvalues(const Matrix3T<AutoDiff2>& S) {
  Eigen::Index n = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) n = std::max(n, S(i, j).derivatives().size());
  Eigen::Matrix3d value;
  std::vector<Eigen::Matrix3d> first(n, Eigen::Matrix3d::Zero());
  std::vector<std::vector<Eigen::Matrix3d>> second(n, std::vector<Eigen::Matrix3d>(n, Eigen::Matrix3d::Zero()));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const AutoDiff2& e = S(i, j);
      value(i, j) = e.value().value();
      for (Eigen::Index a = 0; a < e.derivatives().size(); ++a) {
        first[a](i, j) = e.derivatives()[a].value();
        const auto& d2 = e.derivatives()[a].derivatives();
        for (Eigen::Index b = 0; b < d2.size(); ++b) second[a][b](i, j) = d2[b];
      }
    }
  const PrincipalStresses p = principal_stresses(value);
  const double scale = std::max(1.0, value.cwiseAbs().maxCoeff());
  auto lambda = [&](int k) {
    const Eigen::Vector3d v = p.vectors.col(k);
    Eigen::VectorXd g(n);
    Eigen::MatrixXd H(n, n);
    std::vector<Eigen::Vector3d> proj(n);  // (v_j' S_a v_k)_j
    for (Eigen::Index a = 0; a < n; ++a) {
      g[a] = v.dot(first[a] * v);
      proj[a] = p.vectors.transpose() * (first[a] * v);
    }
    for (Eigen::Index a = 0; a < n; ++a)
      for (Eigen::Index b = 0; b < n; ++b) {
        double h = v.dot(second[a][b] * v);
        for (int j = 0; j < 3; ++j) {
          const double gap = p.values[k] - p.values[j];
          if (j != k && std::abs(gap) > 1e-12 * scale) h += 2 * proj[a][j] * proj[b][j] / gap;
        }
        H(a, b) = h;
      }
    AutoDiff2 r;
    r.value() = AutoDiff(p.values[k], g);
    r.derivatives().resize(n);
    for (Eigen::Index a = 0; a < n; ++a) r.derivatives()[a] = AutoDiff(g[a], Eigen::VectorXd(H.row(a).transpose()));
    return r;
  };
  return {lambda(0), lambda(2)};
}

/// The lift of a plain number to the scalar T: a constant with a zero derivative vector of `size` directions.
template <class T>
T constant_as(double v, int size) {
  if constexpr (std::is_same_v<T, double>)
    return v;
  else if constexpr (std::is_same_v<T, AutoDiff>)
    return ad_constant(v, size);
  else
    return ad2_constant(v, size);
}

/// The safety margin of eq 64-66 (stress.hpp) of a stress tensor, on any scalar: the extreme eigenvalues with
/// their derivatives, then the one margin formula.
template <class T>
T safety_margin(const Matrix3T<T>& S, const SubstrateT<T>& sub, FailureCriterion criterion, const T& safety_factor) {
  const auto [lo, hi] = extreme_eigenvalues(S);
  return safety_margin(T(lo), T(hi), sub, criterion, safety_factor);
}

}  // namespace screwprop
