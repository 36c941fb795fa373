#include "screwprop/config/problem_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <numbers>

using namespace screwprop;

namespace {
const std::string kPaper = std::string(SCREWPROP_SOURCE_DIR) + "/problems/paper_maarco.yaml";

std::string error_key(const std::vector<std::string>& sets) {
  try {
    load_problem(kPaper, sets);
  } catch (const ConfigError& e) {
    return e.key();
  }
  return "(no error)";
}
}  // namespace

TEST(ProblemFile, LoadsThePaperRover) {
  const Problem p = load_problem(kPaper);
  EXPECT_EQ(p.name, "paper_maarco");
  EXPECT_DOUBLE_EQ(p.vehicle.drive.ballast_diameter, 0.048);
  EXPECT_DOUBLE_EQ(p.vehicle.drive.sinkage, 0.0165);
  EXPECT_DOUBLE_EQ(p.vehicle.drive.pitch_angle, 10 * std::numbers::pi / 180);
  EXPECT_DOUBLE_EQ(p.vehicle.contact.mu_drive, 0.35);
  ASSERT_EQ(p.substrates.size(), 4u);
  EXPECT_EQ(p.substrates[0].name, "dry_sand");
  EXPECT_DOUBLE_EQ(p.substrates[0].cohesion, 1040);
  EXPECT_DOUBLE_EQ(p.substrates[3].density, 125);
  EXPECT_TRUE(p.substrates[0].bekker_n.has_value());
}

TEST(ProblemFile, OverridesUseUnitsAndOptions) {
  const Problem p = load_problem(kPaper, {"drive.blade_height=12 mm", "model.failure_criterion=mohr_coulomb",
                                          "substrate.cohesion=2 kPa"});
  EXPECT_DOUBLE_EQ(p.vehicle.drive.blade_height, 0.012);
  EXPECT_EQ(p.vehicle.options.failure_criterion, FailureCriterion::mohr_coulomb);
  for (const auto& s : p.substrates) EXPECT_DOUBLE_EQ(s.cohesion, 2000);
}

TEST(ProblemFile, OverridingOnePitchKeyDerivesTheOther) {
  const Problem p = load_problem(kPaper, {"drive.pitch_length=50mm", "model.pitch_mode=fixed_length"});
  EXPECT_DOUBLE_EQ(p.vehicle.drive.pitch_length, 0.05);
  EXPECT_NEAR(std::tan(p.vehicle.drive.pitch_angle), 0.05 / (2 * std::numbers::pi * 0.033), 1e-15);
}

TEST(ProblemFile, BadInputNamesTheKey) {
  EXPECT_EQ(error_key({"drive.blade_hieght=3mm"}), "drive.blade_hieght");
  EXPECT_EQ(error_key({"drive.blade_height=-3mm"}), "drive.blade_height");
  EXPECT_EQ(error_key({"drive.blade_height=0"}), "drive.blade_height");
  EXPECT_EQ(error_key({"drive.mass=0 kg"}), "drive.mass");
  EXPECT_EQ(error_key({"drive.length=3 kg"}), "drive.length");
  EXPECT_EQ(error_key({"drive.pitch_angle=10"}), "drive.pitch_angle");
  EXPECT_EQ(error_key({"drive.ballast_diameter=nan"}), "drive.ballast_diameter");
  EXPECT_EQ(error_key({"drive.ballast_diameter=.inf"}), "drive.ballast_diameter");
  EXPECT_EQ(error_key({"substrate.friction_angle=90 deg"}), "friction_angle");
  EXPECT_EQ(error_key({"substrate.friction_angle=0 deg"}), "friction_angle");
  EXPECT_EQ(error_key({"contact.mu_drive=6"}), "contact.mu_drive");  // mu1 tan(10 deg) >= 1
  EXPECT_EQ(error_key({"drive.sinkage=60mm"}), "drive.sinkage");    // buries the drive
  EXPECT_EQ(error_key({"model.sinkage_reference=blade_tip", "drive.blade_height=20mm"}), "drive.sinkage");
  EXPECT_EQ(error_key({"model.pitch_mode=sideways"}), "model.pitch_mode");
}

