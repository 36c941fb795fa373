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

double failure_margin(const PrincipalStresses& p, const Substrate& sub, FailureCriterion criterion) {
  return safety_margin(p.values[0], p.values[2], sub, criterion, 1.0);
}

double utilization(const PrincipalStresses& p, const Substrate& sub, FailureCriterion criterion) {
  const double strength = shear_strength(p.sigma_at_max_shear(), sub, criterion);
  if (strength <= 0) return std::numeric_limits<double>::infinity();
  return p.tau_max() / strength;
}

}  // namespace screwprop
