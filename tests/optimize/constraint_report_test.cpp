#include "screwprop/optimize/constraint_report.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "screwprop/config/optimize_section.hpp"
#include "screwprop/config/problem_file.hpp"
#include "screwprop/model/check.hpp"
#include "screwprop/model/keys.hpp"
#include "screwprop/model/payload.hpp"

using namespace screwprop;

namespace {
const std::string kSource = SCREWPROP_SOURCE_DIR;

const ConstraintValue& row(const std::vector<ConstraintValue>& rows, const std::string& name) {
  for (const auto& r : rows)
    if (r.name == name) return r;
  throw std::runtime_error("no row " + name);
}

// The vehicle of the problem at a design and payload, as the model's own check sees it.
Vehicle at(Vehicle v, double D, double h, double payload) {
  set_value(v, "drive.ballast_diameter", D);
  set_value(v, "drive.blade_height", h);
  v.rover.payload = payload;
  return v;
}
}  // namespace

// With SF = 1 and no other limit (paper_maarco), the substrate row is the model's check and the largest payload
// the rows allow is the model's own payload search: two independent computations of the same numbers.
TEST(ConstraintReport, SoilRowIsTheModelsCheckAndItsPayloadTheModelsSearch) {
  const Problem p = load_problem(kSource + "/problems/paper_maarco.yaml");
  const OptimizeSpec spec = read_optimize_section(p).spec;
  for (const auto& sub : p.substrates) {
    const ConstraintReport report(p.vehicle, {sub}, spec);
    for (double D : {0.04, 0.08, 0.13})
      for (double h : {0.006, 0.015, 0.025}) {
        const DesignValues design{{"drive.ballast_diameter", D}, {"drive.blade_height", h}};
        const CheckResult c = check_design(at(p.vehicle, D, h, 7.0), sub);
        const ConstraintValue u = row(report.at(design, 7.0), "substrate." + sub.name);
        EXPECT_NEAR(u.value, c.utilization, 1e-9 * c.utilization) << sub.name << " D " << D << " h " << h;
        EXPECT_DOUBLE_EQ(u.limit, 1.0);
        EXPECT_EQ(u.holds, c.utilization <= 1.0);
        const PayloadResult m = max_payload(at(p.vehicle, D, h, 0.0), sub);
        const auto lim = report.max_payload(design);
        if (m.status == PayloadStatus::ok) {
          EXPECT_NEAR(lim.payload, m.max_payload, 1e-6 * m.max_payload) << sub.name << " D " << D << " h " << h;
          EXPECT_EQ(report.rows().at(lim.binding).name, "substrate." + sub.name);
        } else if (m.status == PayloadStatus::infeasible) {
          EXPECT_TRUE(std::isnan(lim.payload));
        }
      }
  }
}

// maarco_design's limits in closed form: tau from the check's steady state, flotation k (m + 2 m_HD) against
// 2 rho_w pi (D/2)^2 L, the envelope D + 2h.
TEST(ConstraintReport, LimitsInPhysicalUnits) {
  const Problem p = load_problem(kSource + "/problems/maarco_design.yaml");
  const OptimizeSpec spec = read_optimize_section(p).spec;
  const Substrate snow = select_substrates(p, {"snow"}).front();
  const ConstraintReport report(p.vehicle, {snow}, spec);
  const double D = 0.15, h = 0.012, m = 9.0;
  const auto rows = report.at({{"drive.ballast_diameter", D}, {"drive.blade_height", h}}, m);
  const CheckResult c = check_design(at(p.vehicle, D, h, m), snow);
  const ConstraintValue& tau = row(rows, "motor_torque_max");
  EXPECT_NEAR(tau.value, c.steady.motor_torque, 1e-12 * c.steady.motor_torque);
  EXPECT_DOUBLE_EQ(tau.limit, *spec.motor_torque_max);
  EXPECT_EQ(tau.unit, "N m");
  const ConstraintValue& flot = row(rows, "flotation");
  EXPECT_NEAR(flot.value, *spec.flotation_reserve * (m + 2 * c.drive_mass), 1e-12 * flot.value);
  const double displaced = 2 * spec.water_density * std::numbers::pi * (D / 2) * (D / 2) * p.vehicle.drive.length;
  EXPECT_NEAR(flot.limit, displaced, 1e-12 * displaced);
  const ConstraintValue& env = row(rows, "envelope_max");
  EXPECT_NEAR(env.value, D + 2 * h, 1e-15);
  EXPECT_EQ(env.holds, D + 2 * h <= *spec.envelope_max);
  const ConstraintValue& soil = row(rows, "substrate.snow");
  EXPECT_NEAR(soil.value, c.utilization, 1e-9 * c.utilization);
  EXPECT_NEAR(soil.limit, 1 / spec.safety_factor, 1e-15);
  // A key that is no variable of the spec is refused, naming it.
  try {
    report.at({{"drive.length", 0.5}}, m);
    FAIL() << "drive.length is no variable";
  } catch (const DesignError& e) {
    EXPECT_EQ(e.key(), "drive.length");
  }
}