TEST(ProblemFile, UnknownKeySuggestsTheNearest) {
  try {
    load_problem(kPaper, {"drive.blade_hieght=3mm"});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'drive.blade_height'"), std::string::npos) << e.what();
  }
}

TEST(ProblemFile, AFilePitchHoldsAtTheFilesGeometryAsPitchModeSays) {
  // paper_maarco gives phi = 10 deg and P at r = 33 mm; --set h = 18 mm moves r to 42 mm.
  const Problem angle = load_problem(kPaper, {"drive.blade_height=18mm"});
  EXPECT_DOUBLE_EQ(angle.vehicle.drive.pitch_angle, 10 * std::numbers::pi / 180);  // fixed_angle: phi holds
  EXPECT_NEAR(angle.vehicle.drive.pitch_length, 2 * std::numbers::pi * 0.042 * std::tan(angle.vehicle.drive.pitch_angle), 1e-15);
  const Problem length = load_problem(kPaper, {"drive.blade_height=18mm", "model.pitch_mode=fixed_length"});
  const double P = 0.0366;  // the file's P (it agrees with phi at the file's r to 0.2 %)
  EXPECT_DOUBLE_EQ(length.vehicle.drive.pitch_length, P);  // fixed_length: P holds
  EXPECT_NEAR(std::tan(length.vehicle.drive.pitch_angle), P / (2 * std::numbers::pi * 0.042), 1e-14);

  // A file that gives only P, under fixed_angle: the angle P makes at the file's r = 33 mm holds (it used to
  // be derived at the --set geometry, so that P held whatever the pitch mode).
  std::ifstream paper(kPaper);
  std::stringstream text;
  text << paper.rdbuf();
  std::string only_length = text.str();
  const std::string angle_line = "  pitch_angle: 10 deg       # phi (Table 2)\n";
  ASSERT_NE(only_length.find(angle_line), std::string::npos);
  only_length.erase(only_length.find(angle_line), angle_line.size());
  const std::string path = std::string(SCREWPROP_SOURCE_DIR) + "/problems/problem_file_test_only_length.yaml";
  std::ofstream(path) << only_length;
  const Problem held = load_problem(path, {"drive.blade_height=18mm"});
  std::remove(path.c_str());
  EXPECT_NEAR(held.vehicle.drive.pitch_angle, std::atan(0.0366 / (2 * std::numbers::pi * 0.033)), 1e-15);
  EXPECT_NEAR(held.vehicle.drive.pitch_length, 2 * std::numbers::pi * 0.042 * std::tan(held.vehicle.drive.pitch_angle), 1e-15);
}

// A substrate file's distributions block: the manifest syntax, sd in the key's unit, unknown keys named.
TEST(SubstrateFile, ReadsItsDistributionsBlock) {
  const std::string path = std::string(::testing::TempDir()) + "/screwprop_dist_substrate.yaml";
  const std::string base = "name: s\ncohesion: 2 kPa\nfriction_angle: 25 deg\ndensity: 1500 kg/m^3\n";
  std::ofstream(path) << base << "distributions:\n  cohesion: {dist: normal, sd: 0.2 kPa}\n  friction_angle: {sd: 1 deg}\n";
  const SubstrateFile f = load_substrate_file(path);
  ASSERT_EQ(f.distributions.size(), 2u);
  EXPECT_DOUBLE_EQ(f.distributions.at("cohesion").sd, 200.0);
  EXPECT_NEAR(f.distributions.at("friction_angle").sd, std::numbers::pi / 180, 1e-15);
  EXPECT_EQ(load_substrate(path).cohesion, 2000.0);

  std::ofstream(path) << base << "distributions:\n  cohesoin: {sd: 0.2 kPa}\n";
  try {
    load_substrate_file(path);
    FAIL() << "an unknown distribution key loaded";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "distributions.cohesoin");
    EXPECT_EQ(e.line(), 6);
    EXPECT_NE(std::string(e.what()).find("did you mean 'distributions.cohesion'"), std::string::npos) << e.what();
  }
  std::ofstream(path) << base << "distributions:\n  density: {dist: normal}\n";
  EXPECT_THROW(load_substrate_file(path), ConfigError);  // neither cv nor sd
  std::ofstream(path) << base << "distributions:\n  friction_angle: {sd: 90 deg}\n";
  EXPECT_THROW(load_substrate_file(path), ConfigError);  // no draw would stay in the model's domain
  std::remove(path.c_str());
}

