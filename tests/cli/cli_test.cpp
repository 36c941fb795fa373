// Runs the screwprop program as a user would: exit codes, error messages, JSON round trips.
#include <algorithm>
#include <iterator>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "cli_support.hpp"

using namespace screwprop::cli_test;

TEST(Cli, CheckJsonHasEveryField) {
  const CmdResult r = run("check " + kPaper + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["results"].size(), 4u);
  for (const char* key :
       {"substrate", "pitch_length_m", "pitch_angle_deg", "effective_radius_m", "elements_per_drive", "area_blade_m2",
        "area_ballast_m2", "area_wall_m2", "element_mass_kg", "normal_force_n", "friction_ballast_n",
        "friction_blade_n", "motor_torque_nm", "cost_of_transport", "stress_tensor_pa", "principal_stresses_pa",
        "tau_max_pa", "sigma_at_max_shear_pa", "strength_pa", "utilization", "fails"})
    EXPECT_TRUE(j["results"][0].contains(key)) << key;
  EXPECT_NEAR(j["results"][0]["pitch_angle_deg"].get<double>(), 10.0, 1e-12);
}

TEST(Cli, PayloadRoundTripsThroughCheck) {
  const CmdResult r = run("payload " + kPaper + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const auto& res : j["results"]) {
    ASSERT_EQ(res["status"], "ok");
    const double m = res["max_payload_kg"];
    char set[128];
    std::snprintf(set, sizeof set, "--set rover.payload=%.17g", m);
    const CmdResult c = run("check " + kPaper + " --json --substrate " + res["substrate"].get<std::string>() + " " + set);
    ASSERT_EQ(c.code, 0) << c.err;
    const auto cj = nlohmann::json::parse(c.out);
    EXPECT_NEAR(cj["results"][0]["utilization"].get<double>(), 1.0, 1e-9);
    EXPECT_FALSE(cj["results"][0]["fails"].get<bool>());
  }
}

TEST(Cli, HumanTablesPrint) {
  const CmdResult c = run("check " + kPaper + " --substrate snow");
  EXPECT_EQ(c.code, 0);
  EXPECT_NE(c.out.find("utilisation U"), std::string::npos);
  const CmdResult p = run("payload " + kPaper);
  EXPECT_EQ(p.code, 0);
  EXPECT_NE(p.out.find("sandy_loam"), std::string::npos);
}

TEST(Cli, SweepWritesOneCsvPerSubstrate) {
  const fs::path out = fs::temp_directory_path() / ("screwprop_sweep_" + std::to_string(::getpid()));
  const CmdResult r = run("sweep " + kPaper + " --x drive.ballast_diameter=0.5x:3x:6 --y 'drive.blade_height=4.5 mm:27 mm:6' --out " +
                    out.string() + " --substrate dry_sand --substrate snow");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream f(out / "dry_sand.csv");
  std::string line;
  int rows = 0;
  std::getline(f, line);
  EXPECT_EQ(line.rfind("drive.ballast_diameter_m,drive.blade_height_m,", 0), 0u) << line;
  while (std::getline(f, line)) ++rows;
  EXPECT_EQ(rows, 36);
  EXPECT_TRUE(fs::exists(out / "snow.csv"));
  EXPECT_TRUE(fs::exists(out / "sweep.json"));
  fs::remove_all(out);
}

// The streamed CSV: the same bytes with one or two threads, and nothing but the results left in the folder
// (the temporary file is renamed into place).
TEST(Cli, SweepStreamsTheSameCsvWithThreads) {
  const fs::path out = fs::temp_directory_path() / ("screwprop_sweep_j_" + std::to_string(::getpid()));
  auto csv_with = [&](const std::string& threads) {
    const fs::path dir = out / threads;
    const CmdResult r = run("sweep " + kPaper + " --x drive.ballast_diameter=0.5x:3x:120 --y drive.blade_height=0.5x:3x:80 " +
                            "--substrate snow -j " + threads + " --out " + dir.string());
    EXPECT_EQ(r.code, 0) << r.err;
    std::size_t files = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
      ++files;
      EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
    }
    EXPECT_EQ(files, 2u);  // snow.csv and sweep.json
    std::ifstream f(dir / "snow.csv");
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  const std::string one = csv_with("1"), two = csv_with("2");
  EXPECT_EQ(std::count(one.begin(), one.end(), '\n'), 1 + 120 * 80);
  EXPECT_EQ(one, two);
  fs::remove_all(out);
}

