#pragma once
// Replay files (problems/replays/*.yaml): a problem, a substrate, the payload, motor commands, duration,
// output interval, tolerances and what the replay is expected to show.
#include <string>
#include <vector>

#include "screwprop/config/problem_file.hpp"
#include "screwprop/simulate/replay.hpp"
#include "screwprop/simulate/verification.hpp"

namespace screwprop {

struct ReplayFile {
  std::string path, name, description;
  Problem problem;
  ReplayInput input;
  Expectation expect = Expectation::any;
  std::string payload_source;  ///< how the payload was chosen, for the report
  double reference_payload = 0;  ///< the design's maximum payload on the substrate (`payload`) [kg]
  std::vector<std::string> sources;  ///< every file read: the replay file, the problem's files, the design JSON
};

/// Loads a replay file; `overrides` are "key=value" with dotted keys of the replay file (e.g. duration=5s,
/// motors.both.speed=0.3m/s) or problem.KEY=VALUE for the problem file. Throws ConfigError.
ReplayFile load_replay(const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace screwprop
