#pragma once
// Helpers shared by the readers of the sections of a problem file (internal to src/config).
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "screwprop/config/errors.hpp"
#include "screwprop/config/problem_file.hpp"
#include "screwprop/model/units.hpp"

namespace screwprop {

/// The document of a problem file, after --set overrides.
struct ProblemDocument {
  YAML::Node root;
};

}  // namespace screwprop

namespace screwprop::config_detail {

using Range = KeySpec::Range;

/// A --set value as YAML: "[4 mm, 30 mm]" is a list, anything else a plain string scalar ("12 mm", "0.35").
inline YAML::Node override_value(const std::string& text) {
  if (!text.empty() && (text.front() == '[' || text.front() == '{')) {
    try {
      return YAML::Load(text);
    } catch (const YAML::Exception&) {
      // not YAML after all: keep the text, the reader of the key says what is wrong with it
    }
  }
  return YAML::Node(text);
}

// Where a value came from: a file line, or the command line.
struct Origin {
  std::string file;
  std::set<std::string> overridden;  // dotted keys set by --set
  int line(const std::string& key, const YAML::Node& node) const {
    if (overridden.count(key)) return 0;
    return node && node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
  }
  std::string source(const std::string& key) const {
    return overridden.count(key) ? fmt::format("{} (--set {})", file, key) : file;
  }
  [[noreturn]] void fail(const std::string& key, const YAML::Node& node, const std::string& msg) const {
    throw ConfigError(source(key), key, line(key, node), msg);
  }
};

inline void check_range(const KeySpec& spec, double value, const Origin& o, const std::string& key, const YAML::Node& n) {
  switch (spec.range) {
    case Range::positive:
      if (!(value > 0)) o.fail(key, n, fmt::format("must be positive (got {})", value));
      break;
    case Range::non_negative:
      if (!(value >= 0)) o.fail(key, n, fmt::format("must not be negative (got {})", value));
      break;
    case Range::angle_open_90:
      if (!(value > 0 && value < std::numbers::pi / 2))
        o.fail(key, n, fmt::format("must lie strictly between 0 deg and 90 deg (got {:.6g} deg)",
                                   value * kDegreesPerRadian));
      break;
  }
}

inline double read_quantity(const KeySpec& spec, const YAML::Node& n, const Origin& o, const std::string& key) {
  if (!n.IsScalar()) o.fail(key, n, "must be a number or a string 'value unit'");
  try {
    const double v = parse_quantity(n.Scalar(), spec.dimension);
    check_range(spec, v, o, key, n);
    return v;
  } catch (const std::invalid_argument& e) {
    o.fail(key, n, e.what());
  }
}

// Unknown keys of a map, with a did-you-mean over the names allowed there.
inline void reject_unknown(const YAML::Node& map, const std::string& prefix, const std::vector<std::string>& allowed,
                    const Origin& o) {
  for (const auto& kv : map) {
    const std::string name = kv.first.as<std::string>();
    const std::string full = prefix.empty() ? name : prefix + "." + name;
    if (std::find(allowed.begin(), allowed.end(), full) != allowed.end()) continue;
    bool is_section = false;
    for (const auto& a : allowed)
      if (a.rfind(full + ".", 0) == 0) is_section = true;
    if (is_section) {
      if (!kv.second.IsMap()) o.fail(full, kv.second, "must be a map of keys");
      reject_unknown(kv.second, full, allowed, o);
      continue;
    }
    const std::string guess = closest_match(full, allowed);
    o.fail(full, kv.first, guess.empty() ? "unknown key" : fmt::format("unknown key; did you mean '{}'?", guess));
  }
}


}  // namespace screwprop::config_detail