TEST(Cli, BadCommandLineExitsTwo) {
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("frobnicate " + kPaper).code, 2);
  EXPECT_EQ(run("check").code, 2);
  const CmdResult nofile = run("check no/such/file.yaml");
  EXPECT_EQ(nofile.code, 2);
  EXPECT_NE(nofile.err.find("no/such/file.yaml"), std::string::npos);
  const CmdResult sub = run("payload " + kPaper + " --substrate dry_snad");
  EXPECT_EQ(sub.code, 2);
  EXPECT_NE(sub.err.find("did you mean 'dry_sand'"), std::string::npos) << sub.err;
  const CmdResult set = run("check " + kPaper + " --set drive.blade_height=-1mm");
  EXPECT_EQ(set.code, 2);
  EXPECT_NE(set.err.find("drive.blade_height"), std::string::npos);
  const CmdResult axis = run("sweep " + kPaper + " --x drive.ballast_diameter=1:2 --y drive.blade_height=0.5x:1x:2 --out x");
  EXPECT_EQ(axis.code, 2);
  EXPECT_NE(axis.err.find("drive.ballast_diameter"), std::string::npos);
}

TEST_F(CliFile, UnknownKeyInFileNamesFileKeyAndLine) {
  const std::string path = file(replace(paper_text(), "  blade_height: 9 mm ", "  blade_hieght: 9 mm "));
  const CmdResult r = run("check " + path);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("drive.blade_hieght"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("did you mean 'drive.blade_height'"), std::string::npos) << r.err;
  EXPECT_TRUE(std::regex_search(r.err, std::regex(":1[0-9]: "))) << r.err;  // the line of the drive section
}

TEST_F(CliFile, EveryBadValueExitsTwoNamingTheKey) {
  const std::string text = paper_text();
  const std::vector<std::pair<std::string, std::pair<std::string, std::string>>> cases{
      {"drive.mass", {"mass: 2.25 kg", "mass: -2.25 kg"}},
      {"drive.length", {"length: 0.319 m", "length: 0.319 kg"}},
      {"drive.pitch_angle", {"pitch_angle: 10 deg", "pitch_angle: 10"}},
      {"drive.ballast_diameter", {"ballast_diameter: 48 mm", "ballast_diameter: .nan"}},
      {"drive.sinkage", {"sinkage: 16.5 mm", "sinkage: 80 mm"}},
      {"contact.mu_drive", {"mu_drive: 0.35", "mu_drive: 5.8"}},
      {"drive.ballast_diameter", {"  ballast_diameter: 48 mm   # D, baseline\n", ""}},  // missing key
      {"substrates", {"snow]", "quicksand]"}},
      {"drive.pitch_length", {"pitch_length: 36.6 mm", "pitch_length: 40 mm"}},  // disagrees with the angle
      {"model.load_sharing", {"load_sharing: distributed", "load_sharing: shared"}},
  };
  for (const auto& [key, edit] : cases) {
    const std::string path = file(replace(text, edit.first, edit.second));
    const CmdResult r = run("check " + path);
    EXPECT_EQ(r.code, 2) << key;
    EXPECT_NE(r.err.find(key), std::string::npos) << key << ": " << r.err;
    EXPECT_NE(r.err.find(path), std::string::npos) << key << ": " << r.err;
  }
}

