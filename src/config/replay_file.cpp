#include "screwprop/config/replay_file.hpp"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "screwprop/config/choices.hpp"
#include "screwprop/config/design_json.hpp"
#include "screwprop/model/payload.hpp"
#include "screwprop/model/units.hpp"
#include "yaml_reading.hpp"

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
                             "initial_speed", "heading.kp", "heading.kd", "heading.reference"};
  for (const char* side : {"left", "right", "both"})
    for (const auto& leaf : kMotorLeaves) k.push_back(std::string("motors.") + side + "." + leaf);
  return k;
}

double quantity(const YAML::Node& sec, const std::string& leaf, const std::string& key, const Dimension& d, Range range,
                const Origin& o) {
  const YAML::Node n = child(sec, leaf);
  if (!n) o.fail(key, sec, "missing key");
  return read_quantity(KeySpec{key, d, "", true, range}, n, o, key);
}

// The heading controller (docs/replay.md): `heading: {kp: 0.5 m/s, kd: 0.1 m, reference: 0 deg}`, gains per rad.
HeadingControl read_heading(const YAML::Node& h, const Origin& o) {
  if (!h.IsMap()) o.fail("heading", h, "must be a map: {kp: SPEED, kd: LENGTH, reference: ANGLE}");
  HeadingControl c;
  c.enabled = true;
  c.kp = quantity(h, "kp", "heading.kp", dim::speed, Range::non_negative, o);  // m/s per rad
  if (h["kd"]) c.kd = quantity(h, "kd", "heading.kd", dim::length, Range::non_negative, o);  // m/s per rad/s
  if (const YAML::Node r = h["reference"]) {  // any sign, so not through read_quantity's ranges
    if (!r.IsScalar()) o.fail("heading.reference", r, "must be an angle ('0 deg')");
    try {
      c.reference = parse_quantity(r.Scalar(), dim::angle);
    } catch (const std::invalid_argument& e) {
      o.fail("heading.reference", r, e.what());
    }
  }
  return c;
}

std::vector<std::pair<double, double>> read_table(const YAML::Node& m, const std::string& prefix, const Origin& o) {
  const YAML::Node t = child(m, "table");
  if (!t || !t.IsSequence() || t.size() == 0) o.fail(prefix + ".table", m, "must be a list of [time, torque] rows");
  std::vector<std::pair<double, double>> out;
  double last = -1;
  for (const auto& row : t) {
    if (!row.IsSequence() || row.size() != 2) o.fail(prefix + ".table", row, "each row is [time, torque]");
    const double time = read_quantity(KeySpec{"", dim::time, "", true, Range::non_negative}, row[0], o, prefix + ".table");
    const double q = read_quantity(KeySpec{"", dim::torque, "", true, Range::non_negative}, row[1], o, prefix + ".table");
    if (!(time > last)) o.fail(prefix + ".table", row, "times must increase");
    last = time;
    out.emplace_back(time, q);
  }
  return out;
}

void read_speed_control(const YAML::Node& m, const std::string& prefix, MotorCommand& c, const Origin& o) {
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
}

MotorCommand read_motor(const YAML::Node& m, const std::string& prefix, const Origin& o) {
  if (!m.IsMap()) o.fail(prefix, m, "must be a map of keys (mode, ...)");
  if (!m["mode"]) o.fail(prefix + ".mode", m, fmt::format("missing key: one of {}", enum_names<MotorCommand::Mode>()));
  MotorCommand c;
  c.mode = read_enum<MotorCommand::Mode>(m["mode"], o, prefix + ".mode");
  switch (c.mode) {
    case MotorCommand::Mode::constant:
      c.torque = quantity(m, "torque", prefix + ".torque", dim::torque, Range::non_negative, o);
      break;
    case MotorCommand::Mode::table:
      c.table = read_table(m, prefix, o);
      break;
    case MotorCommand::Mode::speed:
      read_speed_control(m, prefix, c, o);
      break;
  }
  return c;
}

// A number at `key` of an `optimize --out` result.
double json_number(const nlohmann::json& j, const char* key, const std::string& json_path, const Origin& o,
                   const YAML::Node& where) {
  if (!j.is_object() || !j.contains(key) || !j.at(key).is_number())
    o.fail("design.from_optimize", where, fmt::format("{} is not an `optimize --out` result: no number '{}'", json_path, key));
  return j.at(key).get<double>();
}

