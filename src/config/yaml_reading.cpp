#include "yaml_reading.hpp"

#include <fmt/ranges.h>

#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "screwprop/config/manifest_file.hpp"
#include "screwprop/config/quantity.hpp"
#include "screwprop/model/units.hpp"

namespace screwprop::config_detail {
namespace fs = std::filesystem;

int Origin::line(const std::string& key, const YAML::Node& node) const {
  if (overridden.count(key)) return 0;
  return node && node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
}

std::string Origin::source(const std::string& key) const {
  return overridden.count(key) ? fmt::format("{} (--set {})", file, key) : file;
}

void Origin::fail(const std::string& key, const YAML::Node& node, const std::string& msg) const {
  throw ConfigError(source(key), key, line(key, node), msg);
}

std::string read_file_text(const std::string& path) {
  auto fail = [&](const std::string& what) -> std::string { throw ConfigError(path, "", 0, what); };
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) return fail(fmt::format("cannot open: {}", ec.message()));
  if (!fs::exists(st)) {
    const bool dangling = fs::is_symlink(fs::symlink_status(path, ec));
    return fail(dangling ? "no such file (a symbolic link to nothing)" : "no such file");
  }
  if (fs::is_directory(st)) return fail("is a directory, not a file");
  if (!fs::is_regular_file(st)) return fail("is not a regular file (a FIFO, socket or device)");
  std::ifstream f(path, std::ios::binary);
  if (!f) return fail(fmt::format("cannot read: {}", std::strerror(errno)));
  std::ostringstream text;
  text << f.rdbuf();
  if (f.bad()) return fail("cannot read: a read error");
  return text.str();
}

namespace {
// A key seen twice in one map: yaml-cpp keeps both and `map[key]` finds the first, so the second would be
// silently ignored. The walk is bounded: aliases can make a small file a huge (or, nested, an exponential)
// tree, and no screwprop file needs more than a few hundred nodes or a nesting of ten.
constexpr long kMaxYamlNodes = 100000;
constexpr int kMaxYamlDepth = 64;

void reject_duplicates(const YAML::Node& n, const std::string& path, const std::string& prefix, long& budget,
                       int depth) {
  if (--budget < 0 || depth > kMaxYamlDepth)
    throw ConfigError(path, prefix, n.Mark().line >= 0 ? n.Mark().line + 1 : 0,
                      fmt::format("the document is larger or deeper than a screwprop file can be (more than {} nodes "
                                  "or {} levels, counting what its aliases repeat)",
                                  kMaxYamlNodes, kMaxYamlDepth));
  if (n.IsSequence()) {
    for (const auto& e : n) reject_duplicates(e, path, prefix, budget, depth + 1);
    return;
  }
  if (!n.IsMap()) return;
  std::map<std::string, int> seen;
  for (const auto& kv : n) {
    const std::string name = kv.first.IsScalar() ? kv.first.Scalar() : "";
    const std::string full = prefix.empty() ? name : prefix + "." + name;
    const int line = kv.first.Mark().line + 1;
    if (kv.first.IsScalar()) {
      if (const auto [it, fresh] = seen.emplace(name, line); !fresh)
        throw ConfigError(path, full, line, fmt::format("duplicate key (first given at line {})", it->second));
    } else {
      throw ConfigError(path, prefix, line, "a key must be a plain name, not a list or a map");
    }
    reject_duplicates(kv.second, path, full, budget, depth + 1);
  }
}
}  // namespace

namespace {
// Events of a document, ignored: the parser below only counts documents.
struct IgnoreEvents : YAML::EventHandler {
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// 0, 1 or 2 (= more than one). Counted with a cap rather than by YAML::LoadAll, which never returns on some
// malformed streams (yaml-cpp 0.7 reports documents for ever on "!!sq,": found by the fuzzer).
int count_documents(const std::string& text) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  IgnoreEvents events;
  int n = 0;
  while (n < 2 && parser.HandleNextDocument(events)) ++n;
  return n;
}
}  // namespace

YAML::Node load_yaml(const std::string& path, std::uint64_t* fnv1a_of_text) {
  const std::string text = read_file_text(path);
  if (fnv1a_of_text) *fnv1a_of_text = fnv1a(text);
  YAML::Node root;
  try {
    const int documents = count_documents(text);
    if (documents > 1)
      throw ConfigError(path, "", 0, "holds more than one YAML document; a screwprop file is one document");
    if (documents == 0) return YAML::Node();
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(path, "", e.mark.line >= 0 ? e.mark.line + 1 : 0, fmt::format("not valid YAML: {}", e.msg));
  }
  long budget = kMaxYamlNodes;
  reject_duplicates(root, path, "", budget, 0);
  return root;
}

std::pair<std::string, std::string> split_override(const std::string& text, const std::string& file) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(file, text, 0, "--set takes key=value (for example drive.blade_height=12mm)");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

YAML::Node override_value(const std::string& text) {
  if (!text.empty() && (text.front() == '[' || text.front() == '{')) {
    try {
      return YAML::Load(text);
    } catch (const YAML::Exception&) {
      // not YAML after all: keep the text, the reader of the key says what is wrong with it
    }
  }
  return YAML::Node(text);
}

void set_dotted(YAML::Node root, const std::string& key, const YAML::Node& value, const Origin& o) {
  YAML::Node node = root;
  std::size_t start = 0;
  for (auto dot = key.find('.'); dot != std::string::npos; dot = key.find('.', start)) {
    const std::string section = key.substr(0, dot), leaf = key.substr(start, dot - start);
    YAML::Node next = node[leaf];
    if (next && !next.IsMap() && !next.IsNull())
      throw ConfigError(o.file, section, o.line(section, next),
                        fmt::format("is not a map of keys, so --set {} cannot go into it", key));
    node.reset(next);
    start = dot + 1;
  }
  node[key.substr(start)] = value;
}