TEST_F(CliFile, BadSubstrateFileValuesExitTwo) {
  const CmdResult r = run("check " + kPaper + " --set substrate.friction_angle=95deg");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("friction_angle"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("dry_sand.yaml"), std::string::npos) << r.err;
  const CmdResult d = run("check " + kPaper + " --set substrate.density=-3");
  EXPECT_EQ(d.code, 2);
  EXPECT_NE(d.err.find("density"), std::string::npos) << d.err;
}

TEST_F(CliFile, InvalidYamlExitsTwo) {
  const std::string path = file("rover: [unclosed\n");
  const CmdResult r = run("check " + path);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("not valid YAML"), std::string::npos) << r.err;
}

TEST(Cli, OptimizeJsonAndExitCodes) {
  const CmdResult r = run("optimize " + kPaper + " --substrate snow --solver slsqp --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& res = j["results"][0];
  for (const char* key : {"status", "solver", "iterations", "evaluations", "seconds", "max_payload_kg", "design",
                          "normal_force_n", "motor_torque_nm", "utilization", "active_constraints", "sensitivities"})
    EXPECT_TRUE(res.contains(key)) << key;
  EXPECT_EQ(res["status"], "converged");
  EXPECT_TRUE(res["design"].contains("ballast_diameter_m"));
  EXPECT_TRUE(res["design"].contains("pitch_angle_deg"));
  // Each active entry says what it is: the balances eq 50-51 are equalities, a variable at a bound a bound.
  std::map<std::string, int> kinds;
  for (const auto& a : res["active_constraints"]) {
    const std::string name = a["name"], kind = a["kind"];
    ++kinds[kind];
    const bool balance = name.rfind("eq50_", 0) == 0 || name.rfind("eq51_", 0) == 0;
    const bool bound = name.size() > 6 && name.compare(name.size() - 6, 6, "bound)") == 0;
    EXPECT_EQ(kind, balance ? "equality" : bound ? "bound" : "inequality") << name;
  }
  EXPECT_EQ(kinds["equality"], 2) << res["active_constraints"].dump();
  EXPECT_GE(kinds["inequality"], 1) << res["active_constraints"].dump();
  // One variable's bounds from the command line: the optimiser takes them (and says so in `variables`).
  const CmdResult narrow = run("optimize " + kSource + "/problems/maarco_design.yaml --substrate snow --json"
                               " --set 'optimize.variables.drive.ballast_diameter=[40 mm, 150 mm]'");
  ASSERT_EQ(narrow.code, 0) << narrow.err;
  const auto n = nlohmann::json::parse(narrow.out);
  ASSERT_EQ(n["variables"][0]["key"], "drive.ballast_diameter");
  EXPECT_DOUBLE_EQ(n["variables"][0]["upper"].get<double>(), 0.15);
  EXPECT_LE(n["results"][0]["design"]["ballast_diameter_m"].get<double>(), 0.15 * (1 + 1e-12));
  const auto& act = n["results"][0]["active_constraints"];
  EXPECT_TRUE(std::any_of(act.begin(), act.end(), [](const auto& a) { return a["name"] == "drive.ballast_diameter (upper bound)"; }))
      << act.dump();
  const CmdResult typo = run("optimize " + kSource + "/problems/maarco_design.yaml --set 'optimize.variables.drive.ballast_diamter=[4 cm, 9 cm]'");
  EXPECT_EQ(typo.code, 2);
  EXPECT_NE(typo.err.find("did you mean 'drive.ballast_diameter'"), std::string::npos) << typo.err;
  // =null drops a variable: the pitch variable swapped for fixed-length pitch.
  const CmdResult swap = run("optimize " + kSource + "/problems/maarco_design.yaml --substrate snow --json --set model.pitch_mode=fixed_length"
                             " --set optimize.variables.drive.pitch_angle=null --set 'optimize.variables.drive.pitch_length=[50 mm, 150 mm]'");
  ASSERT_EQ(swap.code, 0) << swap.err;
  const auto sw = nlohmann::json::parse(swap.out);
  std::vector<std::string> keys;
  for (const auto& v : sw["variables"]) keys.push_back(v["key"]);
  EXPECT_EQ(keys, (std::vector<std::string>{"drive.ballast_diameter", "drive.blade_height", "drive.pitch_length"}));
  EXPECT_EQ(sw["results"][0]["status"], "converged");
  // Unknown solver: exit 2 naming the flag and the choices.
  const CmdResult bad = run("optimize " + kPaper + " --solver simplex");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--solver"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("ipopt"), std::string::npos) << bad.err;
  // Infeasible: a payload floor no design reaches: exit 3.
  const CmdResult inf = run("optimize " + kPaper + " --substrate snow --solver slsqp --set 'optimize.payload=[400 kg, 500 kg]'");
  EXPECT_EQ(inf.code, 3) << inf.out << inf.err;
  // No optimize section: exit 2.
  const CmdResult none = run("optimize " + kSource + "/problems/maarco_reliability.yaml");
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("optimize"), std::string::npos);
}

