#include "screwprop/model/payload.hpp"

#include <gtest/gtest.h>

#include "../test_support.hpp"

using namespace screwprop;
using screwprop::fixtures::deg;

namespace {
double utilization_at(Vehicle v, const Substrate& s, double payload) {
  v.rover.payload = payload;
  return check_design(v, s).utilization;
}
bool fails_at(Vehicle v, const Substrate& s, double payload) {
  v.rover.payload = payload;
  return check_design(v, s).fails;
}
}  // namespace

TEST(MaxPayload, UtilisationIsOneAtEveryResultOfThePaperGrid) {
  int ok = 0;
  for (const Vehicle& v : fixtures::paper_grid()) {
    for (const auto& sub : fixtures::paper_substrates()) {
      const PayloadResult r = max_payload(v, sub);
      if (r.status != PayloadStatus::ok) continue;
      ++ok;
      EXPECT_NEAR(utilization_at(v, sub, r.max_payload), 1.0, 1e-9);
      EXPECT_FALSE(fails_at(v, sub, r.max_payload));  // the feasible side of the root
      EXPECT_TRUE(fails_at(v, sub, r.max_payload + 1e-8));
      // U < 1 on the whole of [0, m*]
      for (double f = 0; f < 1; f += 0.125) EXPECT_LT(utilization_at(v, sub, f * r.max_payload), 1.0);
      EXPECT_LT(r.evaluations, 80);
    }
  }
  EXPECT_GT(ok, 300);
}

TEST(MaxPayload, PaperBaselineOrdering) {
  // §3.3: sandy loam (higher c) carries more than clayey soil; dry sand (higher phi) more than snow.
  const Vehicle v = fixtures::paper_vehicle();
  const double sand = max_payload(v, fixtures::dry_sand()).max_payload;
  const double loam = max_payload(v, fixtures::sandy_loam()).max_payload;
  const double clay = max_payload(v, fixtures::clayey_soil()).max_payload;
  const double snow = max_payload(v, fixtures::snow()).max_payload;
  EXPECT_GT(loam, clay);
  EXPECT_GT(sand, snow);
}

TEST(MaxPayload, InfeasibleWhenTheEmptyRoverFails) {
  Vehicle v = fixtures::paper_vehicle();
  Substrate weak = fixtures::snow();
  weak.cohesion = 50;  // far too weak for the drives' own weight
  EXPECT_GE(utilization_at(v, weak, 0), 1.0);
  const PayloadResult r = max_payload(v, weak);
  EXPECT_EQ(r.status, PayloadStatus::infeasible);
}

TEST(MaxPayload, UnboundedWhenCompressionStrengthensFasterThanShearGrows) {
  Vehicle v = fixtures::paper_vehicle();
  Substrate stiff = fixtures::dry_sand();
  stiff.friction_angle = deg(70);  // paper criterion, phi_F > 45: the scanned (non-convex) path
  const PayloadResult r = max_payload(v, stiff);
  ASSERT_EQ(r.status, PayloadStatus::unbounded);
  for (double m : {1.0, 100.0, 1e4, 1e6}) EXPECT_LT(utilization_at(v, stiff, m), 1.0);
  stiff.friction_angle = deg(44);  // convex path, closed-form recession test
  const PayloadResult r2 = max_payload(v, stiff);
  for (double m : {1.0, 100.0, 1e4, 1e6})
    if (r2.status == PayloadStatus::unbounded) EXPECT_LT(utilization_at(v, stiff, m), 1.0);
}

TEST(MaxPayload, IgnoresTheFilePayload) {
  Vehicle a = fixtures::paper_vehicle(0), b = fixtures::paper_vehicle(55);
  EXPECT_EQ(max_payload(a, fixtures::dry_sand()).max_payload, max_payload(b, fixtures::dry_sand()).max_payload);
}

TEST(BladeForceWindow, FailsExactlyAtItsEdges) {
  int lower_edges = 0, windows = 0;
  for (const auto& opt : fixtures::all_options()) {
    Vehicle v = fixtures::paper_vehicle();
    v.options = opt;
    if (geometry_problem(v.drive, v.options)) continue;
    const Geometry g = compute_geometry(v.drive, v.options);
    for (const auto& sub : fixtures::paper_substrates()) {
      for (double W : {20.0, 60.0, 150.0, 400.0}) {
        const auto u = [&](double N) {
          return utilization(principal_stresses(element_stresses(g, W, N, v.contact, sub.density).tensor), sub,
                             opt.failure_criterion);
        };
        const BladeForceWindow w = blade_force_window(g, W, v.contact, sub, opt.failure_criterion);
        if (!w.holds) {
          for (double N = 0; N < 1000; N += 1) EXPECT_GE(u(N), 1.0);
          continue;
        }
        ++windows;
        ASSERT_LT(w.lower, w.upper);
        EXPECT_NEAR(u(w.upper), 1.0, 1e-9);
        EXPECT_GE(u(w.upper * (1 + 1e-6)), 1.0);
        if (w.lower > 0) {
          ++lower_edges;
          EXPECT_NEAR(u(w.lower), 1.0, 1e-9);
          EXPECT_GE(u(w.lower * (1 - 1e-6)), 1.0);
        }
        for (double f = 0.05; f < 1; f += 0.1) EXPECT_LT(u(w.lower + f * (w.upper - w.lower)), 1.0);
      }
    }
  }
  EXPECT_GT(windows, 50);
  EXPECT_GT(lower_edges, 0);  // the confining effect of the blade force does occur on the paper's rover
}

