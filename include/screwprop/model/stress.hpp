#pragma once
// Stress state of one substrate element and the failure check (paper eq 53-66, docs/model.md §4).
#include <Eigen/Core>
#include <cmath>
#include <type_traits>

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
  T sigma_ballast;   ///< sigma_g = W / A_ballast [Pa]
  T tau_ballast;     ///< tau_R1 = F1 / A_ballast [Pa]
  T wall_force;      ///< N_w = W / n_e + m_sub g (eq 53, per element) [N]
  T sigma_wall;      ///< sigma_w = N_w / A_wall [Pa]
  T tau_wall;        ///< tau_w = mu2 N_w / A_wall [Pa]
  T element_mass;    ///< m_sub = rho V (eq 53) [kg]
  Matrix3T<T> tensor;  ///< S (eq 60) [Pa]
};

/// The stress tensor of one element for a drive load W [N] and a blade force N [N] (both per drive), with the
/// friction coefficients of `contact` and the substrate's bulk density rho [kg/m^3].
/// W and N are independent inputs so that the same function serves the steady state (N from eq 51)
/// and the blade-force capacity N_fail(W) of the transient model.
template <class T>
ElementStressesT<T> element_stresses(const GeometryT<T>& g, const T& drive_load, const T& normal_force,
                                     const ContactT<T>& contact, const T& density) {
  ElementStressesT<T> e;
  const T share_blade = g.elements * g.area_blade;
  const T share_top = g.elements * g.area_ballast;
  e.sigma_blade = normal_force / share_blade;
  e.tau_blade = contact.mu_drive * normal_force / share_blade;
  e.sigma_ballast = drive_load / share_top;
  e.tau_ballast = contact.mu_drive * drive_load / share_top;
  e.element_mass = density * g.volume;
  e.wall_force = drive_load / g.elements + e.element_mass * kGravity;
  e.sigma_wall = e.wall_force / g.area_wall;
  e.tau_wall = contact.mu_substrate * e.sigma_wall;
  const T sigma_gw = (e.sigma_ballast + e.sigma_wall) / 2.0;  // eq 56
  const T tau_1w = (e.tau_ballast + e.tau_wall) / 2.0;        // eq 59
  const T zero = 0.0 * normal_force;
  e.tensor << -e.sigma_blade, zero, tau_1w,  //
      zero, zero, e.tau_blade,                //
      tau_1w, e.tau_blade, -sigma_gw;         // eq 60
  return e;
}

/// tau_max = (lambda3 - lambda1) / 2 (eq 64): the largest shear stress [Pa] of principal stresses lambda1 <= lambda3.
template <class T>
T max_shear(const T& lambda_min, const T& lambda_max) {
  return (lambda_max - lambda_min) / 2.0;
}

/// sigma_ms = (lambda3 + lambda1) / 2 (eq 66): the normal stress [Pa] on the plane of maximum shear.
template <class T>
T normal_stress_at_max_shear(const T& lambda_min, const T& lambda_max) {
  return (lambda_max + lambda_min) / 2.0;
}

/// The Mohr-Coulomb line of eq 65 (corrected, docs/model.md §4-5) in the one form every caller reads:
/// tau_sub = intercept - slope sigma_ms, tension positive, so compression (sigma_ms < 0) strengthens.
template <class T>
struct StrengthLineT {
  T intercept;  ///< strength at sigma_ms = 0 [Pa]: c (paper) or c cos(phi_F) (mohr_coulomb)
  T slope;      ///< strength lost per unit of tension [-]: tan(phi_F) (paper) or sin(phi_F) (mohr_coulomb)
};
using StrengthLine = StrengthLineT<double>;

template <class T>
StrengthLineT<T> strength_line(const SubstrateT<T>& sub, FailureCriterion criterion) {
  using std::cos;
  using std::sin;
  using std::tan;
  if (criterion == FailureCriterion::paper) return {sub.cohesion, T(tan(sub.friction_angle))};
  return {T(sub.cohesion * cos(sub.friction_angle)), T(sin(sub.friction_angle))};
}

/// Shear strength on the plane of maximum shear, tau_sub(sigma_ms) (eq 65 corrected) [Pa].
template <class T>
T shear_strength(const std::type_identity_t<T>& sigma_at_max_shear, const SubstrateT<T>& sub, FailureCriterion criterion) {
  const StrengthLineT<T> line = strength_line(sub, criterion);
  return line.intercept - sigma_at_max_shear * line.slope;
}

/// SF tau_max - tau_sub (eq 64-66) from the extreme principal stresses [Pa]: <= 0 exactly when U <= 1/SF; with
/// SF = 1, >= 0 exactly when the element fails. Smooth in the stresses, unlike U, and free of the division, so
/// root finders and optimisers use it.
template <class T>
T safety_margin(const T& lambda_min, const T& lambda_max, const SubstrateT<T>& sub, FailureCriterion criterion,
                const T& safety_factor) {
  return safety_factor * max_shear(lambda_min, lambda_max) -
         shear_strength(normal_stress_at_max_shear(lambda_min, lambda_max), sub, criterion);
}

/// Principal stresses and what the failure check reads off them (eq 61-66).
struct PrincipalStresses {
  Eigen::Vector3d values;   ///< lambda1 <= lambda2 <= lambda3 [Pa]
  Eigen::Matrix3d vectors;  ///< unit eigenvectors, column i for values[i]
  double tau_max() const { return max_shear(values[0], values[2]); }                            ///< eq 64 [Pa]
  double sigma_at_max_shear() const { return normal_stress_at_max_shear(values[0], values[2]); }  ///< eq 66 [Pa]
};

/// Eigen-decomposition of a symmetric 3x3 tensor (closed-form solver, checked against the iterative one).
PrincipalStresses principal_stresses(const Eigen::Matrix3d& tensor);
/// The same without eigenvectors (the hot path of check and payload); `vectors` is left zero.
PrincipalStresses principal_values(const Eigen::Matrix3d& tensor);

/// The failure margin tau_max - strength [Pa]: >= 0 exactly when the element fails
/// (U >= 1, or strength <= 0 since tau_max >= 0). Continuous, unlike U, so root finders use it.
double failure_margin(const PrincipalStresses& p, const Substrate& sub, FailureCriterion criterion);

/// U = tau_max / strength; +inf when the strength is not positive.
double utilization(const PrincipalStresses& p, const Substrate& sub, FailureCriterion criterion);

}  // namespace screwprop
