// `screwprop keys` lists every key the readers accept; `screwprop tradeoff` end to end.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "screwprop/config/optimize_section.hpp"
#include "screwprop/model/keys.hpp"
#include "screwprop/model/options.hpp"

using namespace screwprop;
using namespace screwprop::cli_test;

namespace {
std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
}  // namespace

TEST(Keys, ListsEveryKeyOfEverySectionWithItsDefault) {
  const auto r = run("keys");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const auto& k : problem_keys()) EXPECT_NE(r.out.find(std::string(k.key)), std::string::npos) << k.key;
  for (const auto& k : substrate_keys()) EXPECT_NE(r.out.find(std::string(k.key)), std::string::npos) << k.key;
  for (const auto& k : optimize_section_keys()) {
    EXPECT_NE(r.out.find(k.key), std::string::npos) << k.key;
    EXPECT_FALSE(k.default_value.empty()) << k.key;
  }
  for_each_option_enum([&]<class E>(E) { EXPECT_NE(r.out.find(std::string(EnumTable<E>::key)), std::string::npos); });
  EXPECT_NE(r.out.find("drive.mass_model"), std::string::npos);
  // The optimize: reader accepts exactly the listed keys: a listed key is not "unknown", an unlisted one is.
  const std::string bad = problem_with(replace(read_text(kSource + "/problems/maarco_design.yaml"), "  safety_factor: 1.2",
                                               "  safety_factr: 1.2"));
  const auto b = run("optimize " + bad);
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.err.find("optimize.safety_factr"), std::string::npos) << b.err;
  EXPECT_NE(b.err.find("safety_factor"), std::string::npos) << b.err;  // the did-you-mean
  fs::remove(bad);
}

TEST(TradeoffCli, WritesTheFrontAsCsvAndJson) {
  const fs::path dir = fs::temp_directory_path() / ("screwprop_tradeoff_" + std::to_string(::getpid()));
  const auto r = run("tradeoff " + kSource + "/problems/maarco_design.yaml --substrate snow "
                     "--vary optimize.motor_torque_max=2:6:5 --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream csv(dir / "tradeoff.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("front,optimize.motor_torque_max_nm,status,max_payload_kg,", 0), 0u) << header;
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 5);
  const auto j = nlohmann::json::parse(std::ifstream(dir / "tradeoff.json"));
  EXPECT_EQ(j["command"], "tradeoff");
  EXPECT_EQ(j["fronts"][0]["points"].size(), 5u);
  // The set-up beside the front, as optimize gives it: the variables' bounds (SI) and the safety factor.
  ASSERT_EQ(j["variables"].size(), 3u) << j["variables"].dump();
  EXPECT_EQ(j["variables"][0]["key"], "drive.ballast_diameter");
  EXPECT_DOUBLE_EQ(j["variables"][0]["upper"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(j["safety_factor"].get<double>(), 1.2);
  EXPECT_EQ(j["fronts"][0]["points"][0]["binding"].get<std::string>().find("motor_torque_max"), 0u);
  const auto e = run("tradeoff " + kSource + "/problems/maarco_design.yaml --vary optimize.motor_torqe_max=2:6:5");
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("optimize.motor_torqe_max"), std::string::npos) << e.err;
  fs::remove_all(dir);
}

