#pragma once
// Model, optimiser and problem results as JSON objects with SI-suffixed keys (`--json`, batch case files).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "screwprop/config/problem_file.hpp"
#include "screwprop/config/replay_file.hpp"
#include "screwprop/model/check.hpp"
#include "screwprop/model/payload.hpp"
#include "screwprop/model/traction_curve.hpp"
#include "screwprop/optimize/design_optimizer.hpp"

namespace screwprop {

nlohmann::json to_json(const CheckResult& r);
nlohmann::json to_json(const PayloadResult& r);
/// One optimisation result, `label` its substrate or "all_terrain".
nlohmann::json to_json(const DesignResult& r, const std::string& label);
/// What an optimisation's JSON says of its set-up beside its results: `all_terrain`, `safety_factor` and
/// `variables` (each decision variable's key with its bounds as the optimiser took them, SI).
void put_optimize_setup(nlohmann::json& out, const OptimizeSpec& spec, bool all_terrain);
/// One substrate's drawbar-pull curve (`traction --json`, traction.json); `csv` the file written, "" when none.
nlohmann::json to_json(const TractionCurve& c, const std::string& substrate, const std::string& csv = "");
/// What `replay --json` prints and writes: the replay file's facts and the verification.
nlohmann::json replay_json(const ReplayFile& rf, const std::vector<std::string>& overrides, const ReplayResult& r,
                           const Verification& v);
nlohmann::json options_json(const ModelOptions& o);
/// The envelope every --json answer shares: command, problem, the --set overrides it was loaded with,
/// version, options, results.
nlohmann::json envelope(const std::string& command, const Problem& p, const Vehicle& v, const std::vector<std::string>& overrides);

}  // namespace screwprop
