#include "screwprop/model/stress.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <random>

#include "../test_support.hpp"
#include "screwprop/model/autodiff.hpp"
#include "screwprop/model/check.hpp"

using namespace screwprop;
using screwprop::fixtures::deg;

TEST(PrincipalStresses, AgreeWithEigenGeneralSolver) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-5000, 5000);
  for (int k = 0; k < 500; ++k) {
    Eigen::Matrix3d S;
    S << -std::abs(u(rng)), 0, u(rng), 0, 0, u(rng), 0, 0, -std::abs(u(rng));
    S(2, 0) = S(0, 2);
    S(2, 1) = S(1, 2);
    const auto p = principal_stresses(S);
    Eigen::EigenSolver<Eigen::Matrix3d> general(S);
    std::vector<double> ev{general.eigenvalues()[0].real(), general.eigenvalues()[1].real(),
                           general.eigenvalues()[2].real()};
    std::sort(ev.begin(), ev.end());
    const double scale = S.cwiseAbs().maxCoeff();
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(p.values[i], ev[i], 1e-11 * scale);
    EXPECT_LE(p.values[0], p.values[1]);
    EXPECT_LE(p.values[1], p.values[2]);
    EXPECT_GE(p.tau_max(), 0);
    // Eigenvectors reconstruct the tensor.
    EXPECT_LT((p.vectors * p.values.asDiagonal() * p.vectors.transpose() - S).norm(), 1e-10 * scale);
  }
}

TEST(PrincipalStresses, DiagonalTensorClosedForm) {
  Eigen::Matrix3d S = Eigen::Vector3d(-300, 0, -1200).asDiagonal();
  const auto p = principal_stresses(S);
  EXPECT_NEAR(p.values[0], -1200, 1e-9);
  EXPECT_NEAR(p.values[2], 0, 1e-9);
  EXPECT_NEAR(p.tau_max(), 600, 1e-9);
  EXPECT_NEAR(p.sigma_at_max_shear(), -600, 1e-9);
}

TEST(Strength, CompressionStrengthensBothCriteria) {
  const Substrate s = fixtures::dry_sand();
  EXPECT_NEAR(shear_strength(-1000, s, FailureCriterion::paper), 1040 + 1000 * std::tan(deg(28)), 1e-9);
  EXPECT_NEAR(shear_strength(-1000, s, FailureCriterion::mohr_coulomb),
              1040 * std::cos(deg(28)) + 1000 * std::sin(deg(28)), 1e-9);
  EXPECT_GT(shear_strength(-2000, s, FailureCriterion::paper), shear_strength(-1000, s, FailureCriterion::paper));
}

TEST(Strength, OneStrengthLineForEveryCaller) {
  // eq 65 (corrected) as tau_sub = intercept - slope sigma_ms: the failure margin, the payload search's convex
  // form and the optimiser's safety margin all read this line.
  const Substrate s = fixtures::dry_sand();
  const StrengthLine paper = strength_line(s, FailureCriterion::paper);
  EXPECT_EQ(paper.intercept, s.cohesion);
  EXPECT_EQ(paper.slope, std::tan(s.friction_angle));
  const StrengthLine mc = strength_line(s, FailureCriterion::mohr_coulomb);
  EXPECT_EQ(mc.intercept, s.cohesion * std::cos(s.friction_angle));
  EXPECT_EQ(mc.slope, std::sin(s.friction_angle));
  PrincipalStresses p;
  p.values << -3000, -500, 200;
  EXPECT_EQ(failure_margin(p, s, FailureCriterion::paper), p.tau_max() - shear_strength(p.sigma_at_max_shear(), s, FailureCriterion::paper));
  EXPECT_EQ(safety_margin(-3000.0, 200.0, s, FailureCriterion::paper, 1.0), failure_margin(p, s, FailureCriterion::paper));
}

