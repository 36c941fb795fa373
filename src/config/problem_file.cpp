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
// --set values for substrates: (the substrate's name in the problem's list, or "" for all; "KEY=VALUE").
using SubstrateOverrides = std::vector<std::pair<std::string, std::string>>;
using namespace config_detail;

const std::vector<std::string>& option_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for_each_option_enum([&]<class E>(E) { k.emplace_back(EnumTable<E>::key); });
    return k;
  }();
  return keys;
}
const std::vector<std::string> kProblemTextKeys{"name", "description", "substrates"};
const std::vector<std::string> kSubstrateTextKeys{"name", "source"};

// The substrate file for a name listed in a problem: <dir>/substrates/<name>.yaml, looking in the problem's
// folder and up to three folders above it; or a path ending in .yaml, relative to the problem file.
std::optional<fs::path> find_substrate_file(const fs::path& problem, const std::string& entry) {
  const fs::path dir = problem.parent_path().empty() ? fs::path(".") : problem.parent_path();
  std::error_code ec;
  if (entry.size() > 5 && entry.ends_with(".yaml")) {
    const fs::path p = fs::path(entry).is_absolute() ? fs::path(entry) : dir / entry;
    return fs::exists(p, ec) || fs::is_symlink(p, ec) ? std::optional(p) : std::nullopt;  // load_yaml says what it is
  }
  fs::path here = dir;
  for (int up = 0; up < 4; ++up) {
    const fs::path p = here / "substrates" / (entry + ".yaml");
    if (fs::exists(p, ec) || fs::is_symlink(p, ec)) return p;
    here = here / "..";
  }
  return std::nullopt;
}

SubstrateFile parse_substrate(const YAML::Node& root, const Origin& o, std::vector<std::string> allowed) {
  if (!root.IsMap()) o.fail("", root, "a substrate file is a map of keys");
  SubstrateFile file;
  // distributions: {key: {dist: ..., cv: C | sd: SD}}, the manifest syntax (read_distribution).
  if (const YAML::Node dists = root["distributions"]) {
    if (!dists.IsMap()) o.fail("distributions", dists, fmt::format("must map keys ({}) to distributions", fmt::join(substrate_distribution_keys(), " | ")));
    for (const auto& kv : dists) {
      const std::string key = read_text(kv.first, o, "distributions");
      const auto& keys = substrate_distribution_keys();
      if (std::find(keys.begin(), keys.end(), key) == keys.end())
        o.fail("distributions." + key, kv.first,
               unknown_message(fmt::format("not one of {}", fmt::join(keys, " | ")), key, keys, "distributions."));
      file.distributions[key] = read_distribution(kv.second, "distributions." + key, o);
      if (key == "friction_angle" && file.distributions[key].sd >= std::numbers::pi / 2)
        o.fail("distributions." + key, kv.second, "a friction-angle spread of 90 deg or more leaves no draw in the model's domain");
    }
  }
  allowed.push_back("distributions");
  reject_unknown(root, "", allowed, o);
  Substrate& s = file.substrate;
  s.name = root["name"] ? read_output_name(root["name"], o, "name") : fs::path(o.file).stem().string();
  s.source = root["source"] ? read_text(root["source"], o, "source") : "";
  for (const auto& f : substrate_fields()) {
    const std::string key(f.spec.key);
    const YAML::Node n = root[key];
    if (!n) {
      if (f.spec.required) o.fail(key, root, "missing key");
      continue;
    }
    f.set(s, read_quantity(f.spec, n, o, key));
  }
  return file;
}

std::vector<std::string> substrate_key_names() {
  std::vector<std::string> out(kSubstrateTextKeys);
  for (const auto& f : substrate_fields()) out.emplace_back(f.spec.key);
  return out;
}

// The text of `factor` times the value of numeric key `spec` that `node` holds: SI, every digit, rad for an
// angle (a bare number there would be refused). `where` names the file for the error of a missing value.
std::string scaled_value(const KeySpec& spec, const YAML::Node& node, double factor, const Origin& o,
                         const std::string& key, const std::string& where) {
  if (!node)
    throw ConfigError(where, key, 0,
                      fmt::format("a factor ({}x) scales the file's value, and {} does not set {}", factor, o.file, key));
  const double si = read_value(spec.dimension, node, o, key) * factor;
  return fmt::format("{:.17g}{}", si, spec.dimension == dim::angle ? " rad" : "");
}