// The design of an `optimize --out` result onto the problem's vehicle; returns the optimum payload.
double apply_optimum(const std::string& json_path, const std::string& label, Vehicle& v, const Origin& o,
                     const YAML::Node& where) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file_text(json_path));
  } catch (const ConfigError& e) {
    o.fail("design.from_optimize", where, e.what());
  } catch (const std::exception& e) {
    o.fail("design.from_optimize", where, fmt::format("{} is not JSON: {}", json_path, e.what()));
  }
  if (!j.is_object() || !j.contains("results") || !j.at("results").is_array())
    o.fail("design.from_optimize", where, fmt::format("{} is not an `optimize --out` result: no list 'results'", json_path));
  for (const auto& r : j.at("results")) {
    if (!r.is_object() || !r.contains("substrate") || r.at("substrate") != label) continue;
    if (!r.contains("status") || r.at("status") != "converged")
      o.fail("design.from_optimize", where, fmt::format("the optimum for {} in {} did not converge", label, json_path));
    const nlohmann::json d = r.contains("design") ? r.at("design") : nlohmann::json();
    try {
      design_from_json(d, v.drive);
    } catch (const nlohmann::json::exception& e) {
      o.fail("design.from_optimize", where, fmt::format("{} is not an `optimize --out` result: its design block: {}",
                                                         json_path, e.what()));
    }
    return json_number(r, "max_payload_kg", json_path, o, where);
  }
  o.fail("design.result", where, fmt::format("{} has no result for '{}'", json_path, label));
}

// --set: replay keys into the document; problem.KEY=VALUE is returned for the problem file.
std::vector<std::string> apply_overrides(YAML::Node root, const std::vector<std::string>& overrides, Origin& o) {
  std::vector<std::string> problem_overrides;
  const auto keys = replay_keys();
  for (const auto& text : overrides) {
    const auto [key, value] = split_override(text, o.file);
    if (key.rfind("problem.", 0) == 0) {
      problem_overrides.push_back(key.substr(8) + "=" + value);
      continue;
    }
    if (std::find(keys.begin(), keys.end(), key) == keys.end())
      throw ConfigError(o.file + " (--set)", key, 0, unknown_message("unknown replay key", key, keys));
    set_dotted(root, key, override_value(value), o);
    o.overridden.insert(key);
  }
  return problem_overrides;
}

// The problem file, the substrate, and the design (the problem's, or an optimum of `optimize --out`);
// returns the optimiser's payload, or -1 without one.
double read_design(const YAML::Node& root, const std::vector<std::string>& problem_overrides, ReplayFile& rf,
                   const Origin& o) {
  if (!root["problem"]) o.fail("problem", root, "missing key: the problem file this replay runs");
  const fs::path dir = fs::path(o.file).parent_path();
  rf.problem = load_problem((dir / read_text(root["problem"], o, "problem")).lexically_normal().string(), problem_overrides);
  rf.sources.push_back(o.file);
  rf.sources.insert(rf.sources.end(), rf.problem.sources.begin(), rf.problem.sources.end());
  if (!root["substrate"]) o.fail("substrate", root, "missing key");
  const std::string sub = read_text(root["substrate"], o, "substrate");
  try {
    rf.input.substrate = select_substrates(rf.problem, {sub}).front();
  } catch (const ConfigError& e) {
    o.fail("substrate", root["substrate"], e.what());
  }
  Vehicle& v = rf.input.vehicle;
  v = rf.problem.vehicle;
  double optimum = -1;
  if (const YAML::Node d = root["design"]) {
    if (!d.IsMap() || !d["from_optimize"]) o.fail("design", d, "must be {from_optimize: FILE.json, result: LABEL}");
    const std::string json = (dir / read_text(d["from_optimize"], o, "design.from_optimize")).lexically_normal().string();
    const std::string label = d["result"] ? read_text(d["result"], o, "design.result") : sub;
    optimum = apply_optimum(json, label, v, o, d);
    rf.sources.push_back(json);
  }
  try {
    check_vehicle(v, o.file);
  } catch (const ConfigError& e) {
    o.fail("design", root["design"] ? root["design"] : root, e.what());
  }
  return optimum;
}