TEST(Cli, ReplayWritesCsvAndVerification) {
  const fs::path out = fs::temp_directory_path() / ("screwprop_replay_" + std::to_string(::getpid()));
  const CmdResult r = run("replay " + kSource + "/problems/replays/verify_snow_optimum.yaml --set duration=12s --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("PASSED"), std::string::npos);
  std::ifstream csv(out / "verify_snow_optimum.csv");
  std::string header;
  std::getline(csv, header);
  for (const char* col : {"t_s", "x_m", "N_L_n", "U_R", "tau_L_nm", "slip_L", "regime_R"})
    EXPECT_NE(header.find(col), std::string::npos) << col;
  const auto j = nlohmann::json::parse(std::ifstream(out / "verify_snow_optimum.json"));
  EXPECT_TRUE(j["verification"]["passed"].get<bool>());
  EXPECT_LT(j["verification"]["steady"]["normal_force_rel_error"].get<double>(), 1e-6);
  const CmdResult bad = run("replay " + kSource + "/problems/replays/verify_snow_optimum.yaml --set motors.both.mode=warp");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("motors.both.mode"), std::string::npos) << bad.err;
  fs::remove_all(out);
}

// --- One error path for every reader (issue 10): bad input is exit 2 with the file, the key and the line. ---

namespace {
// Exit 2, and the message names each of `parts`.
void expect_bad_input(const CmdResult& r, const std::vector<std::string>& parts, const std::string& what) {
  EXPECT_EQ(r.code, 2) << what << ": " << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << what << ": " << r.err;
  for (const auto& p : parts) EXPECT_NE(r.err.find(p), std::string::npos) << what << ": '" << p << "' not in " << r.err;
}
}  // namespace

TEST_F(CliFile, WrongYamlTypesExitTwoNamingFileKeyAndLine) {
  const std::string text = paper_text();
  const std::vector<std::tuple<std::string, std::string, std::string>> cases{
      {"name: paper_maarco", "name: {a: 1}", "name"},
      {"description: \"MAARCO", "description: [1, 2]  #\"MAARCO", "description"},
      {"substrates: [dry_sand, sandy_loam, clayey_soil, snow]", "substrates: [{a: 1}]", "substrates"},
      {"  pitch_mode: fixed_angle", "  pitch_mode: [fixed_angle]", "model.pitch_mode"},
      {"model:\n", "model: 5\nmodelx:\n", "model"},
      {"  safety_factor: 1", "  safety_factor: 1\n  seed: -1", "optimize.seed"},
      {"  safety_factor: 1", "  safety_factor: 1\n  seed: 1e30", "optimize.seed"},
      {"  safety_factor: 1", "  safety_factor: 1\n  seed: 4294967296", "optimize.seed"},
      {"  safety_factor: 1", "  safety_factor: 1\n  starts: {a: 1}", "optimize.starts"},
      {"  safety_factor: 1", "  safety_factor: 1\n  solver: [ipopt]", "optimize.solver"},
      {"  safety_factor: 1", "  safety_factor: 1\n  hessian: exactly", "optimize.hessian"},
  };
  for (const auto& [from, to, key] : cases) {
    const std::string path = file(replace(text, from, to));
    const CmdResult r = run("optimize " + path + " --substrate snow --solver slsqp");
    expect_bad_input(r, {path + ":", key}, to);
    EXPECT_TRUE(std::regex_search(r.err, std::regex("\\.yaml:[0-9]+: "))) << to << ": " << r.err;
  }
}