// The node at dotted `key` of `root`, or an undefined node.
YAML::Node dotted_node(const YAML::Node& root, const std::string& key) {
  YAML::Node at = YAML::Clone(root);
  std::size_t start = 0;
  for (auto dot = key.find('.'); ; dot = key.find('.', start)) {
    const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!at.IsMap() || !at[part]) return YAML::Node(YAML::NodeType::Undefined);
    at = at[part];
    if (dot == std::string::npos) return at;
    start = dot + 1;
  }
}

// --set: problem keys are written into the document; "substrate.KEY=V" is returned for every substrate and
// "NAME.KEY=V" for the substrate the problem lists as NAME (first: the name, or "" for every substrate).
// A value "Fx" scales the value the file holds (the substrate's file, for substrate keys: see
// load_substrate_file).
SubstrateOverrides apply_overrides(YAML::Node root, const std::vector<std::string>& overrides, Origin& o) {
  const auto names = all_problem_key_names();
  SubstrateOverrides substrate_overrides;
  std::vector<std::pair<std::string, std::string>> per_substrate;  // NAME.KEY, value: once the list is final
  for (const auto& text : overrides) {
    auto [key, value] = split_override(text, o.file);
    if (key.rfind("substrate.", 0) == 0) {
      substrate_overrides.emplace_back("", text);
      continue;
    }
    // optimize.KEY, optimize.reliability.KEY (the nested block with scalar keys) and optimize.variables.KEY
    // (one decision variable's bounds; KEY is a dotted design key, so it is one leaf).
    constexpr std::string_view kVariables = "optimize.variables.";
    if (key.rfind(kVariables, 0) == 0 && key.size() > kVariables.size()) {
      // Into the file's optimize: section (a --set does not make one up); "null" drops the variable, so
      // that another can take its place (drive.pitch_angle for drive.pitch_length).
      const YAML::Node section = root["optimize"];
      if (!section)
        throw ConfigError(o.file + " (--set " + key + ")", key, 0, "the problem file has no optimize: section to set a variable in");
      if (!section.IsMap() && !section.IsNull())
        throw ConfigError(o.file, "optimize", o.line("optimize", section), fmt::format("is not a map of keys, so --set {} cannot go into it", key));
      const YAML::Node variables = section.IsMap() ? YAML::Node(section["variables"]) : YAML::Node();
      if (variables && !variables.IsMap() && !variables.IsNull())
        throw ConfigError(o.file, "optimize.variables", o.line("optimize.variables", variables),
                          fmt::format("is not a map of keys, so --set {} cannot go into it", key));
      const std::string variable = key.substr(kVariables.size());
      if (value == "null" || value == "~") {
        if (variables && variables.IsMap()) root["optimize"]["variables"].remove(variable);
      } else {
        root["optimize"]["variables"][variable] = override_value(value);  // checked by the optimize-section reader
      }
      continue;
    }
    const std::size_t leaf = key.rfind("optimize.reliability.", 0) == 0 ? 21 : 9;
    const bool optimize_key = key.rfind("optimize.", 0) == 0 && key.find('.', leaf) == std::string::npos;
    const bool known = std::find(names.begin(), names.end(), key) != names.end();
    if (!optimize_key && !known) {
      const auto dot = key.find('.');
      const std::string section = key.substr(0, dot);
      const bool problem_section = std::any_of(names.begin(), names.end(),
                                               [&](const std::string& n) { return n.rfind(section + ".", 0) == 0; });
      if (dot != std::string::npos && !problem_section) {
        per_substrate.emplace_back(key, value);
        continue;
      }
      throw ConfigError(o.file + " (--set)", key, 0, unknown_message("unknown key", key, names));
    }
    if (const auto factor = parse_factor(value); factor && !optimize_key) {
      const KeySpec* spec = find_problem_key(key);
      if (!spec) throw ConfigError(o.file + " (--set " + key + ")", key, 0, "a factor (Fx) applies to numeric keys only");
      value = scaled_value(*spec, dotted_node(root, key), *factor, o, key, o.file + " (--set " + key + ")");
    }
    set_dotted(root, key, override_value(value), o);  // optimize.* is checked by the optimize-section reader
    if (!optimize_key) o.overridden.insert(key);
  }
  // NAME.KEY: NAME must be one of the substrates the (overridden) document lists.
  std::vector<std::string> listed;
  if (root["substrates"] && root["substrates"].IsSequence())
    for (const auto& e : root["substrates"])
      if (e.IsScalar()) listed.push_back(e.as<std::string>());
  for (const auto& [key, value] : per_substrate) {
    const auto dot = key.find('.');
    const std::string name = key.substr(0, dot);
    if (std::find(listed.begin(), listed.end(), name) == listed.end()) {
      std::vector<std::string> candidates = names;
      for (const auto& n : listed) candidates.push_back(n + "." + key.substr(dot + 1));
      throw ConfigError(o.file + " (--set)", key, 0,
                        fmt::format("{} ('{}' is neither a section of the problem file nor one of its substrates: {})",
                                    unknown_message("unknown key", key, candidates), name, fmt::join(listed, ", ")));
    }
    substrate_overrides.emplace_back(name, key + "=" + value);
  }
  // A --set of one pitch key makes the file's other one stale: drop it, it is derived again.
  if (o.overridden.count("drive.pitch_angle") != o.overridden.count("drive.pitch_length") && root["drive"].IsMap())
    root["drive"].remove(o.overridden.count("drive.pitch_angle") ? "pitch_length" : "pitch_angle");
  return substrate_overrides;
}