// `payload:` a mass, {factor: F} of the design's maximum payload, or `optimum`.
void read_payload(const YAML::Node& root, double optimum, ReplayFile& rf, const Origin& o) {
  Vehicle& v = rf.input.vehicle;
  const PayloadResult ref = max_payload(v, rf.input.substrate);
  rf.reference_payload = ref.status == PayloadStatus::ok ? ref.max_payload : std::nan("");
  const YAML::Node pay = root["payload"];
  if (!pay) o.fail("payload", root, "missing key: a mass, {factor: F} (of the maximum payload) or 'optimum'");
  if (pay.IsMap()) {
    const double f = quantity(pay, "factor", "payload.factor", dim::none, Range::non_negative, o);
    if (ref.status != PayloadStatus::ok)
      o.fail("payload.factor", pay, fmt::format("the design's maximum payload on {} is {}, not a number",
                                                rf.input.substrate.name, status_name(ref.status)));
    v.rover.payload = f * ref.max_payload;
    rf.payload_source = fmt::format("{} x the maximum payload {:.6g} kg", f, ref.max_payload);
  } else if (pay.IsScalar() && pay.Scalar() == "optimum") {
    if (optimum < 0) o.fail("payload", pay, "'optimum' needs design.from_optimize");
    v.rover.payload = optimum;
    rf.payload_source = fmt::format("the optimiser's payload {:.6g} kg", optimum);
  } else {
    v.rover.payload = read_quantity(KeySpec{"payload", dim::mass, "", true, Range::non_negative}, pay, o, "payload");
    rf.payload_source = fmt::format("{:.6g} kg as given", v.rover.payload);
  }
}

void read_motors(const YAML::Node& root, ReplayInput& in, const Origin& o) {
  const YAML::Node motors = root["motors"];
  if (!motors) o.fail("motors", root, "missing key: motors.both, or motors.left and motors.right");
  if (!motors.IsMap()) o.fail("motors", motors, "must be a map: motors.both, or motors.left and motors.right");
  if (motors["both"]) {
    if (motors["left"] || motors["right"]) o.fail("motors.both", motors, "give both, or left and right, not all three");
    in.motors[0] = in.motors[1] = read_motor(motors["both"], "motors.both", o);
  } else {
    if (!motors["left"] || !motors["right"]) o.fail("motors", motors, "needs motors.left and motors.right (or motors.both)");
    in.motors[0] = read_motor(motors["left"], "motors.left", o);
    in.motors[1] = read_motor(motors["right"], "motors.right", o);
  }
  if (const YAML::Node h = root["heading"]) {
    in.heading = read_heading(h, o);
    for (const auto& m : in.motors)
      if (m.mode != MotorCommand::Mode::speed)
        o.fail("heading", h, "heading control shifts the speed controllers' targets: both motors need mode: speed");
  }
}

void read_settings(const YAML::Node& root, ReplaySettings& st, const Origin& o) {
  st.duration = quantity(root, "duration", "duration", dim::time, Range::positive, o);
  if (root["output_interval"]) st.output_interval = quantity(root, "output_interval", "output_interval", dim::time, Range::positive, o);
  if (const YAML::Node t = root["tolerances"]) {
    if (!t.IsMap()) o.fail("tolerances", t, "must be a map: {relative: R, absolute: A}");
    if (t["relative"]) st.relative_tolerance = quantity(t, "relative", "tolerances.relative", dim::none, Range::positive, o);
    if (t["absolute"]) st.absolute_tolerance = quantity(t, "absolute", "tolerances.absolute", dim::none, Range::positive, o);
  }
  if (root["friction_speed"]) st.friction_speed = quantity(root, "friction_speed", "friction_speed", dim::speed, Range::positive, o);
  if (root["initial_speed"]) st.initial_speed = quantity(root, "initial_speed", "initial_speed", dim::speed, Range::non_negative, o);
  if (root["baumgarte"]) st.baumgarte = quantity(root, "baumgarte", "baumgarte", {0, 0, -1, 0}, Range::positive, o);
}

ReplayFile read_replay(const std::string& path, const std::vector<std::string>& overrides) {
  ReplayFile rf;
  rf.path = path;
  YAML::Node root = load_yaml(path);
  Origin o{path, {}};
  if (!root.IsMap()) o.fail("", root, "a replay file is a map of keys");
  const auto problem_overrides = apply_overrides(root, overrides, o);
  reject_unknown(root, "", replay_keys(), o);
  rf.name = root["name"] ? read_output_name(root["name"], o, "name") : fs::path(path).stem().string();
  rf.description = root["description"] ? read_text(root["description"], o, "description") : "";
  const double optimum = read_design(root, problem_overrides, rf, o);
  read_payload(root, optimum, rf, o);
  read_motors(root, rf.input, o);
  read_settings(root, rf.input.settings, o);
  rf.expect = read_enum_or_default<Expectation>(root["expect"], o, "expect");
  try {
    (void)planar_parameters(rf.input.vehicle, rf.input.substrate, rf.input.settings);
  } catch (const std::exception& e) {
    o.fail("problem", root["problem"], e.what());
  }
  return rf;
}
}  // namespace

ReplayFile load_replay(const std::string& path, const std::vector<std::string>& overrides) {
  return guard_yaml(path, [&] { return read_replay(path, overrides); });
}

}  // namespace screwprop