// --set KEY=Fx scales the file's value; NAME.KEY changes one substrate, substrate.KEY all of them.
TEST(ProblemFile, FactorsScaleTheFilesValue) {
  const Problem base = load_problem(kPaper);
  const Problem scaled = load_problem(kPaper, {"drive.blade_height=1.5x", "drive.pitch_angle=0.5x", "contact.mu_drive=2x"});
  EXPECT_DOUBLE_EQ(scaled.vehicle.drive.blade_height, 1.5 * base.vehicle.drive.blade_height);
  EXPECT_DOUBLE_EQ(scaled.vehicle.drive.pitch_angle, 0.5 * base.vehicle.drive.pitch_angle);
  EXPECT_DOUBLE_EQ(scaled.vehicle.contact.mu_drive, 2 * base.vehicle.contact.mu_drive);
  // The same as the value in units.
  const Problem typed = load_problem(kPaper, {"drive.blade_height=13.5 mm", "drive.pitch_angle=5 deg", "contact.mu_drive=0.7"});
  EXPECT_DOUBLE_EQ(scaled.vehicle.drive.blade_height, typed.vehicle.drive.blade_height);
  EXPECT_DOUBLE_EQ(scaled.vehicle.drive.pitch_length, typed.vehicle.drive.pitch_length);
}

TEST(ProblemFile, PerSubstrateKeysChangeThatSubstrateOnly) {
  const Problem base = load_problem(kPaper);
  const Problem p = load_problem(kPaper, {"snow.cohesion=0.7x", "substrate.density=1.1x", "dry_sand.friction_angle=30 deg"});
  ASSERT_EQ(p.substrates.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const bool snow = p.substrates[i].name == "snow", sand = p.substrates[i].name == "dry_sand";
    EXPECT_DOUBLE_EQ(p.substrates[i].cohesion, (snow ? 0.7 : 1.0) * base.substrates[i].cohesion) << p.substrates[i].name;
    EXPECT_DOUBLE_EQ(p.substrates[i].density, 1.1 * base.substrates[i].density);
    EXPECT_DOUBLE_EQ(p.substrates[i].friction_angle,
                     sand ? 30 * std::numbers::pi / 180 : base.substrates[i].friction_angle);
  }
  // NAME.KEY after substrate.KEY wins for that substrate, whatever the order on the command line.
  const Problem q = load_problem(kPaper, {"snow.cohesion=100 Pa", "substrate.cohesion=2x"});
  for (const auto& s : q.substrates)
    if (s.name == "snow") EXPECT_DOUBLE_EQ(s.cohesion, 100);
}

TEST(ProblemFile, PerSubstrateAndFactorErrorsNameTheFileAndKey) {
  auto error = [](const std::vector<std::string>& sets) -> std::pair<std::string, std::string> {
    try {
      load_problem(kPaper, sets);
    } catch (const ConfigError& e) {
      return {e.key(), e.what()};
    }
    return {"(no error)", ""};
  };
  auto [k1, m1] = error({"snw.cohesion=0.7x"});
  EXPECT_EQ(k1, "snw.cohesion");
  EXPECT_NE(m1.find("did you mean 'snow.cohesion'"), std::string::npos) << m1;
  auto [k2, m2] = error({"snow.cohesio=3 Pa"});
  EXPECT_EQ(k2, "snow.cohesio");
  EXPECT_NE(m2.find("substrates/snow.yaml"), std::string::npos) << m2;
  auto [k3, m3] = error({"snow.friction_angle=9x"});  // 9 x the file's angle leaves (0, 90) deg
  EXPECT_NE(m3.find("substrates/snow.yaml"), std::string::npos) << m3;
  auto [k4, m4] = error({"rover.drawbar_pull=1.1x"});  // the file does not set it (its default is 0)
  EXPECT_EQ(k4, "rover.drawbar_pull");
  EXPECT_NE(m4.find("does not set rover.drawbar_pull"), std::string::npos) << m4;
  EXPECT_EQ(error({"model.load_sharing=2x"}).first, "model.load_sharing");
}