// The options of the model: section and drive.mass_model, each from its EnumTable.
void read_options(const YAML::Node& root, Vehicle& v, const Origin& o) {
  const YAML::Node model = child(root, "model");
  v.options.pitch_mode = read_enum_or_default<PitchMode>(child(model, "pitch_mode"), o, "model.pitch_mode");
  v.options.sinkage_reference =
      read_enum_or_default<SinkageReference>(child(model, "sinkage_reference"), o, "model.sinkage_reference");
  v.options.load_sharing = read_enum_or_default<LoadSharing>(child(model, "load_sharing"), o, "model.load_sharing");
  v.options.failure_criterion =
      read_enum_or_default<FailureCriterion>(child(model, "failure_criterion"), o, "model.failure_criterion");
  v.drive.mass_model = read_enum_or_default<DriveMassModel>(child(child(root, "drive"), "mass_model"), o, "drive.mass_model");
  v.options.sinkage = read_enum_or_default<SinkageModel>(child(model, "sinkage"), o, "model.sinkage");
  v.options.bearing_check = read_enum_or_default<BearingCheck>(child(model, "bearing_check"), o, "model.bearing_check");
  v.options.motion_resistance =
      read_enum_or_default<MotionResistance>(child(model, "motion_resistance"), o, "model.motion_resistance");
  v.options.traction = read_enum_or_default<TractionModel>(child(model, "traction"), o, "model.traction");
}

// Optional numeric keys whose absence means a value, not "not given".
void apply_numeric_defaults(Vehicle& v, const std::set<std::string>& present) {
  if (!present.count("rover.drawbar_pull")) v.rover.drawbar_pull = 0;
  if (!present.count("model.max_slip")) v.options.max_slip = kDefaultMaxSlip;
}

// The terramechanics tier needs substrate values the core model does not: each one the options call for must
// be in every substrate file (docs/model.md §9). The message names the substrate file, the missing key and
// the option's line in the problem file.
void check_tier_inputs(const Vehicle& v, const std::vector<Substrate>& subs, const std::vector<std::string>& sources,
                       const YAML::Node& root, const Origin& o) {
  const ModelOptions& opt = v.options;
  const bool bekker_values = opt.sinkage == SinkageModel::bekker || opt.motion_resistance == MotionResistance::compaction;
  const YAML::Node model = child(root, "model");
  for (std::size_t i = 0; i < subs.size(); ++i) {
    const Substrate& s = subs[i];
    const std::string& file = sources[i + 1];
    auto need = [&](bool needed, const std::optional<double>& value, const char* key, const char* option) {
      if (!needed || value) return;
      const std::string leaf = std::string(option).substr(6);  // "model."
      const YAML::Node at = child(model, leaf);
      o.fail(option, at ? at : root,
             fmt::format("needs substrate key {} but {} does not give it (substrate {})", key, file, s.name));
    };
    const char* bekker_option = opt.sinkage == SinkageModel::bekker ? "model.sinkage" : "model.motion_resistance";
    need(bekker_values, s.bekker_n, "bekker_n", bekker_option);
    need(bekker_values, s.bekker_k_c, "bekker_k_c", bekker_option);
    need(bekker_values, s.bekker_k_phi, "bekker_k_phi", bekker_option);
    need(opt.traction == TractionModel::janosi, s.shear_deformation_modulus, "shear_deformation_modulus", "model.traction");
  }
}

