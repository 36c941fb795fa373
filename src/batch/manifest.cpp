#include "screwprop/batch/manifest.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <random>
#include <set>

#include "screwprop/config/errors.hpp"
#include "screwprop/config/problem_file.hpp"
#include "screwprop/config/quantity.hpp"
#include "screwprop/optimize/solver.hpp"

namespace screwprop {
namespace fs = std::filesystem;

std::string_view study_kind_name(StudyKind k) {
  switch (k) {
    case StudyKind::check: return "check";
    case StudyKind::payload: return "payload";
    case StudyKind::sweep: return "sweep";
    case StudyKind::optimize: return "optimize";
    case StudyKind::replay: return "replay";
    case StudyKind::uncertainty: return "uncertainty";
  }
  return "?";
}

std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string BatchCase::label() const {
  std::string out;
  for (const auto& [k, v] : sets) out += (out.empty() ? "" : ";") + k + "=" + v;
  return out;
}

namespace {
const std::vector<std::string> kStudyKeys{"name", "kind", "problems", "replays", "substrates", "solvers", "all_terrain",
                                          "parameters", "samples", "x", "y", "uncertainty"};
const std::vector<std::string> kKinds{"check", "payload", "sweep", "optimize", "replay", "uncertainty"};

int line_of(const YAML::Node& n) { return n && n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

std::vector<std::string> strings(const YAML::Node& n, const std::string& file, const std::string& key) {
  std::vector<std::string> out;
  if (!n) return out;
  if (n.IsScalar()) return {n.Scalar()};
  if (!n.IsSequence()) throw ConfigError(file, key, line_of(n), "must be a name or a list of names");
  for (const auto& e : n) out.push_back(e.as<std::string>());
  return out;
}

// One parameter axis: {list: [...]} or {range: [lo, hi, n]}; values kept as text for --set.
std::vector<std::string> axis_values(const std::string& key, const YAML::Node& n, const std::string& file,
                                     const std::string& where) {
  const KeySpec* spec = find_problem_key(key);
  std::vector<std::string> out;
  if (n.IsSequence()) {
    for (const auto& v : n) out.push_back(v.Scalar());
    return out;
  }
  if (n.IsMap() && n["list"]) {
    for (const auto& v : n["list"]) out.push_back(v.Scalar());
    return out;
  }
  if (n.IsMap() && n["range"]) {
    const YAML::Node r = n["range"];
    if (!spec) throw ConfigError(file, where, line_of(n), "a range needs a numeric problem key");
    if (!r.IsSequence() || r.size() != 3) throw ConfigError(file, where, line_of(r), "range is [lo, hi, n]");
    double lo = 0, hi = 0;
    try {
      lo = parse_quantity(r[0].Scalar(), spec->dimension);
      hi = parse_quantity(r[1].Scalar(), spec->dimension);
    } catch (const std::exception& e) {
      throw ConfigError(file, where, line_of(r), e.what());
    }
    const int count = r[2].as<int>(0);
    if (count < 1 || count > 1000000 || (count == 1 && lo != hi) || !(lo <= hi))
      throw ConfigError(file, where, line_of(r), fmt::format("bad range [{}, {}, {}]: need lo <= hi and n >= 1", lo, hi, r[2].Scalar()));
    for (int i = 0; i < count; ++i) {
      const double v = count == 1 ? lo : lo + (hi - lo) * i / (count - 1);
      out.push_back(spec->dimension == dim::angle ? fmt::format("{:.17g} rad", v) : fmt::format("{:.17g}", v));
    }
    return out;
  }
  if (n.IsScalar()) return {n.Scalar()};
  throw ConfigError(file, where, line_of(n), "must be a value, a list, {list: [...]} or {range: [lo, hi, n]}");
}

Distribution read_distribution(const YAML::Node& n, const std::string& file, const std::string& where) {
  Distribution d;
  const std::string shape = n["dist"] ? n["dist"].as<std::string>() : "normal";
  if (shape == "normal") d.shape = Distribution::Shape::normal;
  else if (shape == "lognormal") d.shape = Distribution::Shape::lognormal;
  else if (shape == "uniform") d.shape = Distribution::Shape::uniform;
  else throw ConfigError(file, where + ".dist", line_of(n["dist"]), fmt::format("'{}' is not one of normal | lognormal | uniform", shape));
  if (n["cv"]) d.cv = n["cv"].as<double>();
  if (n["sd"]) {
    try {
      d.sd = parse_quantity(n["sd"].Scalar(), where.ends_with("friction_angle") ? dim::angle : dim::none);
    } catch (const std::exception& e) {
      throw ConfigError(file, where + ".sd", line_of(n["sd"]), e.what());
    }
  }
  if (!(d.cv > 0 || d.sd > 0)) throw ConfigError(file, where, line_of(n), "needs cv > 0 (relative) or sd > 0");
  return d;
}
}  // namespace

Manifest load_manifest(const std::string& path, const ManifestLimits& limits) {
  Manifest m;
  m.path = path;
  if (!fs::exists(path)) throw ConfigError(path, "", 0, "no such file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ConfigError(path, "", e.mark.line >= 0 ? e.mark.line + 1 : 0, "not valid YAML: " + e.msg);
  }
  m.name = root["name"] ? root["name"].as<std::string>() : fs::path(path).stem().string();
  const fs::path dir = fs::path(path).parent_path();
  auto resolve = [&](const std::string& p) { return (dir / p).lexically_normal().string(); };
  for (const auto& kv : root) {
    const std::string k = kv.first.as<std::string>();
    if (k != "name" && k != "studies") {
      const std::string guess = closest_match(k, {"name", "studies"});
      throw ConfigError(path, k, line_of(kv.first), guess.empty() ? "unknown key" : fmt::format("unknown key; did you mean '{}'?", guess));
    }
  }
  const YAML::Node studies = root["studies"];
  if (!studies || !studies.IsSequence() || studies.size() == 0) throw ConfigError(path, "studies", line_of(root), "needs a list of studies");
  std::set<std::string> inputs, names;
  int index = 0;
  for (const auto& st : studies) {
    const std::string name = st["name"] ? st["name"].as<std::string>() : fmt::format("study{}", names.size() + 1);
    if (!names.insert(name).second) throw ConfigError(path, "studies." + name, line_of(st), "duplicate study name");
    const std::string where = "studies." + name;
    m.studies.push_back(name);
    for (const auto& kv : st) {
      const std::string k = kv.first.as<std::string>();
      if (std::find(kStudyKeys.begin(), kStudyKeys.end(), k) == kStudyKeys.end()) {
        const std::string guess = closest_match(k, kStudyKeys);
        throw ConfigError(path, where + "." + k, line_of(kv.first), guess.empty() ? "unknown key" : fmt::format("unknown key; did you mean '{}'?", guess));
      }
    }
    if (!st["kind"]) throw ConfigError(path, where + ".kind", line_of(st), fmt::format("missing key: one of {}", fmt::join(kKinds, " | ")));
    const std::string kind_text = st["kind"].as<std::string>();
    const auto kit = std::find(kKinds.begin(), kKinds.end(), kind_text);
    if (kit == kKinds.end()) {
      const std::string guess = closest_match(kind_text, kKinds);
      throw ConfigError(path, where + ".kind", line_of(st["kind"]),
                        fmt::format("unknown study kind '{}'{}; one of {}", kind_text, guess.empty() ? "" : fmt::format(" (did you mean '{}'?)", guess),
                                    fmt::join(kKinds, " | ")));
    }
    const StudyKind kind = static_cast<StudyKind>(kit - kKinds.begin());

    // Files: problems (or replays for replay studies), each must exist.
    const std::string file_key = kind == StudyKind::replay ? "replays" : "problems";
    std::vector<std::string> files;
    for (const auto& f : strings(st[file_key], path, where + "." + file_key)) {
      const std::string p = resolve(f);
      if (!fs::exists(p)) throw ConfigError(path, where + "." + file_key, line_of(st[file_key]), fmt::format("no such file: {}", p));
      files.push_back(p);
      inputs.insert(p);
    }
    if (files.empty()) throw ConfigError(path, where + "." + file_key, line_of(st), "missing key: a list of files");
    std::vector<std::string> subs = strings(st["substrates"], path, where + ".substrates");
    std::vector<std::string> solvers = strings(st["solvers"], path, where + ".solvers");
    for (const auto& s : solvers)
      if (!parse_solver(s)) throw ConfigError(path, where + ".solvers", line_of(st["solvers"]), fmt::format("'{}' is not one of {}", s, solver_names()));
    if (solvers.empty()) solvers.push_back(kind == StudyKind::optimize ? "ipopt" : "");
    // Expansion limit: checked on the counts before the product is built.
    auto check_count = [&](std::size_t count, const std::string& key) {
      if (count > limits.max_cases)
        throw ConfigError(path, where + "." + key, line_of(st[key]),
                          fmt::format("expands to {} cases, more than the limit of {} (--max-cases)", count, limits.max_cases));
    };
    const bool all_terrain = st["all_terrain"] && st["all_terrain"].as<bool>();

    // Parameter sets: the cartesian product of the axes, then seeded uniform samples.
    std::vector<std::vector<std::pair<std::string, std::string>>> sets{{}};
    if (const YAML::Node params = st["parameters"]) {
      if (!params.IsMap()) throw ConfigError(path, where + ".parameters", line_of(params), "must map keys to values, lists or ranges");
      for (const auto& kv : params) {
        const std::string key = kv.first.as<std::string>();
        const auto values = axis_values(key, kv.second, path, where + ".parameters." + key);
        check_count(sets.size() * values.size(), "parameters");
        std::vector<std::vector<std::pair<std::string, std::string>>> next;
        for (const auto& s : sets)
          for (const auto& v : values) {
            auto t = s;
            t.emplace_back(key, v);
            next.push_back(std::move(t));
          }
        sets = std::move(next);
      }
    }
    if (const YAML::Node smp = st["samples"]) {
      const int count = smp["count"] ? smp["count"].as<int>(0) : 0;
      if (count < 1) throw ConfigError(path, where + ".samples.count", line_of(smp), "must be a whole number >= 1");
      check_count(sets.size() * static_cast<std::size_t>(count), "samples");
      std::mt19937_64 rng(smp["seed"] ? smp["seed"].as<std::uint64_t>() : 1);
      std::vector<std::vector<std::pair<std::string, std::string>>> next;
      for (const auto& s : sets)
        for (int i = 0; i < count; ++i) {
          auto t = s;
          for (const auto& kv : smp["keys"]) {
            const std::string key = kv.first.as<std::string>();
            const KeySpec* spec = find_problem_key(key);
            if (!spec || !kv.second.IsSequence() || kv.second.size() != 2)
              throw ConfigError(path, where + ".samples.keys." + key, line_of(kv.second), "needs a numeric problem key and [lo, hi]");
            const double lo = parse_quantity(kv.second[0].Scalar(), spec->dimension), hi = parse_quantity(kv.second[1].Scalar(), spec->dimension);
            if (!(lo <= hi))
              throw ConfigError(path, where + ".samples.keys." + key, line_of(kv.second), fmt::format("bad bounds [{}, {}]: need lo <= hi", lo, hi));
            // u in [0, 1) from 53 random bits: the same on every platform, unlike std::uniform_real_distribution.
            const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
            const double v = lo + (hi - lo) * u;
            t.emplace_back(key, spec->dimension == dim::angle ? fmt::format("{:.17g} rad", v) : fmt::format("{:.17g}", v));
          }
          next.push_back(std::move(t));
        }
      sets = std::move(next);
    }

    UncertaintySpec unc;
    if (kind == StudyKind::uncertainty) {
      const YAML::Node u = st["uncertainty"];
      if (!u) throw ConfigError(path, where + ".uncertainty", line_of(st), "missing key: samples, seed, reliability, distributions");
      unc.samples = u["samples"] ? u["samples"].as<int>(0) : 1000;
      if (unc.samples < 10) throw ConfigError(path, where + ".uncertainty.samples", line_of(u["samples"]), "needs at least 10 samples");
      unc.seed = u["seed"] ? u["seed"].as<std::uint64_t>() : 1;
      unc.reliability = u["reliability"] ? u["reliability"].as<double>() : 0.95;
      if (!(unc.reliability > 0 && unc.reliability < 1))
        throw ConfigError(path, where + ".uncertainty.reliability", line_of(u["reliability"]), "must lie in (0, 1)");
      const std::vector<std::string> known{"cohesion", "friction_angle", "density", "mu_drive", "mu_substrate"};
      if (!u["distributions"] || !u["distributions"].IsMap())
        throw ConfigError(path, where + ".uncertainty.distributions", line_of(u), "missing key");
      for (const auto& kv : u["distributions"]) {
        const std::string key = kv.first.as<std::string>();
        if (std::find(known.begin(), known.end(), key) == known.end())
          throw ConfigError(path, where + ".uncertainty.distributions." + key, line_of(kv.first), fmt::format("not one of {}", fmt::join(known, " | ")));
        unc.distributions[key] = read_distribution(kv.second, path, where + ".uncertainty.distributions." + key);
      }
    }
    std::string sx, sy;
    if (kind == StudyKind::sweep) {
      if (!st["x"] || !st["y"]) throw ConfigError(path, where + (st["x"] ? ".y" : ".x"), line_of(st), "missing key: KEY=LO:HI:N");
      sx = st["x"].as<std::string>();
      sy = st["y"].as<std::string>();
    }

    // Expand. Substrates: the named ones, or each one the problem lists (all at once for all-terrain).
    for (const auto& file : files) {
      std::vector<std::string> file_subs = subs;
      if (kind != StudyKind::replay && file_subs.empty()) {
        try {
          for (const auto& s : load_problem(file).substrates) file_subs.push_back(s.name);
        } catch (const ConfigError& e) {
          throw ConfigError(path, where + ".problems", line_of(st["problems"]), e.what());
        }
      }
      std::vector<std::vector<std::string>> sub_lists;
      if (kind == StudyKind::replay) sub_lists = {{}};
      else if (kind == StudyKind::optimize && all_terrain) sub_lists = {file_subs};
      else
        for (const auto& s : file_subs) sub_lists.push_back({s});
      check_count(static_cast<std::size_t>(index) + sub_lists.size() * solvers.size() * sets.size(), "problems");
      for (const auto& sub_list : sub_lists)
        for (const auto& solver : solvers)
          for (const auto& set : sets) {
            BatchCase c;
            c.index = index++;
            c.study = name;
            c.kind = kind;
            c.file = file;
            c.substrates = sub_list;
            if (!solver.empty()) c.solver = parse_solver(solver);
            c.all_terrain = all_terrain;
            c.sets = set;
            c.sweep_x = sx;
            c.sweep_y = sy;
            c.uncertainty = unc;
            const std::string canon = fmt::format("{}|{}|{}|{}|{}|{}|{}|{}|{}", name, kind_text, fs::path(file).filename().string(),
                                                  c.substrate_label(), solver, all_terrain, c.label(), sx, sy);
            c.slot = fmt::format("{:06d}-{:016x}", c.index, fnv1a(canon));
            m.cases.push_back(std::move(c));
          }
    }
  }
  m.inputs.assign(inputs.begin(), inputs.end());
  return m;
}

}  // namespace screwprop
