#pragma once
// The reading kit of every YAML file (problem, substrate, replay and manifest files; internal to src/config):
// one loader, one dotted-path setter, typed scalar readers and the unknown-key check. Every way a value can
// be wrong ends as a ConfigError with the file, the key and the line.
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <set>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "screwprop/config/distribution.hpp"
#include "screwprop/config/errors.hpp"
#include "screwprop/config/problem_file.hpp"
#include "screwprop/model/options.hpp"

namespace screwprop {

/// The document of a problem file, after --set overrides.
struct ProblemDocument {
  YAML::Node root;
};

}  // namespace screwprop

namespace screwprop::config_detail {

using Range = KeySpec::Range;

/// Where a value came from: a file line, or the command line.
struct Origin {
  std::string file;
  std::set<std::string> overridden;  // dotted keys set by --set
  int line(const std::string& key, const YAML::Node& node) const;
  std::string source(const std::string& key) const;
  [[noreturn]] void fail(const std::string& key, const YAML::Node& node, const std::string& msg) const;
};

/// The text of a regular, readable file; a missing file, a directory, a FIFO, a symlink loop or a read
/// error is a ConfigError naming `path` as what it is.
std::string read_file_text(const std::string& path);

/// One YAML file: a regular readable file of one document without duplicate keys. Throws ConfigError.
/// `fnv1a`, when given, receives the hash of the text that was parsed (a batch's input hash of the file).
YAML::Node load_yaml(const std::string& path, std::uint64_t* fnv1a = nullptr);

/// "key=value" of a --set, split; `file` names the file it overrides.
std::pair<std::string, std::string> split_override(const std::string& text, const std::string& file);

/// A --set value as YAML: "[4 mm, 30 mm]" is a list, anything else a plain string scalar ("12 mm", "0.35").
YAML::Node override_value(const std::string& text);

/// Writes `value` at the dotted `key` of `root` (a --set), making the maps on the way; a section that is not
/// a map (`drive: 5`, then --set drive.x) is a ConfigError.
void set_dotted(YAML::Node root, const std::string& key, const YAML::Node& value, const Origin& o);

/// `map[leaf]` when `map` is a map, else an undefined node (no exception on scalars).
YAML::Node child(const YAML::Node& map, const std::string& leaf);

/// A scalar as text (`name: {a: 1}` is an error).
std::string read_text(const YAML::Node& n, const Origin& o, const std::string& key);
/// A name that becomes a file name in an output folder (a replay's, a substrate's): text without a path
/// separator, and not "." or "..", so that no output escapes its folder.
std::string read_output_name(const YAML::Node& n, const Origin& o, const std::string& key);
/// true | false (YAML's spellings).
bool read_bool(const YAML::Node& n, const Origin& o, const std::string& key);
/// A whole number in [lo, hi] (`-1`, `1e30` and `4294967296` for a 32-bit seed are errors).
std::uint64_t read_unsigned(const YAML::Node& n, const Origin& o, const std::string& key, std::uint64_t lo,
                            std::uint64_t hi);
/// A list of names, or one name.
std::vector<std::string> read_names(const YAML::Node& n, const Origin& o, const std::string& key);

/// A quantity of the key's dimension and range (parse_quantity, then KeySpec::Range).
double read_quantity(const KeySpec& spec, const YAML::Node& n, const Origin& o, const std::string& key);

/// A value of `dimension`, as parse_quantity reads it (no range: the reader of the key checks that).
double read_value(const Dimension& dimension, const YAML::Node& n, const Origin& o, const std::string& key);

/// {dist: normal | lognormal | uniform, cv: C} or {..., sd: SD} (a manifest's uncertainty study, a substrate
/// file's distributions block); `where` is the dotted key, whose last part picks the unit of sd.
Distribution read_distribution(const YAML::Node& n, const std::string& where, const Origin& o);
/// A `distributions:` map of uncertain properties (optimize/property_sample.hpp: kUncertainProperties) to
/// their distributions; an unknown property is an error naming `where`.KEY.
std::map<std::string, Distribution> read_distribution_block(const YAML::Node& n, const std::string& where, const Origin& o);

/// Unknown keys of a map, with a did-you-mean over the dotted names allowed there.
void reject_unknown(const YAML::Node& map, const std::string& prefix, const std::vector<std::string>& allowed,
                    const Origin& o);

/// One of the names of EnumTable<E>.
template <class E>
E read_enum(const YAML::Node& n, const Origin& o, const std::string& key) {
  if (!n.IsScalar()) o.fail(key, n, fmt::format("must be one of {}", enum_names<E>()));
  if (auto e = parse_enum<E>(n.Scalar())) return *e;
  std::vector<std::string> names;
  for (const auto& c : EnumTable<E>::choices) names.emplace_back(c.name);
  const std::string guess = closest_match(n.Scalar(), names);
  o.fail(key, n, fmt::format("'{}' is not one of {}{}", n.Scalar(), enum_names<E>(),
                             guess.empty() ? "" : fmt::format(" (did you mean '{}'?)", guess)));
}

/// EnumTable<E>'s default when the key is absent or null, else read_enum.
template <class E>
E read_enum_or_default(const YAML::Node& n, const Origin& o, const std::string& key) {
  if (!n || n.IsNull()) return EnumTable<E>::fallback;
  return read_enum<E>(n, o, key);
}

/// Runs a reader of `file`; a YAML exception that escapes it (a bug: every value has a typed reader) still
/// becomes a ConfigError with the file and the line, not an internal error.
template <class F>
auto guard_yaml(const std::string& file, F&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const YAML::Exception& e) {
    throw ConfigError(file, "", e.mark.line >= 0 ? e.mark.line + 1 : 0, e.msg);
  }
}

}  // namespace screwprop::config_detail