// Every numeric key of the table; returns the keys the file (or --set) gives.
std::set<std::string> read_numeric_keys(const YAML::Node& root, Vehicle& v, const Origin& o) {
  std::set<std::string> present;
  for (const auto& f : vehicle_fields()) {
    const std::string key(f.spec.key);
    const auto dot = key.find('.');
    const YAML::Node section = child(root, key.substr(0, dot));
    const YAML::Node n = child(section, key.substr(dot + 1));
    if (!n || n.IsNull()) {  // (a section the file leaves out gives a null node)
      if (f.spec.required) o.fail(key, section ? section : root, "missing key");
      f.field(v) = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    f.field(v) = read_quantity(f.spec, n, o, key);
    present.insert(key);
  }
  return present;
}

// The drive-mass model decides which mass keys are needed.
void check_mass_keys(Drive& d, const std::set<std::string>& present, const YAML::Node& drive, const Origin& o) {
  if (d.mass_model == DriveMassModel::fixed) {
    if (!present.count("drive.mass")) o.fail("drive.mass", drive, "missing key (drive.mass_model is fixed)");
    return;
  }
  for (const char* key : {"drive.shell_thickness", "drive.blade_thickness", "drive.material_density"})
    if (!present.count(key)) o.fail(key, drive, "missing key (drive.mass_model is shell)");
  if (!present.count("drive.fittings_mass")) d.fittings_mass = 0;
}

// r = D/2 + h of the file's own drive (before --set), or nullopt when the file does not give a readable one.
std::optional<double> file_radius(const YAML::Node& file_drive, const std::string& path) {
  try {
    const Origin file{path, {}};
    const double D = read_quantity(*find_problem_key("drive.ballast_diameter"), child(file_drive, "ballast_diameter"),
                                   file, "drive.ballast_diameter");
    const double h = read_quantity(*find_problem_key("drive.blade_height"), child(file_drive, "blade_height"), file,
                                   "drive.blade_height");
    return D / 2 + h;
  } catch (const ConfigError&) {
    return std::nullopt;
  }
}

// Pitch (docs/config.md#pitch): a pitch key is given at a geometry -- the file's at the file's D and h, a
// --set one at the run's -- and the other is derived there; where the run's D or h differ from it,
// model.pitch_mode says which of phi and P holds, as in sweeps and the optimiser.
void resolve_pitch(Vehicle& v, const std::set<std::string>& present, std::optional<double> file_r,
                   const YAML::Node& drive, const Origin& o) {
  Drive& d = v.drive;
  const bool has_angle = present.count("drive.pitch_angle"), has_length = present.count("drive.pitch_length");
  if (!has_angle && !has_length) o.fail("drive.pitch_angle", drive, "missing key (or give drive.pitch_length)");
  const double run_r = tip_radius(d.ballast_diameter, d.blade_height);
  const bool pitch_overridden = o.overridden.count("drive.pitch_angle") || o.overridden.count("drive.pitch_length");
  const bool geometry_overridden = o.overridden.count("drive.ballast_diameter") || o.overridden.count("drive.blade_height");
  const double r = pitch_overridden || !geometry_overridden || !file_r ? run_r : *file_r;  // where it was given
  if (has_angle && !has_length) d.pitch_length = pitch_length_of(r, d.pitch_angle);
  if (has_length && !has_angle) d.pitch_angle = pitch_angle_of(r, d.pitch_length);
  if (has_angle && has_length) {
    const double implied = pitch_length_of(r, d.pitch_angle);
    if ((!geometry_overridden || file_r || pitch_overridden) && std::abs(implied - d.pitch_length) > 0.01 * d.pitch_length)
      o.fail("drive.pitch_length", child(drive, "pitch_length"),
             fmt::format("disagrees with drive.pitch_angle: at r = {:.6g} m the angle gives P = {:.6g} m; give one of "
                         "them, and say which holds with model.pitch_mode",
                         r, implied));
  }
  if ((has_angle && has_length) || r != run_r) {  // the one that does not hold, at the run's geometry
    if (v.options.pitch_mode == PitchMode::fixed_angle)
      d.pitch_length = pitch_length_of(run_r, d.pitch_angle);
    else
      d.pitch_angle = pitch_angle_of(run_r, d.pitch_length);
  }
}

// The design must lie in the model's domain; the message names the key at fault, at its line.
void check_domain(const Vehicle& v, const YAML::Node& root, const Origin& o) {
  try {
    require_valid(v);
  } catch (const DesignError& e) {
    const auto dot = e.key().find('.');
    const YAML::Node section = dot == std::string::npos ? YAML::Node() : child(root, e.key().substr(0, dot));
    const YAML::Node at = child(section, dot == std::string::npos ? "" : e.key().substr(dot + 1));
    o.fail(e.key(), at ? at : root, e.detail());
  }
}

// The substrates the problem lists; their files are appended to `sources`.
std::vector<Substrate> read_substrates(const YAML::Node& root, const SubstrateOverrides& overrides,
                                       std::vector<std::string>& sources, std::vector<std::uint64_t>& source_fnv1a,
                                       std::map<std::string, std::map<std::string, Distribution>>& distributions,
                                       const Origin& o) {
  const YAML::Node list = root["substrates"];
  if (!list) o.fail("substrates", root, "missing key: a list of substrate names");
  if (!list.IsSequence() || list.size() == 0) o.fail("substrates", list, "must be a non-empty list of substrate names");
  std::vector<Substrate> out;
  for (const auto& entry : list) {
    const std::string name = read_text(entry, o, "substrates");
    const auto file = find_substrate_file(o.file, name);
    if (!file) {
      o.fail("substrates", entry,
             fmt::format("unknown substrate '{}': no substrates/{}.yaml beside {} or in the folders above it", name,
                         name, o.file));
    }
    sources.push_back(file->lexically_normal().string());
    std::vector<std::string> mine;  // substrate.KEY for all, then NAME.KEY for this one: the later wins
    for (const auto& [who, text] : overrides)
      if (who.empty()) mine.push_back(text);
    for (const auto& [who, text] : overrides)
      if (who == name) mine.push_back(text);
    auto loaded = load_substrate_file(sources.back(), mine);
    source_fnv1a.push_back(loaded.fnv1a);
    distributions[loaded.substrate.name] = loaded.distributions;
    out.push_back(std::move(loaded.substrate));
  }
  return out;
}

Problem read_problem(const std::string& path, const std::vector<std::string>& overrides) {
  Problem p;
  p.path = path;
  p.sources.push_back(path);
  YAML::Node root = load_yaml(path, &p.source_fnv1a.emplace_back());
  Origin o{path, {}};
  if (!root.IsMap()) o.fail("", root, "a problem file is a map of sections (rover, drive, contact, ...)");
  const YAML::Node file_drive = YAML::Clone(child(root, "drive"));
  const auto substrate_overrides = apply_overrides(root, overrides, o);
  std::vector<std::string> allowed = all_problem_key_names();
  allowed.push_back("optimize");  // read by its own reader (config/optimize_section.cpp)
  reject_unknown(root, "", allowed, o);
  p.name = root["name"] ? read_text(root["name"], o, "name") : fs::path(path).stem().string();
  p.description = root["description"] ? read_text(root["description"], o, "description") : "";
  read_options(root, p.vehicle, o);
  const auto present = read_numeric_keys(root, p.vehicle, o);
  apply_numeric_defaults(p.vehicle, present);
  check_mass_keys(p.vehicle.drive, present, root["drive"], o);
  resolve_pitch(p.vehicle, present, file_radius(file_drive, path), root["drive"], o);
  check_domain(p.vehicle, root, o);
  p.substrates = read_substrates(root, substrate_overrides, p.sources, p.source_fnv1a, p.substrate_distributions, o);
  check_tier_inputs(p.vehicle, p.substrates, p.sources, root, o);
  p.document = std::make_shared<const ProblemDocument>(ProblemDocument{root});
  return p;
}

}  // namespace