TEST(BladeForceWindow, SteadyForceAtMaxPayloadIsOnAnEdge) {
  // At m*, the steady blade force of eq 51 sits on an edge of the window for that drive load.
  const Vehicle v = fixtures::paper_vehicle();
  const Geometry g = compute_geometry(v.drive, v.options);
  for (const auto& sub : fixtures::paper_substrates()) {
    const PayloadResult r = max_payload(v, sub);
    ASSERT_EQ(r.status, PayloadStatus::ok);
    const double W = (r.max_payload + 2 * v.drive.mass) * kGravity / 2;
    const double N = steady_normal_force(W, g.pitch_angle, v.contact.mu_drive);
    const BladeForceWindow w = blade_force_window(g, W, v.contact, sub, v.options.failure_criterion);
    const double edge = std::abs(w.lower - N) < std::abs(w.upper - N) ? w.lower : w.upper;
    EXPECT_NEAR(edge, N, 1e-6 * N) << sub.name << " window [" << w.lower << ", " << w.upper << "]";
  }
}

namespace {
// The lightest drive of the paper's grid (0.5 D, 0.5 h) under the whole tier with a 40 N pull: empty, the fixed
// pull's blade force breaks the element; heavier, the weight presses the element and adds traction, and every
// limit holds from about 3 to 15 kg (tests/reference/compare_tier_cli.py checks the edges independently).
Vehicle pulling_light_drive() {
  Vehicle v = fixtures::paper_vehicle();
  v.drive.ballast_diameter = 0.024;
  v.drive.blade_height = 0.0045;
  v.rover.drawbar_pull = 40;
  v.options.sinkage = SinkageModel::bekker;
  v.options.bearing_check = BearingCheck::on;
  v.options.motion_resistance = MotionResistance::compaction;
  v.options.traction = TractionModel::janosi;
  return v;
}
Substrate sandy_loam_tier() { return fixtures::with_tier_values(fixtures::sandy_loam(), 0.5, 770, 51910, 0.015); }
}  // namespace

TEST(PayloadWindow, AHeavierRoverHoldsWhereTheEmptyOneFailsAndTheEdgesAreSharp) {
  const Vehicle v = pulling_light_drive();
  const Substrate sub = sandy_loam_tier();
  PayloadResult r = max_payload(v, sub);
  ASSERT_EQ(r.status, PayloadStatus::infeasible);   // status and max payload keep their meaning
  add_payload_window(r, v, sub, 500.0);
  ASSERT_TRUE(r.window.has_value());
  const PayloadWindow& w = *r.window;
  EXPECT_DOUBLE_EQ(w.scan_top, 500.0);
  EXPECT_DOUBLE_EQ(w.resolution, 500.0 / kWindowScanSteps);
  ASSERT_TRUE(w.found);
  EXPECT_GT(w.lower, 1.0);
  EXPECT_LT(w.lower, w.upper);
  EXPECT_FALSE(w.open_above);
  // Every limit holds at both edges and between them.
  for (double f : {0.0, 0.25, 0.5, 0.75, 1.0})
    EXPECT_FALSE(failing_limit_at(v, sub, w.lower + f * (w.upper - w.lower)).has_value()) << "f " << f;
  // The edges are refined to kWindowTolerance relative: just outside each, the named limit fails.
  const auto below = failing_limit_at(v, sub, w.lower * (1 - 4 * kWindowTolerance));
  ASSERT_TRUE(below.has_value());
  EXPECT_EQ(*below, w.limit_below);
  EXPECT_EQ(w.limit_below, PayloadLimit::element);
  const auto above = failing_limit_at(v, sub, w.upper * (1 + 4 * kWindowTolerance));
  ASSERT_TRUE(above.has_value());
  EXPECT_EQ(*above, w.limit_above);
  // A coarser scan finds the same edges (they are the predicate's, not the grid's).
  const auto coarse = payload_window(v, sub, 100.0);
  ASSERT_TRUE(coarse && coarse->found);
  EXPECT_NEAR(coarse->lower, w.lower, 4 * kWindowTolerance * w.lower);
  EXPECT_NEAR(coarse->upper, w.upper, 4 * kWindowTolerance * w.upper);
}

TEST(PayloadWindow, NoneWhereTheEmptyRoverHoldsOrIsBuried) {
  const Vehicle v = fixtures::paper_vehicle();
  PayloadResult r = max_payload(v, fixtures::snow());
  ASSERT_EQ(r.status, PayloadStatus::ok);
  add_payload_window(r, v, fixtures::snow(), 500.0);
  EXPECT_FALSE(r.window.has_value());                       // the window starts at 0: max_payload says it
  EXPECT_FALSE(payload_window(v, fixtures::snow(), 500.0).has_value());
  Substrate weak = fixtures::snow();
  weak.cohesion = 50;                                        // fails at every payload: a scan that finds none
  PayloadResult none = max_payload(v, weak);
  ASSERT_EQ(none.status, PayloadStatus::infeasible);
  add_payload_window(none, v, weak, 500.0);
  ASSERT_TRUE(none.window.has_value());
  EXPECT_FALSE(none.window->found);
  EXPECT_THROW(payload_window(v, weak, 0.0), DesignError);
}

TEST(PayloadWindow, TheCoreModelsInfeasibleSaysWhy) {
  const Vehicle v = fixtures::paper_vehicle();
  Substrate weak = fixtures::snow();
  weak.cohesion = 50;
  const PayloadResult r = max_payload(v, weak);
  EXPECT_NE(r.reason.find("fails already without payload (U = "), std::string::npos) << r.reason;
}
