#include "screwprop/config/replay_file.hpp"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "screwprop/config/design_json.hpp"
#include "screwprop/model/payload.hpp"
#include "yaml_reading.hpp"
#include "screwprop/model/units.hpp"

namespace screwprop {
using namespace config_detail;
namespace fs = std::filesystem;

namespace {
const std::vector<std::string> kMotorLeaves{"mode", "torque", "table", "speed", "kp", "ki", "torque_limit", "ramp_time",
                                            "feedforward", "stall_torque", "no_load_speed"};
std::vector<std::string> replay_keys() {
  std::vector<std::string> k{"name", "description", "problem", "substrate", "payload", "payload.factor",
                             "design.from_optimize", "design.result", "duration", "output_interval",
                             "tolerances.relative", "tolerances.absolute", "friction_speed", "baumgarte", "expect",
                             "initial_speed"};
  for (const char* side : {"left", "right", "both"})
    for (const auto& leaf : kMotorLeaves) k.push_back(std::string("motors.") + side + "." + leaf);
  return k;
}

double quantity(const YAML::Node& sec, const std::string& leaf, const std::string& key, const Dimension& d, Range range,
                const Origin& o) {
  const YAML::Node n = sec[leaf];
  if (!n) o.fail(key, sec, "missing key");
  return read_quantity(KeySpec{key, d, "", true, range}, n, o, key);
}

MotorCommand read_motor(const YAML::Node& m, const std::string& prefix, const Origin& o) {
  MotorCommand c;
  const std::string mode = m["mode"] ? m["mode"].as<std::string>() : "";
  if (mode == "constant") {
    c.mode = MotorCommand::Mode::constant;
    c.torque = quantity(m, "torque", prefix + ".torque", dim::torque, Range::non_negative, o);
  } else if (mode == "table") {
    c.mode = MotorCommand::Mode::table;
    const YAML::Node t = m["table"];
    if (!t || !t.IsSequence() || t.size() == 0) o.fail(prefix + ".table", m, "must be a list of [time, torque] rows");
    double last = -1;
    for (const auto& row : t) {
      if (!row.IsSequence() || row.size() != 2) o.fail(prefix + ".table", row, "each row is [time, torque]");
      const double time = read_quantity(KeySpec{"", dim::time, "", true, Range::non_negative}, row[0], o, prefix + ".table");
      const double q = read_quantity(KeySpec{"", dim::torque, "", true, Range::non_negative}, row[1], o, prefix + ".table");
      if (!(time > last)) o.fail(prefix + ".table", row, "times must increase");
      last = time;
      c.table.emplace_back(time, q);
    }
  } else if (mode == "speed") {
    c.mode = MotorCommand::Mode::speed;
    c.target_speed = quantity(m, "speed", prefix + ".speed", dim::speed, Range::non_negative, o);
    c.kp = quantity(m, "kp", prefix + ".kp", {2, 1, -1, 0}, Range::non_negative, o);  // N m s (per rad)
    c.ki = quantity(m, "ki", prefix + ".ki", dim::torque, Range::non_negative, o);     // N m (per rad)
    c.torque_limit = quantity(m, "torque_limit", prefix + ".torque_limit", dim::torque, Range::positive, o);
    if (m["ramp_time"]) c.ramp_time = quantity(m, "ramp_time", prefix + ".ramp_time", dim::time, Range::non_negative, o);
    if (const YAML::Node ff = m["feedforward"]) {
      if (ff.IsScalar() && ff.Scalar() == "steady")
        c.feedforward_steady = true;
      else
        c.feedforward = quantity(m, "feedforward", prefix + ".feedforward", dim::torque, Range::non_negative, o);
    }
    if (m["stall_torque"] || m["no_load_speed"]) {
      c.stall_torque = quantity(m, "stall_torque", prefix + ".stall_torque", dim::torque, Range::positive, o);
      c.no_load_speed = quantity(m, "no_load_speed", prefix + ".no_load_speed", dim::angular_speed, Range::positive, o);
    }
  } else {
    o.fail(prefix + ".mode", m["mode"] ? m["mode"] : m, fmt::format("'{}' is not one of constant | table | speed", mode));
  }
  return c;
}

void set_path(YAML::Node node, const std::string& key, const std::string& value) {
  const auto dot = key.find('.');
  if (dot == std::string::npos) {
    node[key] = override_value(value);
    return;
  }
  YAML::Node child = node[key.substr(0, dot)];
  set_path(child, key.substr(dot + 1), value);
}

// The design of an `optimize --out` result onto the problem's vehicle.
double apply_optimum(const std::string& json_path, const std::string& label, Vehicle& v, const Origin& o,
                     const YAML::Node& where) {
  std::ifstream f(json_path);
  if (!f) o.fail("design.from_optimize", where, fmt::format("cannot read {}", json_path));
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(f);
  } catch (const std::exception& e) {
    o.fail("design.from_optimize", where, fmt::format("{} is not JSON: {}", json_path, e.what()));
  }
  for (const auto& r : j.at("results")) {
    if (r.at("substrate") != label) continue;
    if (r.at("status") != "converged")
      o.fail("design.from_optimize", where, fmt::format("the optimum for {} in {} did not converge", label, json_path));
    design_from_json(r.at("design"), v.drive);
    return r.at("max_payload_kg");
  }
  o.fail("design.result", where, fmt::format("{} has no result for '{}'", json_path, label));
}
}  // namespace

