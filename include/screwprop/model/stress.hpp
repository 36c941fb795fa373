#pragma once
// Stress state of one substrate element and the failure check (paper eq 53-66, docs/model.md §4).
#include <Eigen/Core>
#include <cmath>

#include "screwprop/model/geometry.hpp"
#include "screwprop/model/options.hpp"
#include "screwprop/model/parameters.hpp"

namespace screwprop {

template <class T>
using Matrix3T = Eigen::Matrix<T, 3, 3>;

/// The per-element stresses that populate the tensor (eq 54-60), tension positive.
template <class T>
struct ElementStressesT {
  T sigma_blade;     ///< sigma_R = N / A_blade [Pa]
  T tau_blade;       ///< tau_R2 = F2 / A_blade [Pa]
  T sigma_ballast;   ///< sigma_g = W / A_top [Pa]
  T tau_ballast;     ///< tau_R1 = F1 / A_top [Pa]
  T wall_force;      ///< N_w = W / n_e + m_sub g (eq 53, per element) [N]
  T sigma_wall;      ///< sigma_w = N_w / A_wall [Pa]
  T tau_wall;        ///< tau_w = mu2 N_w / A_wall [Pa]
  T element_mass;    ///< m_sub = rho V (eq 53) [kg]
  Matrix3T<T> tensor;  ///< S (eq 60) [Pa]
};

/// The stress tensor of one element for a drive load W and a blade force N (both per drive).
/// W and N are independent inputs so that the same function serves the steady state (N from eq 51)
/// and the blade-force capacity N_fail(W) of the transient model.
/// mu1, mu2 and rho may be plain numbers or the same scalar type as the rest (for parameter sensitivities).
template <class T, class P>
ElementStressesT<T> element_stresses(const GeometryT<T>& g, const T& drive_load, const T& normal_force, const P& mu1,
                                     const P& mu2, const P& density) {
  ElementStressesT<T> e;
  const T share_blade = g.elements * g.area_blade;
  const T share_top = g.elements * g.area_ballast;
  e.sigma_blade = normal_force / share_blade;
  e.tau_blade = mu1 * normal_force / share_blade;
  e.sigma_ballast = drive_load / share_top;
  e.tau_ballast = mu1 * drive_load / share_top;
  e.element_mass = density * g.volume;
  e.wall_force = drive_load / g.elements + e.element_mass * kGravity;
  e.sigma_wall = e.wall_force / g.area_wall;
  e.tau_wall = mu2 * e.sigma_wall;
  const T sigma_gw = (e.sigma_ballast + e.sigma_wall) / 2.0;  // eq 56
  const T tau_1w = (e.tau_ballast + e.tau_wall) / 2.0;        // eq 59
  const T zero = 0.0 * normal_force;
  e.tensor << -e.sigma_blade, zero, tau_1w,  //
      zero, zero, e.tau_blade,                //
      tau_1w, e.tau_blade, -sigma_gw;         // eq 60
  return e;
}

template <class T>
ElementStressesT<T> element_stresses(const GeometryT<T>& g, const T& drive_load, const T& normal_force,
                                     const Contact& contact, double density) {
  return element_stresses(g, drive_load, normal_force, contact.mu_drive, contact.mu_substrate, density);
}

/// Principal stresses and what the failure check reads off them (eq 61-66).
struct PrincipalStresses {
  Eigen::Vector3d values;   ///< lambda1 <= lambda2 <= lambda3 [Pa]
  Eigen::Matrix3d vectors;  ///< unit eigenvectors, column i for values[i]
  double tau_max() const { return (values[2] - values[0]) / 2.0; }          ///< eq 64 [Pa]
  double sigma_at_max_shear() const { return (values[2] + values[0]) / 2.0; }  ///< eq 66 [Pa]
};

/// Eigen-decomposition of a symmetric 3x3 tensor (closed-form solver, checked against the iterative one).
PrincipalStresses principal_stresses(const Eigen::Matrix3d& tensor);
/// The same without eigenvectors (the hot path of check and payload); `vectors` is left zero.
PrincipalStresses principal_values(const Eigen::Matrix3d& tensor);

/// Shear strength on the plane of maximum shear (eq 65 corrected, docs/model.md §4 and §5) [Pa].
double shear_strength(double sigma_at_max_shear, const Substrate& sub, FailureCriterion criterion);

/// The failure margin tau_max - strength [Pa]: >= 0 exactly when the element fails
/// (U >= 1, or strength <= 0 since tau_max >= 0). Continuous, unlike U, so root finders use it.
double failure_margin(const PrincipalStresses& p, const Substrate& sub, FailureCriterion criterion);

/// U = tau_max / strength; +inf when the strength is not positive.
double utilization(const PrincipalStresses& p, const Substrate& sub, FailureCriterion criterion);

}  // namespace screwprop
