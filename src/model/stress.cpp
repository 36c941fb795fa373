#include "screwprop/model/stress.hpp"

#include <Eigen/Eigenvalues>
#include <limits>

namespace screwprop {

PrincipalStresses principal_stresses(const Eigen::Matrix3d& tensor) {
  // computeDirect: closed-form (trigonometric) solver for 3x3, ~10x faster than the QL iteration;
  // tests compare it with Eigen's general EigenSolver.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(tensor);
  return {solver.eigenvalues(), solver.eigenvectors()};  // ascending order
}

PrincipalStresses principal_values(const Eigen::Matrix3d& tensor) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(tensor, Eigen::EigenvaluesOnly);
  return {solver.eigenvalues(), Eigen::Matrix3d::Zero()};
}

double shear_strength(double sigma_ms, const Substrate& sub, FailureCriterion criterion) {
  // Tension is positive, so compression (sigma_ms < 0) strengthens: docs/model.md §5, erratum of eq 65.
  switch (criterion) {
    case FailureCriterion::paper:
      return sub.cohesion - sigma_ms * std::tan(sub.friction_angle);
    case FailureCriterion::mohr_coulomb:
      return sub.cohesion * std::cos(sub.friction_angle) - sigma_ms * std::sin(sub.friction_angle);
  }
  return 0;
}

double failure_margin(const PrincipalStresses& p, const Substrate& sub, FailureCriterion criterion) {
  return p.tau_max() - shear_strength(p.sigma_at_max_shear(), sub, criterion);
}

double utilization(const PrincipalStresses& p, const Substrate& sub, FailureCriterion criterion) {
  const double strength = shear_strength(p.sigma_at_max_shear(), sub, criterion);
  if (strength <= 0) return std::numeric_limits<double>::infinity();
  return p.tau_max() / strength;
}

}  // namespace screwprop
