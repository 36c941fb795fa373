// The optimiser checks its own answer before it says `converged` (issue: wrong answers reported as converged),
// and no Ipopt options file in the working directory reaches a solve.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_support.hpp"

using namespace screwprop::cli_test;

namespace {
const std::string kDesign = kSource + "/problems/maarco_design.yaml";

nlohmann::json first_result(const CmdResult& r) {
  EXPECT_FALSE(r.out.empty()) << r.err;
  return nlohmann::json::parse(r.out).at("results").at(0);
}

const nlohmann::json* row(const nlohmann::json& result, const std::string& name) {
  for (const auto& v : result.at("verification"))
    if (v.at("name") == name) return &v;
  return nullptr;
}
}  // namespace

TEST(OptimizeHardening, StrayIpoptOptionsFileInTheWorkingDirectoryIsNotRead) {
  // One solve, and three in one process (the later ones reuse the process's Ipopt application).
  for (const std::string args : {"optimize " + kDesign + " --substrate snow --solver ipopt --json",
                                 "optimize " + kDesign + " --substrate snow --solver ipopt --starts 3 --json"}) {
    const nlohmann::json clean = first_result(run(args));
    ASSERT_EQ(clean.at("status"), "converged");
    const fs::path dir = fs::temp_directory_path() / ("screwprop_ipopt_opt_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    // An option this Ipopt does not know (crashed `optimize` before), a valid one that would stop the solve, and
    // valid ones that would move the optimum without a word (bounds relaxed by 10 %, loose tolerances).
    for (const std::string text : {"no_such_option_of_ipopt 3\n", "max_iter 1\n",
                                   "bound_relax_factor 0.1\ntol 1e-2\nconstr_viol_tol 1e-2\n"}) {
      std::ofstream(dir / "ipopt.opt") << text;
      const CmdResult r = run(args, "cd " + dir.string() + " && ");
      ASSERT_EQ(r.code, 0) << text << r.err;
      const nlohmann::json j = first_result(r);
      EXPECT_EQ(j.at("status"), "converged") << text;
      EXPECT_EQ(j.at("max_payload_kg").get<double>(), clean.at("max_payload_kg").get<double>()) << text;
    }
    fs::remove_all(dir);
  }
}

TEST(OptimizeHardening, MmaStuckAtACornerIsNotCalledConverged) {
  // From a start at a corner of the box MMA stops at 0 kg with nothing active: every constraint holds, but the
  // payload could still grow (the payload's lower-bound multiplier has the wrong sign).
  const CmdResult r = run("optimize " + kDesign +
                          " --substrate snow --solver mma --set drive.ballast_diameter=40mm --set drive.blade_height=5mm"
                          " --set drive.pitch_angle=6deg --json");
  const nlohmann::json j = first_result(r);
  if (j.at("status") == "converged") {
    // Only acceptable if it really found the optimum the other solvers find.
    EXPECT_NEAR(j.at("max_payload_kg").get<double>(), 18.02, 0.01);
    EXPECT_EQ(r.code, 0);
  } else {
    EXPECT_EQ(j.at("status"), "failed_verification");
    EXPECT_EQ(r.code, 3);
    const auto* kkt = row(j, "kkt_multiplier_signs");
    ASSERT_NE(kkt, nullptr);
    EXPECT_FALSE(kkt->at("holds").get<bool>());
  }
}

TEST(OptimizeHardening, AHugePayloadBoundCannotHideAFlotationViolation) {
  // Ipopt found the true optimum once the payload and flotation scaling stopped depending on the bound.
  {
    const nlohmann::json ref = first_result(run("optimize " + kDesign + " --substrate snow --solver ipopt --json"));
    const CmdResult r = run("optimize " + kDesign + " --substrate snow --solver ipopt --set \"optimize.payload=[0 kg, 1e12 kg]\" --json");
    const nlohmann::json j = first_result(r);
    EXPECT_EQ(j.at("status"), "converged") << j.at("message");
    EXPECT_NEAR(j.at("max_payload_kg").get<double>(), ref.at("max_payload_kg").get<double>(),
                1e-6 * ref.at("max_payload_kg").get<double>());
  }
  for (const std::string solver : {"ipopt", "mma", "slsqp"}) {
    const CmdResult r = run("optimize " + kDesign + " --substrate snow --solver " + solver +
                            " --set \"optimize.payload=[0 kg, 1e12 kg]\" --json");
    const nlohmann::json j = first_result(r);
    const auto* flotation = row(j, "flotation");
    if (j.at("status") == "converged") {
      ASSERT_NE(flotation, nullptr) << solver;
      EXPECT_TRUE(flotation->at("holds").get<bool>()) << solver;
      EXPECT_LE(flotation->at("value").get<double>(), flotation->at("upper").get<double>() * (1 + 1e-6)) << solver;
    } else {
      EXPECT_EQ(r.code, 3) << solver;
    }
  }
}

TEST(OptimizeHardening, EveryConvergedExampleCarriesAPassingVerification) {
  for (const std::string solver : {"ipopt", "slsqp"}) {
    const CmdResult r = run("optimize " + kDesign + " --solver " + solver + " --json");
    ASSERT_EQ(r.code, 0) << solver << r.err;
    const nlohmann::json all = nlohmann::json::parse(r.out);  // kept alive: the loop below refers into it
    for (const auto& res : all.at("results")) {
      ASSERT_EQ(res.at("status"), "converged");
      ASSERT_FALSE(res.at("verification").empty());
      for (const auto& v : res.at("verification")) EXPECT_TRUE(v.at("holds").get<bool>()) << solver << " " << v.dump();
      ASSERT_NE(row(res, "substrate." + res.at("substrate").get<std::string>()), nullptr);
      ASSERT_NE(row(res, "flotation"), nullptr);
    }
  }
}

TEST(OptimizeHardening, TheGlobalSolverIsReproducible) {
  // NLopt seeds ISRES from the clock unless told otherwise: two runs gave different optima before.
  const std::string args = "optimize " + kDesign + " --substrate dry_sand --solver isres --json";
  const nlohmann::json a = first_result(run(args)), b = first_result(run(args));
  EXPECT_EQ(a.at("max_payload_kg").get<double>(), b.at("max_payload_kg").get<double>());
  EXPECT_EQ(a.at("design"), b.at("design"));
}

TEST(OptimizeHardening, TheTierProblemVerifiesAndNotesTheHessianFallback) {
  // problems/maarco_terramechanics.yaml: the optimiser carries the tier, so `payload` at the optimum agrees
  // (payload_recheck holds), and Ipopt's default exact Hessian falls back to L-BFGS with a note.
  const CmdResult r = run("optimize " + kSource + "/problems/maarco_terramechanics.yaml --solver ipopt --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json all = nlohmann::json::parse(r.out);
  for (const auto& res : all.at("results")) {
    EXPECT_EQ(res.at("status"), "converged") << res.at("message");
    const std::string name = res.at("substrate");
    const auto* recheck = row(res, "payload_recheck." + name);
    ASSERT_NE(recheck, nullptr) << name;
    EXPECT_TRUE(recheck->at("holds").get<bool>()) << name;
    EXPECT_NE(res.at("message").get<std::string>().find("L-BFGS"), std::string::npos);
  }
  // --hessian lbfgs: the same answer, no note.
  const CmdResult l = run("optimize " + kSource + "/problems/maarco_terramechanics.yaml --substrate snow --solver ipopt --hessian lbfgs --json");
  ASSERT_EQ(l.code, 0) << l.err;
  EXPECT_EQ(first_result(l).at("message").get<std::string>().find("L-BFGS"), std::string::npos);
  // A solver on the reduced formulation cannot carry the Bekker sinkage: bad input, naming the option.
  const CmdResult m = run("optimize " + kSource + "/problems/maarco_terramechanics.yaml --substrate snow --solver cobyla");
  EXPECT_EQ(m.code, 2);
  EXPECT_NE(m.err.find("model.sinkage"), std::string::npos) << m.err;
}

TEST(OptimizeHardening, JanosiWithoutAShearDeformationModulusIsBadInput) {
  const fs::path dir = fs::temp_directory_path() / ("screwprop_no_k_" + std::to_string(::getpid()));
  fs::create_directories(dir / "substrates");
  std::ifstream in(kSource + "/problems/substrates/dry_sand.yaml");
  std::ofstream out(dir / "substrates" / "no_k.yaml");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("shear_deformation_modulus", 0) == 0) continue;
    out << (line.rfind("name:", 0) == 0 ? std::string("name: no_k") : line) << "\n";
  }
  out.close();
  std::ifstream pin(kSource + "/problems/maarco_terramechanics.yaml");
  std::ofstream pout(dir / "problem.yaml");
  for (std::string line; std::getline(pin, line);)
    pout << (line.rfind("substrates:", 0) == 0 ? std::string("substrates: [no_k]") : line) << "\n";
  pout.close();
  const CmdResult r = run("optimize " + (dir / "problem.yaml").string());
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("shear_deformation_modulus"), std::string::npos) << r.err;
  fs::remove_all(dir);
}
