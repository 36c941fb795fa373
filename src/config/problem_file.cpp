#include "screwprop/config/problem_file.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <set>
#include <stdexcept>

#include "screwprop/model/check.hpp"
#include "yaml_reading.hpp"

namespace screwprop {
namespace fs = std::filesystem;

namespace {

using Range = KeySpec::Range;
using namespace config_detail;

const std::vector<std::string> kOptionKeys{"model.pitch_mode", "model.sinkage_reference", "model.load_sharing",
                                           "model.failure_criterion", "drive.mass_model"};
const std::vector<std::string> kProblemTextKeys{"name", "description", "substrates"};
const std::vector<std::string> kSubstrateTextKeys{"name", "source"};

std::pair<std::string, std::string> split_override(const std::string& text, const std::string& file) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(file, text, 0, "--set takes key=value (for example drive.blade_height=12mm)");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

template <class E>
E read_option(const YAML::Node& model, const std::string& leaf, const Origin& o) {
  const std::string key = std::string(OptionTable<E>::key);
  const YAML::Node n = model && model.IsMap() ? YAML::Node(model[leaf]) : YAML::Node();
  if (n && n.IsNull()) return OptionTable<E>::fallback;
  if (!n) return OptionTable<E>::fallback;
  if (!n.IsScalar()) o.fail(key, n, fmt::format("must be one of {}", option_names<E>()));
  if (auto e = parse_option<E>(n.Scalar())) return *e;
  o.fail(key, n, fmt::format("'{}' is not one of {}", n.Scalar(), option_names<E>()));
}

YAML::Node load_yaml(const std::string& path) {
  if (!fs::exists(path)) throw ConfigError(path, "", 0, "no such file");
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ConfigError(path, "", e.mark.line >= 0 ? e.mark.line + 1 : 0, fmt::format("not valid YAML: {}", e.msg));
  }
}

void set_dotted(YAML::Node root, const std::string& key, const std::string& value) {
  const YAML::Node v = override_value(value);
  const auto dot = key.find('.');
  if (dot == std::string::npos) {
    root[key] = v;
  } else {
    root[key.substr(0, dot)][key.substr(dot + 1)] = v;
  }
}

// The substrate file for a name listed in a problem: <dir>/substrates/<name>.yaml, looking in the problem's
// folder and up to three folders above it; or a path ending in .yaml, relative to the problem file.
std::optional<fs::path> find_substrate_file(const fs::path& problem, const std::string& entry) {
  const fs::path dir = problem.parent_path().empty() ? fs::path(".") : problem.parent_path();
  if (entry.size() > 5 && entry.ends_with(".yaml")) {
    const fs::path p = fs::path(entry).is_absolute() ? fs::path(entry) : dir / entry;
    return fs::exists(p) ? std::optional(p) : std::nullopt;
  }
  fs::path here = dir;
  for (int up = 0; up < 4; ++up) {
    const fs::path p = here / "substrates" / (entry + ".yaml");
    if (fs::exists(p)) return p;
    here = here / "..";
  }
  return std::nullopt;
}

Substrate parse_substrate(const YAML::Node& root, const Origin& o, const std::vector<std::string>& allowed) {
  if (!root.IsMap()) o.fail("", root, "a substrate file is a map of keys");
  reject_unknown(root, "", allowed, o);
  Substrate s;
  s.name = root["name"] ? root["name"].as<std::string>() : fs::path(o.file).stem().string();
  s.source = root["source"] ? root["source"].as<std::string>() : "";
  for (const auto& f : substrate_fields()) {
    const std::string key(f.spec.key);
    const YAML::Node n = root[key];
    if (!n) {
      if (f.spec.required) o.fail(key, root, "missing key");
      continue;
    }
    f.set(s, read_quantity(f.spec, n, o, key));
  }
  return s;
}

std::vector<std::string> substrate_key_names() {
  std::vector<std::string> out(kSubstrateTextKeys);
  for (const auto& f : substrate_fields()) out.emplace_back(f.spec.key);
  return out;
}

}  // namespace

std::vector<std::string> all_problem_key_names() {
  std::vector<std::string> out(kProblemTextKeys);
  for (const auto& f : vehicle_fields()) out.emplace_back(f.spec.key);
  out.insert(out.end(), kOptionKeys.begin(), kOptionKeys.end());
  return out;
}

