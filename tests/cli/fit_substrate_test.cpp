// `screwprop fit-substrate` and `screwprop substrates` as a user runs them: two CSV files -> a substrate file
// that loads and runs; ill-posed data exit 2 naming the file, the column and the row.
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <numbers>
#include <random>

#include "cli_support.hpp"

namespace screwprop::cli_test {
namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("screwprop_fit_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter()++));
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  static int& counter() {
    static int c = 0;
    return c;
  }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name) << text;
    return (path / name).string();
  }
};

// Synthetic bevameter data of known parameters (n 0.9, k_c 30 kN/m^1.9, k_phi 1000 kN/m^2.9; c 2 kPa, phi 25 deg, K 10 mm).
std::string sinkage_csv(double noise_kpa = 0.5) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0, noise_kpa);
  std::string s = "test,plate_width [mm],sinkage [mm],pressure [kPa]\n";
  int t = 0;
  for (double b : {50.0, 100.0, 200.0}) {
    ++t;
    for (int i = 1; i <= 10; ++i) {
      const double z = 5.0 * i;
      const double p = (30e3 / (b / 1000) + 1.0e6) * std::pow(z / 1000, 0.9) / 1000;
      s += fmt::format("plate{},{},{},{:.4f}\n", t, b, z, p + g(rng));
    }
  }
  return s;
}

std::string shear_csv(double noise_kpa = 0.2) {
  std::mt19937_64 rng(12);
  std::normal_distribution<double> g(0, noise_kpa);
  std::string s = "normal_pressure [kPa],displacement [mm],shear_stress [kPa]\n";
  for (double sigma : {10.0, 20.0, 40.0, 60.0}) {
    const double tmax = 2.0 + sigma * std::tan(25 * std::numbers::pi / 180);
    for (int i = 0; i <= 25; ++i) {
      const double j = 4.0 * i;
      s += fmt::format("{},{},{:.4f}\n", sigma, j, tmax * (1 - std::exp(-j / 10.0)) + g(rng));
    }
  }
  return s;
}

void expect_bad(const CmdResult& r, const std::string& file, const std::string& column, int row) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(row > 0 ? fmt::format("{}:{}", file, row) : file), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(column), std::string::npos) << r.err;
}

TEST(FitSubstrate, RecoversTheParametersAndWritesAFileThatRuns) {
  TempDir d;
  const auto sk = d.write("sinkage.csv", sinkage_csv()), sh = d.write("shear.csv", shear_csv());
  const std::string out = (d.path / "substrates" / "measured.yaml").string();
  fs::create_directories(d.path / "substrates");
  auto r = run(fmt::format("fit-substrate --sinkage {} --shear {} --name measured --density 1500 --out {} --json", sk, sh, out));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["sinkage"]["bekker_n"]["value"].get<double>(), 0.9, 0.02);
  EXPECT_NEAR(j["sinkage"]["bekker_k_phi"]["value"].get<double>(), 1.0e6, 0.1e6);
  EXPECT_NEAR(j["shear"]["friction_angle_rad"]["value"].get<double>() * 180 / std::numbers::pi, 25, 1.0);
  EXPECT_NEAR(j["shear"]["shear_deformation_modulus_m"]["value"].get<double>(), 0.010, 0.001);
  // The written file is a substrate file: check loads it, and a problem runs on it.
  std::string problem = paper_text();
  const auto at = problem.find("substrates:");
  ASSERT_NE(at, std::string::npos);
  problem = problem.substr(0, at) + "substrates: [measured]\n" + problem.substr(problem.find('\n', problem.find(']', at)) + 1);
  const auto pf = d.write("problem.yaml", problem);
  auto c = run(fmt::format("check {}", pf));
  EXPECT_EQ(c.code, 0) << c.err << c.out;
  auto p = run(fmt::format("payload {} --set model.sinkage=bekker --set model.traction=janosi --json", pf));
  EXPECT_EQ(p.code, 0) << p.err << p.out;
  // The uncertainty study draws from the file's own distributions when the manifest gives none.
  d.write("m.batch.yaml", "studies:\n  - name: rel\n    kind: uncertainty\n    problems: [problem.yaml]\n"
                          "    uncertainty: {samples: 200, seed: 3, reliability: 0.95, distributions: {}}\n");
  auto b = run("batch m.batch.yaml --out out --quiet", "cd " + d.path.string() + " && ");
  ASSERT_EQ(b.code, 0) << b.err;
  std::ifstream rf(d.path / "out" / "results.csv");
  std::stringstream rs;
  rs << rf.rdbuf();
  const std::string results = rs.str();
  // results.csv: a column per output (docs/batch.md#resultscsv); this row has no quoted cell.
  std::istringstream lines(results);
  std::string header, row;
  std::getline(lines, header);
  std::getline(lines, row);
  std::map<std::string, std::string> cell;
  {
    std::istringstream h(header), r(row);
    for (std::string name, value; std::getline(h, name, ',');) {
      std::getline(r, value, ',');
      cell[name] = value;
    }
  }
  ASSERT_TRUE(cell.count("nominal_payload_kg") && cell.count("reliable_payload_kg")) << results;
  EXPECT_LT(std::stod(cell["reliable_payload_kg"]), std::stod(cell["nominal_payload_kg"]) * 0.99) << results;  // the scatter lowers the reliable payload
  auto l = run(fmt::format("substrates {} --json", (d.path / "substrates").string()));
  ASSERT_EQ(l.code, 0) << l.err;
  const auto lj = nlohmann::json::parse(l.out);
  ASSERT_EQ(lj["substrates"].size(), 1u);
  EXPECT_TRUE(lj["substrates"][0]["distributions"].contains("cohesion"));
  EXPECT_TRUE(lj["substrates"][0]["distributions"].contains("friction_angle"));
}

