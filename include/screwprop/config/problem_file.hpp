#pragma once
// Problem files (YAML): the rover, its drives, contact, model options and the substrates to run on.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "screwprop/config/distribution.hpp"
#include "screwprop/config/errors.hpp"
#include "screwprop/config/quantity.hpp"
#include "screwprop/model/keys.hpp"
#include "screwprop/model/parameters.hpp"

namespace screwprop {

/// Every key (numeric and option) a problem file or `--set` may name, for did-you-mean.
std::vector<std::string> all_problem_key_names();

/// The parsed document behind a problem file (opaque outside the config layer: the optimize-section reader
/// reads its own section from it, with the file's line numbers).
struct ProblemDocument;

/// A problem file, loaded and checked.
struct Problem {
  std::string path;         ///< as given
  std::string name;         ///< the file's `name:` or its stem
  std::string description;  ///< free text
  Vehicle vehicle;          ///< the rover at the file's design and payload
  std::vector<Substrate> substrates;  ///< every substrate the file lists, in order
  std::shared_ptr<const ProblemDocument> document;  ///< the document after --set overrides
  std::vector<std::string> sources;  ///< every file read: the problem file, then its substrate files
  std::vector<std::uint64_t> source_fnv1a;  ///< the fnv1a of each source's text as parsed (same order)
  /// Per substrate name: the `distributions:` block of its file (cohesion, friction_angle, density), empty
  /// when the file has none. The uncertainty study uses them for keys its manifest leaves out.
  std::map<std::string, std::map<std::string, Distribution>> substrate_distributions;
};

/// Loads `path`, applies `overrides` ("key=value", dotted keys) and checks everything. Throws ConfigError.
Problem load_problem(const std::string& path, const std::vector<std::string>& overrides = {});

/// Loads one substrate file. Throws ConfigError.
Substrate load_substrate(const std::string& path, const std::vector<std::string>& overrides = {});

/// A substrate file with its `distributions:` block.
struct SubstrateFile {
  Substrate substrate;
  std::map<std::string, Distribution> distributions;
  std::uint64_t fnv1a = 0;  ///< of the text parsed
};
SubstrateFile load_substrate_file(const std::string& path, const std::vector<std::string>& overrides = {});

/// The keys a substrate file's `distributions:` block may give.
const std::vector<std::string>& substrate_distribution_keys();

/// The problem's substrates named in `names` (all when empty); unknown names throw ConfigError.
std::vector<Substrate> select_substrates(const Problem& p, const std::vector<std::string>& names);

/// Parses a value for `key` as a config file would ("12 mm", bare SI); throws ConfigError naming `origin`.
double parse_value(const std::string& key, const std::string& text, const std::string& origin);

/// Re-checks a vehicle built in code (sweeps, optimisers) against the model's domain; throws ConfigError
/// naming the key at fault.
void check_vehicle(const Vehicle& v, const std::string& origin);

}  // namespace screwprop