double parse_value(const std::string& key, const std::string& text, const std::string& origin) {
  const KeySpec* spec = find_problem_key(key);
  if (!spec) {
    std::vector<std::string> names;
    for (const auto& f : vehicle_fields()) names.emplace_back(f.spec.key);
    const std::string guess = closest_match(key, names);
    throw ConfigError(origin, key, 0, guess.empty() ? "unknown key" : fmt::format("unknown key; did you mean '{}'?", guess));
  }
  Origin o{origin, {key}};
  YAML::Node n(text);
  return read_quantity(*spec, n, o, key);
}

Substrate load_substrate(const std::string& path, const std::vector<std::string>& overrides) {
  YAML::Node root = load_yaml(path);
  Origin o{path, {}};
  const auto allowed = substrate_key_names();
  for (const auto& text : overrides) {
    auto [key, value] = split_override(text, path);
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      const std::string guess = closest_match(key, allowed);
      throw ConfigError(path + " (--set)", "substrate." + key, 0,
                        guess.empty() ? "unknown substrate key" : fmt::format("unknown substrate key; did you mean 'substrate.{}'?", guess));
    }
    root[key] = value;
    o.overridden.insert(key);
  }
  return parse_substrate(root, o, allowed);
}

void check_vehicle(const Vehicle& v, const std::string& origin) {
  try {
    require_valid(v);
  } catch (const DesignError& e) {
    throw ConfigError(origin, e.key(), 0, e.detail());
  }
}