TEST_F(CliFile, SetIntoAScalarSectionExitsTwo) {
  const std::string path = file(replace(paper_text(), "drive:\n", "drive: 5\ndrive_was:\n"));
  expect_bad_input(run("check " + path + " --set drive.blade_height=12mm"), {path, "drive"}, "file drive: 5");
  expect_bad_input(run("check " + kPaper + " --set drive=5"), {kPaper, "drive"}, "--set drive=5");
  const std::string replay = kSource + "/problems/replays/verify_snow_optimum.yaml";
  expect_bad_input(run("replay " + replay + " --set motors.both.speed.x=1"), {replay, "motors.both.speed.x"}, "replay");
}

TEST_F(CliFile, DuplicateKeysAndSeveralDocumentsAreRefused) {
  const std::string dup = file(replace(paper_text(), "  mu_drive: 0.35", "  mu_drive: 0.35\n  mu_drive: 0.4"));
  const CmdResult d = run("check " + dup);
  expect_bad_input(d, {dup + ":", "contact.mu_drive", "duplicate key"}, "duplicate");
  const std::string two = file(paper_text() + "---\nname: second\n");
  expect_bad_input(run("check " + two), {two, "more than one YAML document"}, "two documents");
}

TEST(Cli, NonFilesExitTwoSayingWhatTheyAre) {
  const fs::path dir = fs::temp_directory_path() / ("screwprop_nonfiles_" + std::to_string(::getpid()));
  fs::create_directories(dir / "problem.yaml");
  expect_bad_input(run("check " + (dir / "problem.yaml").string()), {"problem.yaml", "is a directory"}, "directory");
  const fs::path fifo = dir / "fifo.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expect_bad_input(run("check " + fifo.string()), {"fifo.yaml", "not a regular file"}, "FIFO");  // used to hang
  const fs::path loop = dir / "loop.yaml";
  fs::create_symlink(loop, loop);
  expect_bad_input(run("check " + loop.string()), {"loop.yaml", "symbolic links"}, "symlink loop");
  expect_bad_input(run("replay " + (dir / "problem.yaml").string()), {"is a directory"}, "replay directory");
  expect_bad_input(run("batch " + fifo.string() + " --out " + (dir / "out").string()), {"not a regular file"}, "batch FIFO");
  fs::remove_all(dir);
}

TEST(Cli, BadFlagValuesExitTwo) {
  EXPECT_EQ(run("optimize " + kPaper + " --substrate snow --solver slsqp --seed -5").code, 2);  // was ignored
  EXPECT_EQ(run("optimize " + kPaper + " --substrate snow --solver slsqp --out ''").code, 2);
  EXPECT_EQ(run("sweep " + kPaper + " --x drive.blade_height=1x:2x:2 --y drive.ballast_diameter=1x:2x:2 --out ''").code, 2);
  EXPECT_EQ(run("replay " + kSource + "/problems/replays/verify_snow_optimum.yaml --out ''").code, 2);
}

TEST(Cli, QuantitiesAreCheckedAfterTheirUnit) {
  // 1e308 GPa is infinite in Pa: every substrate reported `unbounded`.
  expect_bad_input(run("payload " + kPaper + " --set 'substrate.cohesion=1e308 GPa'"), {"cohesion", "finite"}, "cohesion");
  expect_bad_input(run("check " + kPaper + " --set 'drive.ballast_diameter=1 m^2147483647 m'"),
                   {"drive.ballast_diameter", "exponent"}, "exponent");
}