ReplayFile load_replay(const std::string& path, const std::vector<std::string>& overrides) {
  ReplayFile rf;
  rf.path = path;
  YAML::Node root;
  if (!fs::exists(path)) throw ConfigError(path, "", 0, "no such file");
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ConfigError(path, "", e.mark.line >= 0 ? e.mark.line + 1 : 0, fmt::format("not valid YAML: {}", e.msg));
  }
  Origin o{path, {}};
  std::vector<std::string> problem_overrides;
  const auto keys = replay_keys();
  for (const auto& text : overrides) {
    const auto eq = text.find('=');
    if (eq == std::string::npos) throw ConfigError(path, text, 0, "--set takes key=value");
    const std::string key = text.substr(0, eq), value = text.substr(eq + 1);
    if (key.rfind("problem.", 0) == 0) {
      problem_overrides.push_back(key.substr(8) + "=" + value);
      continue;
    }
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
      const std::string guess = closest_match(key, keys);
      throw ConfigError(path + " (--set)", key, 0, guess.empty() ? "unknown replay key" : fmt::format("unknown replay key; did you mean '{}'?", guess));
    }
    set_path(root, key, value);
    o.overridden.insert(key);
  }
  if (!root.IsMap()) o.fail("", root, "a replay file is a map of keys");
  reject_unknown(root, "", keys, o);
  rf.name = root["name"] ? root["name"].as<std::string>() : fs::path(path).stem().string();
  rf.description = root["description"] ? root["description"].as<std::string>() : "";
  if (!root["problem"]) o.fail("problem", root, "missing key: the problem file this replay runs");
  const fs::path dir = fs::path(path).parent_path();
  rf.problem = load_problem((dir / root["problem"].as<std::string>()).lexically_normal().string(), problem_overrides);
  rf.sources.push_back(path);
  rf.sources.insert(rf.sources.end(), rf.problem.sources.begin(), rf.problem.sources.end());
  if (!root["substrate"]) o.fail("substrate", root, "missing key");
  const std::string sub = root["substrate"].as<std::string>();
  try {
    rf.input.substrate = select_substrates(rf.problem, {sub}).front();
  } catch (const ConfigError& e) {
    o.fail("substrate", root["substrate"], e.what());
  }
  Vehicle& v = rf.input.vehicle;
  v = rf.problem.vehicle;
  double optimum = -1;
  if (const YAML::Node d = root["design"]) {
    const std::string json = (dir / d["from_optimize"].as<std::string>()).lexically_normal().string();
    const std::string label = d["result"] ? d["result"].as<std::string>() : sub;
    optimum = apply_optimum(json, label, v, o, d);
    rf.sources.push_back(json);
  }
  try {
    check_vehicle(v, path);
  } catch (const ConfigError& e) {
    o.fail("design", root["design"] ? root["design"] : root, e.what());
  }
  const PayloadResult ref = max_payload(v, rf.input.substrate);
  rf.reference_payload = ref.status == PayloadStatus::ok ? ref.max_payload : std::nan("");
  const YAML::Node pay = root["payload"];
  if (!pay) o.fail("payload", root, "missing key: a mass, {factor: F} (of the maximum payload) or 'optimum'");
  if (pay.IsMap()) {
    const double f = quantity(pay, "factor", "payload.factor", dim::none, Range::non_negative, o);
    if (ref.status != PayloadStatus::ok)
      o.fail("payload.factor", pay, fmt::format("the design's maximum payload on {} is {}, not a number", sub, status_name(ref.status)));
    v.rover.payload = f * ref.max_payload;
    rf.payload_source = fmt::format("{} x the maximum payload {:.6g} kg", f, ref.max_payload);
  } else if (pay.Scalar() == "optimum") {
    if (optimum < 0) o.fail("payload", pay, "'optimum' needs design.from_optimize");
    v.rover.payload = optimum;
    rf.payload_source = fmt::format("the optimiser's payload {:.6g} kg", optimum);
  } else {
    v.rover.payload = read_quantity(KeySpec{"payload", dim::mass, "", true, Range::non_negative}, pay, o, "payload");
    rf.payload_source = fmt::format("{:.6g} kg as given", v.rover.payload);
  }
  const YAML::Node motors = root["motors"];
  if (!motors) o.fail("motors", root, "missing key: motors.both, or motors.left and motors.right");
  if (motors["both"]) {
    if (motors["left"] || motors["right"]) o.fail("motors.both", motors, "give both, or left and right, not all three");
    rf.input.motors[0] = rf.input.motors[1] = read_motor(motors["both"], "motors.both", o);
  } else {
    if (!motors["left"] || !motors["right"]) o.fail("motors", motors, "needs motors.left and motors.right (or motors.both)");
    rf.input.motors[0] = read_motor(motors["left"], "motors.left", o);
    rf.input.motors[1] = read_motor(motors["right"], "motors.right", o);
  }
  ReplaySettings& st = rf.input.settings;
  st.duration = quantity(root, "duration", "duration", dim::time, Range::positive, o);
  if (root["output_interval"]) st.output_interval = quantity(root, "output_interval", "output_interval", dim::time, Range::positive, o);
  if (const YAML::Node t = root["tolerances"]) {
    if (t["relative"]) st.relative_tolerance = quantity(t, "relative", "tolerances.relative", dim::none, Range::positive, o);
    if (t["absolute"]) st.absolute_tolerance = quantity(t, "absolute", "tolerances.absolute", dim::none, Range::positive, o);
  }
  if (root["friction_speed"]) st.friction_speed = quantity(root, "friction_speed", "friction_speed", dim::speed, Range::positive, o);
  if (root["initial_speed"]) st.initial_speed = quantity(root, "initial_speed", "initial_speed", dim::speed, Range::non_negative, o);
  if (root["baumgarte"]) st.baumgarte = quantity(root, "baumgarte", "baumgarte", {0, 0, -1, 0}, Range::positive, o);
  if (const YAML::Node e = root["expect"]) {
    const std::string x = e.as<std::string>();
    if (x == "stick") rf.expect = Expectation::stick;
    else if (x == "slip") rf.expect = Expectation::slip;
    else if (x == "any") rf.expect = Expectation::any;
    else o.fail("expect", e, fmt::format("'{}' is not one of stick | slip | any", x));
  }
  try {
    (void)planar_parameters(v, rf.input.substrate, st);
  } catch (const std::exception& e) {
    o.fail("problem", root["problem"], e.what());
  }
  return rf;
}

}  // namespace screwprop
