#include "screwprop/model/geometry.hpp"

#include <gtest/gtest.h>

#include <boost/math/quadrature/tanh_sinh.hpp>
#include <cmath>

#include "../test_support.hpp"

using namespace screwprop;
using screwprop::fixtures::deg;

namespace {
// Area of the disc of radius R below the line z = -d (depth d below the centre): the integral of the chord
// length 2 sqrt(R^2 - z^2) from z = -R to min(-d, R), by tanh-sinh quadrature (exact up to its tolerance).
double segment_by_integration(double R, double d) {
  const double top = std::min(-d, R);
  if (top <= -R) return 0;
  boost::math::quadrature::tanh_sinh<double> q;
  return q.integrate([R](double z) { return 2 * std::sqrt(std::max(R * R - z * z, 0.0)); }, -R, top);
}
}  // namespace

TEST(SegmentArea, MatchesNumericalIntegration) {
  for (double d : {-0.02, -0.005, 0.0, 0.0075, 0.015, 0.024}) {
    const double R = 0.025;
    EXPECT_NEAR(segment_area(R, d), segment_by_integration(R, d), 1e-14) << "d = " << d;
  }
}

TEST(SegmentArea, LimitsAreFullAndEmptyDisc) {
  EXPECT_NEAR(segment_area(0.03, -0.03), std::numbers::pi * 0.03 * 0.03, 1e-15);
  EXPECT_NEAR(segment_area(0.03, -0.05), std::numbers::pi * 0.03 * 0.03, 1e-15);
  EXPECT_DOUBLE_EQ(segment_area(0.03, 0.03), 0.0);
  EXPECT_NEAR(segment_area(0.03, 0.0), std::numbers::pi * 0.03 * 0.03 / 2, 1e-15);
}

TEST(Geometry, PaperBaselineHelixAngleIsTenDegrees) {
  // Table 2: P = 0.0366 m at r = 0.024 + 0.009 m gives phi = 10.0 deg.
  Vehicle v = fixtures::paper_vehicle();
  v.options.pitch_mode = PitchMode::fixed_length;
  const Geometry g = compute_geometry(v.drive, v.options);
  EXPECT_NEAR(g.pitch_angle * 180 / std::numbers::pi, 10.0, 0.05);  // "10 deg" to the table's precision
  EXPECT_DOUBLE_EQ(g.effective_radius, 0.033);
}

TEST(Geometry, PitchModesHoldTheirQuantity) {
  Vehicle v = fixtures::paper_vehicle();
  v.drive.blade_height = 0.018;  // r = 0.042
  const Geometry ga = compute_geometry(v.drive, v.options);
  EXPECT_DOUBLE_EQ(ga.pitch_angle, deg(10));
  EXPECT_NEAR(ga.pitch_length, 2 * std::numbers::pi * 0.042 * std::tan(deg(10)), 1e-15);
  v.options.pitch_mode = PitchMode::fixed_length;
  const Geometry gl = compute_geometry(v.drive, v.options);
  EXPECT_DOUBLE_EQ(gl.pitch_length, 0.0366);
  EXPECT_NEAR(std::tan(gl.pitch_angle), 0.0366 / (2 * std::numbers::pi * 0.042), 1e-15);
}

TEST(Geometry, ElementAreasAndCounts) {
  Vehicle v = fixtures::paper_vehicle();
  const Geometry g = compute_geometry(v.drive, v.options);
  const double Rb = 0.024, r = 0.033, d = 0.024 - 0.0165;
  EXPECT_DOUBLE_EQ(g.surface_depth, d);
  EXPECT_NEAR(g.area_blade, segment_by_integration(r, d) - segment_by_integration(Rb, d), 1e-14);
  EXPECT_NEAR(g.area_ballast, 2 * std::acos(d / Rb) * Rb * g.pitch_length, 1e-15);
  EXPECT_NEAR(g.area_wall, 2 * std::acos(d / r) * r * g.pitch_length, 1e-15);
  EXPECT_NEAR(g.volume, g.area_blade * g.pitch_length, 1e-18);
  EXPECT_NEAR(g.elements, 0.319 / g.pitch_length, 1e-12);
  v.options.load_sharing = LoadSharing::single;
  EXPECT_EQ(compute_geometry(v.drive, v.options).elements, 1.0);
}