TEST(FitSubstrate, IllPosedInputsNameTheFileColumnAndRow) {
  TempDir d;
  const auto sh = d.write("shear.csv", shear_csv());
  // A unit-less column.
  auto f = d.write("a.csv", "test,plate_width,sinkage [mm],pressure [kPa]\nt1,50,5,10\nt2,100,5,9\n");
  expect_bad(run(fmt::format("fit-substrate --sinkage {} --name x", f)), f, "plate_width", 1);
  // A negative pressure (row 3).
  f = d.write("b.csv", "test,plate_width [mm],sinkage [mm],pressure [kPa]\nt1,50,5,10\nt1,50,10,-3\nt2,100,5,9\nt2,100,10,15\n");
  expect_bad(run(fmt::format("fit-substrate --sinkage {} --name x", f)), f, "pressure [kPa]", 3);
  // Sinkage that falls within a test (row 4).
  f = d.write("c.csv", "test,plate_width [mm],sinkage [mm],pressure [kPa]\nt1,50,5,10\nt1,50,10,20\nt1,50,8,25\nt2,100,5,9\n");
  expect_bad(run(fmt::format("fit-substrate --sinkage {} --name x", f)), f, "sinkage [mm]", 4);
  // One plate size.
  f = d.write("d.csv", "test,plate_width [mm],sinkage [mm],pressure [kPa]\nt1,50,5,10\nt1,50,10,20\nt2,50,5,9\nt2,50,10,19\n");
  auto r = run(fmt::format("fit-substrate --sinkage {} --name x", f));
  expect_bad(r, f, "plate_width [mm]", 2);
  EXPECT_NE(r.err.find("two"), std::string::npos) << r.err;
  // Not a number (row 3, column pressure).
  f = d.write("e.csv", "test,plate_width [mm],sinkage [mm],pressure [kPa]\nt1,50,5,10\nt1,50,10,abc\nt2,100,5,9\n");
  expect_bad(run(fmt::format("fit-substrate --sinkage {} --name x", f)), f, "pressure [kPa]", 3);
  // One normal pressure.
  f = d.write("f.csv", "normal_pressure [kPa],displacement [mm],shear_stress [kPa]\n10,0,0\n10,5,3\n10,10,5\n");
  r = run(fmt::format("fit-substrate --shear {} --name x", f));
  expect_bad(r, f, "normal_pressure [kPa]", 2);
  EXPECT_NE(r.err.find("two normal pressures"), std::string::npos) << r.err;
  // A unit of the wrong dimension.
  f = d.write("g.csv", "normal_pressure [mm],displacement [mm],shear_stress [kPa]\n10,0,0\n20,5,3\n");
  expect_bad(run(fmt::format("fit-substrate --shear {} --name x", f)), f, "normal_pressure [mm]", 1);
  // An unknown column, with a did-you-mean.
  f = d.write("h.csv", "normal_presure [kPa],displacement [mm],shear_stress [kPa]\n10,0,0\n20,5,3\n");
  r = run(fmt::format("fit-substrate --shear {} --name x", f));
  expect_bad(r, f, "normal_presure", 1);
  EXPECT_NE(r.err.find("normal_pressure"), std::string::npos) << r.err;
  // --out without --density.
  r = run(fmt::format("fit-substrate --shear {} --name x --out {}", sh, (d.path / "x.yaml").string()));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--density"), std::string::npos) << r.err;
}

TEST(FitSubstrate, TheLibraryListsEverySubstrate) {
  auto r = run("substrates " + kSource + "/problems/substrates --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GE(j["substrates"].size(), 4u);
  for (const auto& s : j["substrates"]) EXPECT_FALSE(s["source"].get<std::string>().empty()) << s["name"];
  r = run("substrates " + kSource + "/problems/substrates");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("dry_sand"), std::string::npos);
}

}  // namespace
}  // namespace screwprop::cli_test