Problem load_problem(const std::string& path, const std::vector<std::string>& overrides) {
  Problem p;
  p.path = path;
  p.sources.push_back(path);
  YAML::Node root = load_yaml(path);
  Origin o{path, {}};
  if (!root.IsMap()) o.fail("", root, "a problem file is a map of sections (rover, drive, contact, ...)");

  // --set: problem keys are written into the document; substrate.<key> goes to every substrate.
  const auto names = all_problem_key_names();
  std::vector<std::string> substrate_overrides;
  for (const auto& text : overrides) {
    auto [key, value] = split_override(text, path);
    if (key.rfind("substrate.", 0) == 0) {
      substrate_overrides.push_back(key.substr(10) + "=" + value);
      continue;
    }
    if (key.rfind("optimize.", 0) == 0 && key.find('.', 9) == std::string::npos) {
      set_dotted(root, key, value);  // checked by the optimize-section reader
      continue;
    }
    if (std::find(names.begin(), names.end(), key) == names.end()) {
      const std::string guess = closest_match(key, names);
      throw ConfigError(path + " (--set)", key, 0,
                        guess.empty() ? "unknown key" : fmt::format("unknown key; did you mean '{}'?", guess));
    }
    set_dotted(root, key, value);
    o.overridden.insert(key);
  }
  // A --set of one pitch key makes the file's other one stale: drop it, it is derived below.
  if (o.overridden.count("drive.pitch_angle") != o.overridden.count("drive.pitch_length") && root["drive"]) {
    root["drive"].remove(o.overridden.count("drive.pitch_angle") ? "pitch_length" : "pitch_angle");
  }

  {
    // Sections read by their own readers (config/optimize_section.cpp) are passed over here.
    std::vector<std::string> allowed = names;
    allowed.push_back("optimize");
    reject_unknown(root, "", allowed, o);
  }
  p.name = root["name"] ? root["name"].as<std::string>() : fs::path(path).stem().string();
  p.description = root["description"] ? root["description"].as<std::string>() : "";

  const YAML::Node model = root["model"];
  p.vehicle.options.pitch_mode = read_option<PitchMode>(model, "pitch_mode", o);
  p.vehicle.options.sinkage_reference = read_option<SinkageReference>(model, "sinkage_reference", o);
  p.vehicle.options.load_sharing = read_option<LoadSharing>(model, "load_sharing", o);
  p.vehicle.options.failure_criterion = read_option<FailureCriterion>(model, "failure_criterion", o);
  p.vehicle.drive.mass_model = read_option<DriveMassModel>(root["drive"], "mass_model", o);

  std::set<std::string> present;
  for (const auto& f : vehicle_fields()) {
    const std::string key(f.spec.key);
    const auto dot = key.find('.');
    const YAML::Node section = root[key.substr(0, dot)];
    const YAML::Node n = section ? section[key.substr(dot + 1)] : YAML::Node();
    if (!n) {
      if (f.spec.required) o.fail(key, section ? section : root, "missing key");
      f.field(p.vehicle) = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    f.field(p.vehicle) = read_quantity(f.spec, n, o, key);
    present.insert(key);
  }

  // The drive-mass model decides which mass keys are needed.
  if (p.vehicle.drive.mass_model == DriveMassModel::fixed) {
    if (!present.count("drive.mass")) o.fail("drive.mass", root["drive"], "missing key (drive.mass_model is fixed)");
  } else {
    for (const char* key : {"drive.shell_thickness", "drive.blade_thickness", "drive.material_density"})
      if (!present.count(key)) o.fail(key, root["drive"], "missing key (drive.mass_model is shell)");
    if (!present.count("drive.fittings_mass")) p.vehicle.drive.fittings_mass = 0;
  }

  // Pitch: either key, or both if they agree; the other is derived at the file's geometry (docs/model.md §2).
  Drive& d = p.vehicle.drive;
  const double r = d.ballast_diameter / 2 + d.blade_height;
  const bool has_angle = present.count("drive.pitch_angle"), has_length = present.count("drive.pitch_length");
  if (!has_angle && !has_length) o.fail("drive.pitch_angle", root["drive"], "missing key (or give drive.pitch_length)");
  if (has_angle && !has_length) d.pitch_length = 2 * std::numbers::pi * r * std::tan(d.pitch_angle);
  if (has_length && !has_angle) d.pitch_angle = std::atan(d.pitch_length / (2 * std::numbers::pi * r));
  if (has_angle && has_length) {
    // Both given: they must agree at the file's own geometry (a --set of D or h moves r, and the held one
    // then wins). The one that does not hold is derived again at the current geometry.
    const bool geometry_overridden = o.overridden.count("drive.ballast_diameter") || o.overridden.count("drive.blade_height");
    const double implied = 2 * std::numbers::pi * r * std::tan(d.pitch_angle);
    if (!geometry_overridden && std::abs(implied - d.pitch_length) > 0.01 * d.pitch_length)
      o.fail("drive.pitch_length", root["drive"]["pitch_length"],
             fmt::format("disagrees with drive.pitch_angle: at r = {:.6g} m the angle gives P = {:.6g} m; give one of "
                         "them, and say which holds with model.pitch_mode",
                         r, implied));
    if (p.vehicle.options.pitch_mode == PitchMode::fixed_angle)
      d.pitch_length = implied;
    else
      d.pitch_angle = std::atan(d.pitch_length / (2 * std::numbers::pi * r));
  }

  // The design must lie in the model's domain; the message names the key at fault, at its line.
  try {
    require_valid(p.vehicle);
  } catch (const DesignError& e) {
    const auto dot = e.key().find('.');
    const YAML::Node section = dot == std::string::npos ? YAML::Node() : YAML::Node(root[e.key().substr(0, dot)]);
    o.fail(e.key(), section && section.IsMap() ? YAML::Node(section[e.key().substr(dot + 1)]) : YAML::Node(root), e.detail());
  }

  // Substrates.
  const YAML::Node list = root["substrates"];
  if (!list) o.fail("substrates", root, "missing key: a list of substrate names");
  if (!list.IsSequence() || list.size() == 0) o.fail("substrates", list, "must be a non-empty list of substrate names");
  for (const auto& entry : list) {
    const std::string name = entry.as<std::string>();
    const auto file = find_substrate_file(path, name);
    if (!file) {
      o.fail("substrates", entry,
             fmt::format("unknown substrate '{}': no substrates/{}.yaml beside {} or in the folders above it", name,
                         name, path));
    }
    Substrate s = load_substrate(file->lexically_normal().string(), substrate_overrides);
    p.sources.push_back(file->lexically_normal().string());
    p.substrates.push_back(std::move(s));
  }
  p.document = std::make_shared<const ProblemDocument>(ProblemDocument{root});
  return p;
}

std::vector<Substrate> select_substrates(const Problem& p, const std::vector<std::string>& names) {
  if (names.empty()) return p.substrates;
  std::vector<Substrate> out;
  std::vector<std::string> known;
  for (const auto& s : p.substrates) known.push_back(s.name);
  for (const auto& n : names) {
    auto it = std::find_if(p.substrates.begin(), p.substrates.end(), [&](const Substrate& s) { return s.name == n; });
    if (it == p.substrates.end()) {
      const std::string guess = closest_match(n, known);
      throw ConfigError(p.path, "--substrate", 0,
                        fmt::format("unknown substrate '{}'{}; the file lists: {}", n,
                                    guess.empty() ? "" : fmt::format(" (did you mean '{}'?)", guess),
                                    fmt::join(known, ", ")));
    }
    out.push_back(*it);
  }
  return out;
}

}  // namespace screwprop