TEST(Cli, ReplayTakesPerSecondAndConfinesItsOutputName) {
  const std::string replay = kSource + "/problems/replays/verify_snow_optimum.yaml";
  const fs::path out = fs::temp_directory_path() / ("screwprop_confine_" + std::to_string(::getpid())) / "a" / "b";
  const CmdResult rate = run("replay " + replay + " --set 'baumgarte=20 1/s' --set duration=1s");
  EXPECT_NE(rate.code, 2) << rate.err;
  EXPECT_EQ(rate.err.find("baumgarte"), std::string::npos) << rate.err;
  for (const char* name : {"../../escaped", "a/b", "..", "."}) {
    const CmdResult r = run("replay " + replay + " --set name=" + name + " --set duration=1s --out " + out.string());
    expect_bad_input(r, {"name", "plain file name"}, name);
  }
  EXPECT_FALSE(fs::exists(out.parent_path().parent_path() / "escaped.csv"));
  fs::remove_all(out.parent_path().parent_path());
}

TEST_F(CliFile, ReplayDesignJsonOfTheWrongShapeExitsTwo) {
  const std::vector<std::string> shapes{
      "[1, 2]",
      "{\"results\": 5}",
      "{\"results\": [{\"substrate\": \"snow\", \"status\": \"converged\", \"design\": {\"ballast_diameter_m\": \"x\"}}]}",
      "{\"results\": [{\"substrate\": \"snow\", \"status\": \"converged\"}]}",
      "not json",
  };
  for (const auto& shape : shapes) {
    const std::string json = file("");
    std::ofstream(json) << shape;
    const std::string replay = file("problem: paper_maarco.yaml\nsubstrate: snow\ndesign: {from_optimize: " + json +
                                    "}\npayload: optimum\nmotors: {both: {mode: constant, torque: 1 N m}}\nduration: 1 s\n");
    expect_bad_input(run("replay " + replay), {replay + ":", "design.from_optimize"}, shape);
  }
}

TEST_F(CliFile, ManifestTypesExitTwoNamingStudyAndKey) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"all_terrain: maybe", "studies.a.all_terrain"},
      {"samples: {count: 2, seed: -1}", "studies.a.samples.seed"},
      {"samples: {count: 2, keys: {drive.blade_height: [5 mm, 8 zz]}}", "studies.a.samples.keys.drive.blade_height"},
      {"samples: {count: 2, keys: {drive.blade_height: 5 mm}}", "studies.a.samples.keys.drive.blade_height"},
      {"samples: {count: many}", "studies.a.samples.count"},
      {"parameters: {drive.blade_height: {range: [4 mm, 9 mm, {n: 3}]}}", "studies.a.parameters.drive.blade_height"},
      {"substrates: [{a: 1}]", "studies.a.substrates"},
  };
  for (const auto& [extra, key] : cases) {
    const std::string m = file("studies:\n  - {name: a, kind: payload, problems: [" + kPaper + "], " + extra + "}\n");
    const fs::path out = fs::temp_directory_path() / ("screwprop_manifest_types_" + std::to_string(::getpid()));
    expect_bad_input(run("batch " + m + " --quiet --out " + out.string()), {m + ":", key}, extra);
    fs::remove_all(out);
  }
}

// --- One pitch rule for every command (issue 10 item 8): a file's pitch key is given at the file's geometry;
// model.pitch_mode says which of phi and P holds when D or h change, in payload --set, sweep, batch and replay. ---

namespace {
double first_payload(const std::string& json_text) {
  const auto j = nlohmann::json::parse(json_text);
  return j["results"][0]["max_payload_kg"].get<double>();
}
double sweep_payload(const std::string& csv_path) {
  std::ifstream f(csv_path);
  std::string line;
  std::getline(f, line);
  std::getline(f, line);
  std::stringstream row(line);
  std::string field;
  for (int i = 0; i < 5; ++i) std::getline(row, field, ',');
  return std::stod(field);
}
}  // namespace

