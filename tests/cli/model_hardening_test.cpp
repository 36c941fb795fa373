// Every result is finite or is a status: inputs whose products overflow are an error naming the key (exit 2),
// never a verdict such as "fails: no", and no search loops forever.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "cli_support.hpp"

using namespace screwprop::cli_test;

namespace {
// Finite values whose products overflow or underflow inside the model, and the key each one must name.
struct Hostile {
  std::string set, key;
};
const std::vector<Hostile> kHostile{
    {"rover.payload=1e308 kg", "rover.payload"},
    {"contact.mu_substrate=1e308", "contact.mu_substrate"},
    {"drive.length=5e-324 m", "drive.length"},
    {"drive.mass=1e308 kg", "drive.mass"},
};
}  // namespace

TEST(ModelHardening, CheckRefusesOverflowingInputsNamingTheKey) {
  for (const auto& h : kHostile) {
    const CmdResult r = run("check " + kPaper + " --substrate snow --set \"" + h.set + "\"");
    EXPECT_EQ(r.code, 2) << h.set << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find(h.key), std::string::npos) << h.set << ": " << r.err;
    EXPECT_EQ(r.out.find("fails"), std::string::npos) << h.set << ": printed a verdict\n" << r.out;
  }
}

TEST(ModelHardening, PayloadRefusesOverflowingInputsOrAnswersFinitely) {
  for (const auto& h : kHostile) {
    const CmdResult r = run("payload " + kPaper + " --substrate snow --json --set \"" + h.set + "\"");
    if (h.key == "rover.payload") {
      // `payload` searches the payload itself: the file's value does not enter, and the answer is the usual one.
      ASSERT_EQ(r.code, 0) << r.err;
      const auto j = nlohmann::json::parse(r.out).at("results").at(0);
      EXPECT_EQ(j.at("status"), "ok");
      EXPECT_TRUE(std::isfinite(j.at("max_payload_kg").get<double>()));
      continue;
    }
    EXPECT_EQ(r.code, 2) << h.set << "\n" << r.err;
    EXPECT_NE(r.err.find(h.key), std::string::npos) << h.set << ": " << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << h.set << ": " << r.err;
  }
}

TEST(ModelHardening, SweepMarksOverflowingPointsInvalidWithTheReason) {
  const fs::path out = fs::temp_directory_path() / ("screwprop_sweep_overflow_" + std::to_string(::getpid()));
  const CmdResult r = run("sweep " + kPaper + " --substrate snow --set \"drive.mass=1e308 kg\" --x drive.ballast_diameter=0.5x:1x:2"
                          " --y drive.blade_height=0.5x:1x:2 --out " + out.string());
  EXPECT_NE(r.code, 1) << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  fs::remove_all(out);
}

TEST(ModelHardening, AReplayWithAnOverflowingPayloadStopsWithAnError) {
  // Hung for ever in the blade-force window search (NaN margin, unbounded doubling).
  const std::string replay = kSource + "/problems/replays/verify_snow_optimum.yaml";
  const fs::path out = fs::temp_directory_path() / ("screwprop_replay_overflow_" + std::to_string(::getpid()));
  for (const std::string payload : {"payload=1e308 kg", "payload={factor: 1e308}"}) {
    const CmdResult r = run("replay " + replay + " --set \"" + payload + "\" --out " + out.string(), "timeout 60 ");
    EXPECT_EQ(r.code, 2) << payload << ": " << r.err;
    EXPECT_NE(r.err.find("payload"), std::string::npos) << r.err;
  }
  fs::remove_all(out);
}

TEST(ModelHardening, AnIntegratorFailureIsASolverFailureNotAnInternalError) {
  // Gains far beyond what the integrator can follow: CVODE gives up, which is exit 3 with the reason.
  const std::string replay = kSource + "/problems/replays/verify_snow_optimum.yaml";
  const fs::path out = fs::temp_directory_path() / ("screwprop_replay_cvode_" + std::to_string(::getpid()));
  const CmdResult r = run("replay " + replay + " --set \"motors.both.kp=1e12 N m s\" --out " + out.string(), "timeout 120 ");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("CVODE"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  fs::remove_all(out);
}