YAML::Node child(const YAML::Node& map, const std::string& leaf) {
  return map && map.IsMap() ? YAML::Node(map[leaf]) : YAML::Node();
}

std::string read_text(const YAML::Node& n, const Origin& o, const std::string& key) {
  if (!n.IsScalar()) o.fail(key, n, "must be a plain value (text), not a list or a map");
  return n.Scalar();
}

std::string read_output_name(const YAML::Node& n, const Origin& o, const std::string& key) {
  const std::string name = read_text(n, o, key);
  if (name.empty() || name == "." || name == ".." || name.find_first_of(std::string("/\\\0", 3)) != std::string::npos)
    o.fail(key, n, fmt::format("'{}' names output files, so it must be a plain file name: no '/', '\\', '.' or '..'", name));
  return name;
}

bool read_bool(const YAML::Node& n, const Origin& o, const std::string& key) {
  bool b = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, b))
    o.fail(key, n, fmt::format("must be true or false (got '{}')", n.IsScalar() ? n.Scalar() : "a list or a map"));
  return b;
}

std::uint64_t read_unsigned(const YAML::Node& n, const Origin& o, const std::string& key, std::uint64_t lo,
                            std::uint64_t hi) {
  const std::string text = n.IsScalar() ? n.Scalar() : "";
  std::uint64_t v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (!n.IsScalar() || text.empty() || ec != std::errc() || ptr != text.data() + text.size() || v < lo || v > hi)
    o.fail(key, n, fmt::format("must be a whole number from {} to {} (got '{}')", lo, hi,
                               n.IsScalar() ? text : "a list or a map"));
  return v;
}

std::vector<std::string> read_names(const YAML::Node& n, const Origin& o, const std::string& key) {
  std::vector<std::string> out;
  if (!n || n.IsNull()) return out;
  if (n.IsScalar()) return {n.Scalar()};
  if (!n.IsSequence()) o.fail(key, n, "must be a name or a list of names");
  for (const auto& e : n) out.push_back(read_text(e, o, key));
  return out;
}

namespace {
void check_range(const KeySpec& spec, double value, const Origin& o, const std::string& key, const YAML::Node& n) {
  if (in_range(spec, value)) return;
  if (spec.range == Range::angle_open_90)
    o.fail(key, n, fmt::format("{} (got {:.6g} deg)", range_requirement(spec.range), value * kDegreesPerRadian));
  o.fail(key, n, fmt::format("{} (got {})", range_requirement(spec.range), value));
}
}  // namespace

double read_quantity(const KeySpec& spec, const YAML::Node& n, const Origin& o, const std::string& key) {
  if (!n.IsScalar()) o.fail(key, n, "must be a number or a string 'value unit'");
  try {
    const double v = parse_quantity(n.Scalar(), spec.dimension);
    check_range(spec, v, o, key, n);
    return v;
  } catch (const std::invalid_argument& e) {
    o.fail(key, n, e.what());
  }
}

void reject_unknown(const YAML::Node& map, const std::string& prefix, const std::vector<std::string>& allowed,
                    const Origin& o) {
  for (const auto& kv : map) {
    const std::string name = read_text(kv.first, o, prefix);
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
    o.fail(full, kv.first, unknown_message("unknown key", full, allowed));
  }
}

// A value of `dimension`, as parse_quantity reads it (no range: the reader of the key checks that).
double read_value(const Dimension& dimension, const YAML::Node& n, const Origin& o, const std::string& key) {
  if (!n.IsScalar()) o.fail(key, n, "must be a number or a string 'value unit'");
  try {
    return parse_quantity(n.Scalar(), dimension);
  } catch (const std::invalid_argument& e) {
    o.fail(key, n, e.what());
  }
}

Distribution read_distribution(const YAML::Node& n, const std::string& where, const Origin& o) {
  if (!n.IsMap()) o.fail(where, n, "must be a map: {dist: normal | lognormal | uniform, cv: C} or sd: SD");
  Distribution d;
  d.shape = read_enum_or_default<Distribution::Shape>(n["dist"], o, where + ".dist");
  if (n["cv"]) d.cv = read_quantity({"cv", dim::none, "", false, Range::non_negative}, n["cv"], o, where + ".cv");
  if (n["sd"])
    d.sd = read_value(where.ends_with("friction_angle") ? dim::angle
                      : where.ends_with("cohesion")     ? dim::pressure
                      : where.ends_with("density")      ? dim::density
                                                        : dim::none,
                      n["sd"], o, where + ".sd");
  if (!(d.cv > 0 || d.sd > 0)) o.fail(where, n, "needs cv > 0 (relative) or sd > 0");
  return d;
}

std::map<std::string, Distribution> read_distribution_block(const YAML::Node& n, const std::string& where, const Origin& o) {
  if (!n || !n.IsMap())
    o.fail(where, n, fmt::format("must map properties ({}) to distributions", fmt::join(kUncertainProperties, " | ")));
  std::map<std::string, Distribution> out;
  for (const auto& kv : n) {
    const std::string key = read_text(kv.first, o, where);
    if (std::find(kUncertainProperties.begin(), kUncertainProperties.end(), key) == kUncertainProperties.end()) {
      const std::vector<std::string> names(kUncertainProperties.begin(), kUncertainProperties.end());
      const std::string guess = closest_match(key, names);
      o.fail(where + "." + key, kv.first,
             fmt::format("not one of {}{}", fmt::join(kUncertainProperties, " | "),
                         guess.empty() ? "" : fmt::format(" (did you mean '{}'?)", guess)));
    }
    out[key] = read_distribution(kv.second, where + "." + key, o);
  }
  return out;
}

}  // namespace screwprop::config_detail