TEST(Geometry, BladeTipReferenceMovesTheSurface) {
  Vehicle v = fixtures::paper_vehicle();
  v.options.sinkage_reference = SinkageReference::blade_tip;
  const Geometry g = compute_geometry(v.drive, v.options);
  EXPECT_DOUBLE_EQ(g.surface_depth, 0.033 - 0.0165);
  // The tip is s deep: the wetted chord at r has half-angle acos((r - s)/r).
  EXPECT_NEAR(g.alpha_tip, std::acos((0.033 - 0.0165) / 0.033), 1e-15);
}

TEST(GeometryDomain, RejectsBadDrives) {
  Vehicle v = fixtures::paper_vehicle();
  EXPECT_FALSE(geometry_problem(v.drive, v.options));
  Vehicle buried = v;
  buried.drive.sinkage = 0.048;  // surface at the ballast top
  ASSERT_TRUE(geometry_problem(buried.drive, buried.options));
  EXPECT_EQ(geometry_problem(buried.drive, buried.options)->key, "drive.sinkage");
  Vehicle tip = v;
  tip.options.sinkage_reference = SinkageReference::blade_tip;
  tip.drive.blade_height = 0.02;  // h >= s: ballast out of the soil
  ASSERT_TRUE(geometry_problem(tip.drive, tip.options));
  Vehicle neg = v;
  neg.drive.blade_height = -1e-3;
  EXPECT_EQ(geometry_problem(neg.drive, neg.options)->key, "drive.blade_height");
  Vehicle nan = v;
  nan.drive.length = std::nan("");
  EXPECT_EQ(geometry_problem(nan.drive, nan.options)->key, "drive.length");
}

TEST(Geometry, PitchRelationHasOneHomeBothWays) {
  // P = 2 pi r tan(phi) and its inverse, at the paper's baseline (r = 33 mm: 10 deg gives 36.6 mm).
  const double r = tip_radius(0.048, 0.009);
  EXPECT_DOUBLE_EQ(r, 0.033);
  EXPECT_NEAR(pitch_length_of(r, deg(10)), 0.0366, 1e-4);
  EXPECT_DOUBLE_EQ(outer_diameter(0.048, 0.009), 2 * r);
  EXPECT_NEAR(pitch_angle_of(r, pitch_length_of(r, deg(10))), deg(10), 1e-15);
  // compute_geometry composes the same functions in both pitch modes.
  Vehicle v = fixtures::paper_vehicle();
  EXPECT_EQ(compute_geometry(v.drive, v.options).pitch_length, pitch_length_of(r, v.drive.pitch_angle));
  v.options.pitch_mode = PitchMode::fixed_length;
  EXPECT_EQ(compute_geometry(v.drive, v.options).pitch_angle, pitch_angle_of(r, v.drive.pitch_length));
}

TEST(Geometry, DisplacedWaterOfBothBallasts) {
  // 2 rho_w pi R_b^2 L: the paper's 48 mm x 0.319 m ballasts displace 1.15 kg of water (docs/optimize.md).
  const Vehicle v = fixtures::paper_vehicle();
  const Geometry g = compute_geometry(v.drive, v.options);
  EXPECT_NEAR(displaced_water_mass(g, v.drive.length, 1000.0), 2 * 1000 * std::numbers::pi * 0.024 * 0.024 * 0.319, 1e-12);
  EXPECT_NEAR(displaced_water_mass(g, v.drive.length, 1000.0), 1.1545, 1e-4);
}