TEST_F(CliFile, OnePitchRuleForEveryCommand) {
  const std::string only_length = replace(paper_text(), "  pitch_angle: 10 deg       # phi (Table 2)\n", "");
  for (const char* mode : {"fixed_angle", "fixed_length"}) {
    const std::string problem = file(replace(only_length, "pitch_mode: fixed_angle", std::string("pitch_mode: ") + mode));
    const std::string set = " --set drive.blade_height=18mm";
    const CmdResult pay = run("payload " + problem + " --substrate snow --json" + set);
    ASSERT_EQ(pay.code, 0) << pay.err;
    const double payload = first_payload(pay.out);

    const fs::path out = fs::temp_directory_path() / ("screwprop_pitch_rule_" + std::to_string(::getpid()));
    const CmdResult sw = run("sweep " + problem + " --substrate snow --x drive.blade_height=18mm:18mm:1 --y "
                             "drive.length=1x:1x:1 --out " + out.string());
    ASSERT_EQ(sw.code, 0) << sw.err;
    // The sweep goes through the batch kernel, which agrees with payload's scalar search to 1e-12 relative
    // (docs/performance.md); a wrong pitch rule moves the payload by percents.
    EXPECT_NEAR(sweep_payload((out / "snow.csv").string()), payload, 1e-12 * payload) << mode;

    const std::string manifest = file("studies:\n  - {name: p, kind: payload, problems: [" + problem +
                                      "], substrates: [snow], parameters: {drive.blade_height: 18mm}}\n");
    const CmdResult bat = run("batch " + manifest + " --quiet --out " + (out / "batch").string());
    ASSERT_EQ(bat.code, 0) << bat.err;
    std::ifstream csv(out / "batch" / "results.csv");
    std::string header, row;
    std::getline(csv, header);
    std::getline(csv, row);
    auto cells = [](const std::string& line) {
      std::vector<std::string> out;
      std::stringstream ss(line);
      for (std::string c; std::getline(ss, c, ',');) out.push_back(c);
      return out;
    };
    const auto names = cells(header), values = cells(row);
    const auto col = std::find(names.begin(), names.end(), "max_payload_kg") - names.begin();
    ASSERT_LT(static_cast<std::size_t>(col), values.size()) << header << "\n" << row;
    EXPECT_NEAR(std::stod(values[col]), payload, 1e-12 * payload) << mode << ": " << row;  // the kernel, as above

    const std::string replay = file("problem: " + problem + "\nsubstrate: snow\npayload: 1 kg\nmotors: {both: {mode: constant, "
                                    "torque: 0.1 N m}}\nduration: 0.1 s\n");
    const CmdResult rep = run("replay " + replay + " --json --set problem.drive.blade_height=18mm");
    ASSERT_NE(rep.code, 2) << rep.err;
    EXPECT_DOUBLE_EQ(nlohmann::json::parse(rep.out)["max_payload_kg"].get<double>(), payload) << mode;
    fs::remove_all(out);
  }
}

// --set optimize.variables.KEY goes into the file's optimize: section, an empty one included; a file
// without the section is refused (a --set does not make up an optimisation).
TEST_F(CliFile, OptimizeVariablesGoIntoTheFilesOwnSection) {
  std::ifstream in(kSource + "/problems/maarco_reliability.yaml");
  std::stringstream text;
  text << in.rdbuf();
  ASSERT_EQ(text.str().find("\noptimize:"), std::string::npos);
  const std::string set = " --substrate snow --set 'optimize.variables.drive.ballast_diameter=[40 mm, 150 mm]'";
  const CmdResult none = run("optimize " + kSource + "/problems/maarco_reliability.yaml" + set);
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("no optimize: section"), std::string::npos) << none.err;
  const CmdResult empty = run("optimize " + file(text.str() + "\noptimize:\n") + set + " --json");
  ASSERT_EQ(empty.code, 0) << empty.err;
  const auto j = nlohmann::json::parse(empty.out);
  ASSERT_EQ(j["variables"].size(), 1u) << j["variables"].dump();
  EXPECT_EQ(j["results"][0]["status"], "converged");
}
