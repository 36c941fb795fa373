// `screwprop keys` lists every key the readers accept; `screwprop tradeoff` end to end.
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
  EXPECT_EQ(j["fronts"][0]["points"][0]["binding"].get<std::string>().find("motor_torque_max"), 0u);
  const auto e = run("tradeoff " + kSource + "/problems/maarco_design.yaml --vary optimize.motor_torqe_max=2:6:5");
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("optimize.motor_torqe_max"), std::string::npos) << e.err;
  fs::remove_all(dir);
}