TEST(Strength, TemplatedSubstrateGivesTheParameterDerivatives) {
  // The same margin on SubstrateT<AutoDiff> seeded on (c, phi_F): d margin / dc = -intercept'(c) = -1 (paper),
  // d margin / d phi_F = sigma_ms / cos^2(phi_F).
  const Substrate s = fixtures::snow();
  SubstrateT<AutoDiff> sa;
  sa.cohesion = ad_variable(s.cohesion, 2, 0);
  sa.friction_angle = ad_variable(s.friction_angle, 2, 1);
  const AutoDiff lo = ad_constant(-3000, 2), hi = ad_constant(200, 2), sf = ad_constant(1.2, 2);
  const AutoDiff m = safety_margin(lo, hi, sa, FailureCriterion::paper, sf);
  EXPECT_EQ(m.value(), safety_margin(-3000.0, 200.0, s, FailureCriterion::paper, 1.2));
  EXPECT_DOUBLE_EQ(m.derivatives()[0], -1.0);
  const double c = std::cos(s.friction_angle);
  EXPECT_NEAR(m.derivatives()[1], -1400.0 / (c * c), 1e-9);
}

TEST(Strength, MohrCoulombTangentTouchesTheCircle) {
  // The Mohr-Coulomb line tau = c - sigma tan(phi) (compression negative) is tangent to the circle of
  // centre sigma_ms, radius tau_max exactly when tau_max = c cos(phi) - sigma_ms sin(phi).
  const Substrate s = fixtures::snow();
  const double sigma_ms = -2500, R = shear_strength(sigma_ms, s, FailureCriterion::mohr_coulomb);
  const double t = std::tan(s.friction_angle);
  // distance from (sigma_ms, 0) to the line t sigma + tau - c = 0
  EXPECT_NEAR(std::abs(t * sigma_ms - s.cohesion) / std::sqrt(1 + t * t), R, 1e-9);
}

TEST(ElementStresses, TensorEntriesFollowEq54To60) {
  Vehicle v = fixtures::paper_vehicle();
  const Geometry g = compute_geometry(v.drive, v.options);
  const double W = 70, N = 5;
  const auto e = element_stresses(g, W, N, v.contact, 1638.3);
  const double n = g.elements;
  EXPECT_NEAR(e.tensor(0, 0), -N / (n * g.area_blade), 1e-9);
  EXPECT_NEAR(e.tensor(1, 2), 0.35 * N / (n * g.area_blade), 1e-9);
  const double mass = 1638.3 * g.area_blade * g.pitch_length;
  const double Nw = W / n + mass * 9.81;
  EXPECT_NEAR(e.tensor(2, 2), -(W / (n * g.area_ballast) + Nw / g.area_wall) / 2, 1e-9);
  EXPECT_NEAR(e.tensor(0, 2), (0.35 * W / (n * g.area_ballast) + 0.2 * Nw / g.area_wall) / 2, 1e-9);
  EXPECT_EQ(e.tensor(0, 1), 0);
  EXPECT_EQ(e.tensor(1, 1), 0);
  EXPECT_EQ(e.tensor, e.tensor.transpose());
}

TEST(Check, UtilisationRisesWithPayloadOnThePaperGrid) {
  for (Vehicle v : fixtures::paper_grid()) {
    for (const auto& sub : fixtures::paper_substrates()) {
      double last = -1;
      for (double m = 0; m <= 100; m += 5) {
        v.rover.payload = m;
        const auto r = check_design(v, sub);
        EXPECT_GE(r.tau_max, 0);
        EXPECT_GT(r.utilization, last) << sub.name << " D " << v.drive.ballast_diameter << " h " << v.drive.blade_height << " m " << m;
        last = r.utilization;
      }
    }
  }
}

TEST(Check, RejectsSelfLockingHelix) {
  Vehicle v = fixtures::paper_vehicle();
  v.drive.pitch_angle = std::atan(1 / 0.35) + 1e-6;
  EXPECT_THROW(check_design(v, fixtures::dry_sand()), DesignError);
}