std::vector<std::string> all_problem_key_names() {
  std::vector<std::string> out(kProblemTextKeys);
  for (const auto& f : vehicle_fields()) out.emplace_back(f.spec.key);
  out.insert(out.end(), option_keys().begin(), option_keys().end());
  return out;
}

double parse_value(const std::string& key, const std::string& text, const std::string& origin) {
  const KeySpec* spec = find_problem_key(key);
  if (!spec) {
    std::vector<std::string> names;
    for (const auto& f : vehicle_fields()) names.emplace_back(f.spec.key);
    throw ConfigError(origin, key, 0, unknown_message("unknown key", key, names));
  }
  Origin o{origin, {key}};
  YAML::Node n(text);
  return read_quantity(*spec, n, o, key);
}

const std::vector<std::string>& substrate_distribution_keys() {
  static const std::vector<std::string> keys{"cohesion", "friction_angle", "density"};
  return keys;
}

Substrate load_substrate(const std::string& path, const std::vector<std::string>& overrides) {
  return load_substrate_file(path, overrides).substrate;
}

SubstrateFile load_substrate_file(const std::string& path, const std::vector<std::string>& overrides) {
  return guard_yaml(path, [&] {
    std::uint64_t hash = 0;
    YAML::Node root = load_yaml(path, &hash);
    Origin o{path, {}};
    const auto allowed = substrate_key_names();
    for (const auto& text : overrides) {
      // "KEY=VALUE", or "PREFIX.KEY=VALUE" as the command line spelled it (substrate.KEY, NAME.KEY): the
      // messages name the key that way.
      auto [given, value] = split_override(text, path);
      const auto dot = given.rfind('.');
      const std::string key = dot == std::string::npos ? given : given.substr(dot + 1);
      const std::string shown = dot == std::string::npos ? "substrate." + key : given;
      const std::string where = path + " (--set " + shown + ")";
      const auto field = std::find_if(substrate_fields().begin(), substrate_fields().end(),
                                      [&](const SubstrateField& f) { return f.spec.key == key; });
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
        throw ConfigError(path + " (--set)", shown, 0,
                          unknown_message("unknown substrate key", key, allowed, shown.substr(0, shown.size() - key.size())));
      if (const auto factor = parse_factor(value); factor && root.IsMap()) {
        if (field == substrate_fields().end())
          throw ConfigError(where, shown, 0, "a factor (Fx) applies to numeric keys only");
        root[key] = scaled_value(field->spec, root[key], *factor, o, key, where);
      } else if (root.IsMap()) {
        root[key] = value;
      }
      o.overridden.insert(key);
    }
    SubstrateFile file = parse_substrate(root, o, allowed);
    file.fnv1a = hash;
    return file;
  });
}

void check_vehicle(const Vehicle& v, const std::string& origin) {
  try {
    require_valid(v);
  } catch (const DesignError& e) {
    throw ConfigError(origin, e.key(), 0, e.detail());
  }
}

Problem load_problem(const std::string& path, const std::vector<std::string>& overrides) {
  return guard_yaml(path, [&] { return read_problem(path, overrides); });
}

std::vector<Substrate> select_substrates(const Problem& p, const std::vector<std::string>& names) {
  if (names.empty()) return p.substrates;
  std::vector<Substrate> out;
  std::vector<std::string> known;
  for (const auto& s : p.substrates) known.push_back(s.name);
  for (const auto& n : names) {
    auto it = std::find_if(p.substrates.begin(), p.substrates.end(), [&](const Substrate& s) { return s.name == n; });
    if (it == p.substrates.end()) {
      throw ConfigError(p.path, "--substrate", 0,
                        fmt::format("{}; the file lists: {}", unknown_message(fmt::format("unknown substrate '{}'", n), n, known),
                                    fmt::join(known, ", ")));
    }
    out.push_back(*it);
  }
  return out;
}

}  // namespace screwprop