TEST(TradeoffCli, ParetoFrontWritesItsCsvAndJsonAndRefusesBadOptions) {
  const fs::path dir = fs::temp_directory_path() / ("screwprop_pareto_" + std::to_string(::getpid()));
  const std::string problem = kSource + "/problems/maarco_design.yaml";
  const auto r = run("tradeoff " + problem + " --substrate snow --objectives payload,drive_mass --points 4 --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream csv(dir / "pareto.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("front,epsilon_kg,status,max_payload_kg,drive_mass_kg,dominated,binding,epsilon_binds,", 0), 0u) << header;
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 4);
  const auto j = nlohmann::json::parse(std::ifstream(dir / "pareto.json"));
  EXPECT_EQ(j["objective"]["name"], "drive_mass");
  EXPECT_EQ(j["variables"].size(), 3u) << j.dump();
  ASSERT_EQ(j["fronts"][0]["points"].size(), 4u);
  // The ends: the payload optimum (epsilon does not bind), and 1e-4 of the range above the lightest drive.
  const auto& pts = j["fronts"][0]["points"];
  EXPECT_NEAR(pts[3]["max_payload_kg"].get<double>(), j["fronts"][0]["payload_optimum"]["max_payload_kg"].get<double>(), 1e-6 * 18);
  EXPECT_EQ(pts[3]["binding"].get<std::string>().find("drive_mass_max"), std::string::npos);
  EXPECT_NE(pts[1]["binding"].get<std::string>().find("drive_mass_max"), std::string::npos);
  // The same point from `optimize` with the bound as a --set: the epsilon row is an ordinary limit.
  const double eps = pts[1]["epsilon"].get<double>();
  const auto o = run("optimize " + problem + " --substrate snow --json --set optimize.drive_mass_max=" + fmt::format("{:.17g}", eps));
  ASSERT_EQ(o.code, 0) << o.err;
  const auto oj = nlohmann::json::parse(o.out);
  EXPECT_NEAR(oj["results"][0]["max_payload_kg"].get<double>(), pts[1]["max_payload_kg"].get<double>(), 1e-6 * 18);
  for (const auto& [args, key] : std::vector<std::pair<std::string, std::string>>{
           {"--objectives payload,mass", "--objectives"},
           {"--objectives payload,drive_mass --eps 2:1:3", "--eps"},
           {"--objectives payload,drive_mass --eps '1 kg:2 m:3'", "--eps"},
           {"--vary optimize.motor_torque_max=2:6:5 --objectives payload,drive_mass", "--objectives"},
           {"--substrate snow", "--vary"}}) {
    const auto e = run("tradeoff " + problem + " " + args);
    EXPECT_EQ(e.code, 2) << args << ": " << e.err;
    EXPECT_NE(e.err.find(key), std::string::npos) << args << ": " << e.err;
  }
  fs::remove_all(dir);
}

TEST(SweepCli, OneAxisSweepIsALine) {
  const fs::path dir = fs::temp_directory_path() / ("screwprop_sweep1d_" + std::to_string(::getpid()));
  const auto r = run("sweep " + kSource + "/problems/paper_maarco.yaml --substrate snow --x drive.blade_height=0.5x:3x:6 --out " +
                     dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream csv(dir / "snow.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header, "drive.blade_height_m,x_factor,max_payload_kg,status,utilization_at_max,message");
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 6);
  // Each row equals the 2-D sweep's row at the file's value of the other key (y = 1x).
  const auto two = run("sweep " + kSource + "/problems/paper_maarco.yaml --substrate snow --x drive.blade_height=0.5x:3x:6 "
                       "--y drive.ballast_diameter=1x:1x:1 --out " + (dir / "two").string());
  ASSERT_EQ(two.code, 0) << two.err;
  std::ifstream a(dir / "snow.csv"), b(dir / "two" / "snow.csv");
  std::string la, lb;
  std::getline(a, la), std::getline(b, lb);
  while (std::getline(a, la) && std::getline(b, lb)) {
    const auto pa = la.find(','), pb1 = lb.find(','), pb2 = lb.find(',', pb1 + 1);
    EXPECT_EQ(la.substr(0, pa), lb.substr(0, pb1));  // x
    // the rest after x_factor,y_factor
    const std::string ra = la.substr(la.find(',', pa + 1) + 1);
    const auto fx = lb.find(',', pb2 + 1), fy = lb.find(',', fx + 1);
    EXPECT_EQ(ra, lb.substr(fy + 1)) << la << " | " << lb;
  }
  const auto j = nlohmann::json::parse(std::ifstream(dir / "sweep.json"));
  EXPECT_TRUE(j["y"].is_null());
  fs::remove_all(dir);
}
