#include "screwprop/config/manifest_file.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <random>
#include <set>
#include <stdexcept>

#include "screwprop/config/errors.hpp"
#include "screwprop/config/numeric_keys.hpp"
#include "screwprop/config/problem_file.hpp"
#include "screwprop/config/quantity.hpp"
#include "screwprop/optimize/solver.hpp"
#include "yaml_reading.hpp"

namespace screwprop {
namespace fs = std::filesystem;

std::string_view study_kind_name(StudyKind k) { return enum_name(k); }

std::uint64_t fnv1a(const std::string& text) { return fnv1a_extend(kFnv1aOffset, text); }

std::uint32_t ParameterTable::add_value(std::string_view text) {
  // Offsets are 32-bit: 4 GiB of value text, far beyond what --max-cases lets a manifest expand to in memory.
  if (arena.size() + text.size() > UINT32_MAX) throw std::length_error("a study's parameter values exceed 4 GiB of text");
  arena += text;
  ends.push_back(static_cast<std::uint32_t>(arena.size()));
  return static_cast<std::uint32_t>(ends.size() - 1);
}

std::string TradeoffStudy::text() const {
  return fmt::format("vary={}|objectives={}|eps={}|points={}", vary, objectives, eps, points);
}

std::string BatchCase::slot() const { return fmt::format("{:06d}-{:016x}", index, slot_hash); }

std::string BatchCase::id() const {
  std::string out;
  append_id(out);
  return out;
}

void BatchCase::append_id(std::string& out) const {
  // "{:06d}-{:016x}-{:016x}" by hand: three times a case (journal, results.csv, timings.csv), and the digest.
  char buf[64];
  char* p = buf;
  char digits[12];
  int n = 0;
  for (unsigned v = static_cast<unsigned>(index); v || n < 6; v /= 10) digits[n++] = static_cast<char>('0' + v % 10);
  while (n) *p++ = digits[--n];
  for (const std::uint64_t h : {slot_hash, content_hash}) {
    *p++ = '-';
    // Two hex digits a byte, from the high byte down.
    static constexpr auto kPairs = [] {
      std::array<char, 512> t{};
      constexpr char hex[] = "0123456789abcdef";
      for (int b = 0; b < 256; ++b) t[2 * b] = hex[b >> 4], t[2 * b + 1] = hex[b & 15];
      return t;
    }();
    for (int shift = 56; shift >= 0; shift -= 8, p += 2) std::memcpy(p, &kPairs[2 * ((h >> shift) & 0xff)], 2);
  }
  out.append(buf, static_cast<std::size_t>(p - buf));
}

std::string BatchCase::substrate_label() const { return fmt::format("{}", fmt::join(substrates(), "+")); }

std::string BatchCase::solver_name() const { return solver() ? std::string(solver_info(*solver()).name) : ""; }

std::vector<std::string> BatchCase::overrides() const {
  std::vector<std::string> out;
  for (std::size_t k = 0; k < set_count(); ++k) (out.emplace_back(key(k)) += '=') += value(k);
  return out;
}

std::string BatchCase::label() const {
  std::string out;
  for (std::size_t k = 0; k < set_count(); ++k) ((out += k ? ";" : "") += key(k)) += '=', out += value(k);
  return out;
}

namespace {
using namespace config_detail;

const std::vector<std::string> kStudyKeys{"name", "kind", "problems", "replays", "substrates", "solvers", "all_terrain",
                                          "parameters", "samples", "x", "y", "uncertainty", "vary", "objectives",
                                          "eps", "points"};
constexpr std::uint64_t kMaxCount = 1000000;  // a cap on every count of a manifest (ranges, samples)
constexpr std::uint64_t kMaxUncertaintyDraws = 10'000'000;  // what an int holds comfortably; batch limits the rest

// A value of a parameter as --set text (angles in radians, so that the text needs no unit guessing).
std::string set_text(const Dimension& d, double v) {
  return d == dim::angle ? fmt::format("{:.17g} rad", v) : fmt::format("{:.17g}", v);
}
std::string set_text(const KeySpec& spec, double v) { return set_text(spec.dimension, v); }

// One study as read, before it is expanded into cases.
struct Study {
  std::string name, where, kind_text;
  StudyKind kind = StudyKind::payload;
  std::vector<std::string> files, substrates, solvers;
  bool all_terrain = false;
  std::shared_ptr<ParameterTable> sets = std::make_shared<ParameterTable>();  // one empty set to start
  UncertaintySpec uncertainty;
  std::string sweep_x, sweep_y;
  TradeoffStudy tradeoff;
  std::size_t max_cases = 0;  // ManifestLimits::max_cases, for the expansion checks
};

// The expansion limit, checked on a count before the product is built.
void check_count(const Study& s, std::size_t count, const std::string& key, const YAML::Node& at, const Origin& o) {
  if (count > s.max_cases)
    o.fail(s.where + "." + key, at,
           fmt::format("expands to {} cases, more than the limit of {} (--max-cases)", count, s.max_cases));
}

// {range: [lo, hi, n]}: n values from lo to hi, for any numeric key: a problem key, a substrate key
// (substrate.KEY, NAME.KEY) or a numeric optimize limit (config/numeric_keys.hpp).
std::vector<std::string> range_values(const std::string& key, const YAML::Node& n, const std::string& where,
                                      const Origin& o) {
  const YAML::Node r = n["range"];
  const auto spec = numeric_key(key);
  if (!spec)
    o.fail(where, n, fmt::format("a range needs a numeric key (a problem key, substrate.KEY or NAME.KEY, or a numeric "
                                 "optimize limit); '{}' is none", key));
  if (!r.IsSequence() || r.size() != 3) o.fail(where, r, "range is [lo, hi, n]");
  const double lo = read_value(spec->dimension, r[0], o, where), hi = read_value(spec->dimension, r[1], o, where);
  const auto count = static_cast<int>(read_unsigned(r[2], o, where, 1, kMaxCount));
  if ((count == 1 && lo != hi) || !(lo <= hi))
    o.fail(where, r, fmt::format("bad range [{}, {}, {}]: need lo <= hi and n >= 1", lo, hi, r[2].Scalar()));
  std::vector<std::string> out;
  for (int i = 0; i < count; ++i) out.push_back(set_text(spec->dimension, count == 1 ? lo : lo + (hi - lo) * i / (count - 1)));
  return out;
}

// One parameter axis: a value, a list, {list: [...]} or {range: [lo, hi, n]}; values kept as text for --set.
std::vector<std::string> axis_values(const std::string& key, const YAML::Node& n, const std::string& where,
                                     const Origin& o) {
  std::vector<std::string> out;
  if (n.IsSequence() || (n.IsMap() && n["list"])) {
    for (const auto& v : n.IsSequence() ? n : n["list"]) out.push_back(read_text(v, o, where));
    return out;
  }
  if (n.IsMap() && n["range"]) return range_values(key, n, where, o);
  if (n.IsScalar()) return {n.Scalar()};
  o.fail(where, n, "must be a value, a list, {list: [...]} or {range: [lo, hi, n]}");
}

// name, the known keys, kind.
void read_study_header(const YAML::Node& st, Study& s, std::set<std::string>& names, const Origin& o) {
  if (!st.IsMap()) o.fail("studies", st, "each study is a map of keys (name, kind, problems, ...)");
  s.name = st["name"] ? read_text(st["name"], o, "studies.name") : fmt::format("study{}", names.size() + 1);
  s.where = "studies." + s.name;
  if (!names.insert(s.name).second) o.fail(s.where, st, "duplicate study name");
  for (const auto& kv : st) {
    const std::string k = read_text(kv.first, o, s.where);
    if (std::find(kStudyKeys.begin(), kStudyKeys.end(), k) == kStudyKeys.end())
      o.fail(s.where + "." + k, kv.first, unknown_message("unknown key", k, kStudyKeys));
  }
  if (!st["kind"]) o.fail(s.where + ".kind", st, fmt::format("missing key: one of {}", enum_names<StudyKind>()));
  s.kind_text = read_text(st["kind"], o, s.where + ".kind");
  const auto kind = parse_enum<StudyKind>(s.kind_text);
  if (!kind) {
    std::vector<std::string> kinds;
    for (const auto& c : EnumTable<StudyKind>::choices) kinds.emplace_back(c.name);
    o.fail(s.where + ".kind", st["kind"],
           fmt::format("{}; one of {}", unknown_message(fmt::format("unknown study kind '{}'", s.kind_text), s.kind_text, kinds),
                       enum_names<StudyKind>()));
  }
  s.kind = *kind;
}

// Files (problems, or replays for replay studies; each must exist), substrates, solvers, all_terrain.
void read_study_inputs(const YAML::Node& st, Study& s, std::set<std::string>& inputs, const Origin& o) {
  const std::string file_key = s.kind == StudyKind::replay ? "replays" : "problems";
  const fs::path dir = fs::path(o.file).parent_path();
  for (const auto& f : read_names(st[file_key], o, s.where + "." + file_key)) {
    const std::string p = (dir / f).lexically_normal().string();
    std::error_code ec;
    if (!fs::is_regular_file(p, ec))
      o.fail(s.where + "." + file_key, st[file_key],
             fs::exists(p, ec) ? fmt::format("not a regular file: {}", p) : fmt::format("no such file: {}", p));
    s.files.push_back(p);
    inputs.insert(p);
  }
  if (s.files.empty()) o.fail(s.where + "." + file_key, st, "missing key: a list of files");
  s.substrates = read_names(st["substrates"], o, s.where + ".substrates");
  s.solvers = read_names(st["solvers"], o, s.where + ".solvers");
  for (const auto& name : s.solvers)
    if (!parse_solver(name)) o.fail(s.where + ".solvers", st["solvers"], fmt::format("'{}' is not one of {}", name, solver_names()));
  s.all_terrain = st["all_terrain"] && read_bool(st["all_terrain"], o, s.where + ".all_terrain");
}

// Parameter sets: the cartesian product of the axes.
void read_parameters(const YAML::Node& st, Study& s, const Origin& o) {
  const YAML::Node params = st["parameters"];
  if (!params) return;
  if (!params.IsMap()) o.fail(s.where + ".parameters", params, "must map keys to values, lists or ranges");
  for (const auto& kv : params) {
    const std::string key = read_text(kv.first, o, s.where + ".parameters");
    const auto values = axis_values(key, kv.second, s.where + ".parameters." + key, o);
    check_count(s, s.sets->rows * values.size(), "parameters", params, o);
    // The product: each set so far with each value, the value varying fastest.
    ParameterTable& t = *s.sets;
    std::vector<std::uint32_t> ids;
    for (const auto& v : values) ids.push_back(t.add_value(v));
    const std::size_t width = t.keys.size();
    std::vector<std::uint32_t> next;
    next.reserve(t.rows * values.size() * (width + 1));
    for (std::size_t r = 0; r < t.rows; ++r)
      for (const std::uint32_t id : ids) {
        next.insert(next.end(), t.cells.begin() + static_cast<std::ptrdiff_t>(r * width), t.cells.begin() + static_cast<std::ptrdiff_t>((r + 1) * width));
        next.push_back(id);
      }
    t.keys.push_back(key);
    t.cells = std::move(next);
    t.rows *= values.size();
  }
}

// samples.keys: each a numeric problem key and its [lo, hi].
std::vector<std::pair<const KeySpec*, std::pair<double, double>>> read_sample_keys(const YAML::Node& keys,
                                                                                   const std::string& where,
                                                                                   const Origin& o) {
  std::vector<std::pair<const KeySpec*, std::pair<double, double>>> out;
  if (keys && !keys.IsMap()) o.fail(where, keys, "must map numeric problem keys to [lo, hi]");
  for (const auto& kv : keys) {
    const std::string key = read_text(kv.first, o, where);
    const KeySpec* spec = find_problem_key(key);
    if (!spec || !kv.second.IsSequence() || kv.second.size() != 2)
      o.fail(where + "." + key, kv.second, "needs a numeric problem key and [lo, hi]");
    const double lo = read_value(spec->dimension, kv.second[0], o, where + "." + key),
                 hi = read_value(spec->dimension, kv.second[1], o, where + "." + key);
    if (!(lo <= hi)) o.fail(where + "." + key, kv.second, fmt::format("bad bounds [{}, {}]: need lo <= hi", lo, hi));
    out.push_back({spec, {lo, hi}});
  }
  return out;
}

// Seeded uniform samples, `count` of them for each parameter set.
void read_samples(const YAML::Node& st, Study& s, const Origin& o) {
  const YAML::Node smp = st["samples"];
  if (!smp) return;
  if (!smp.IsMap()) o.fail(s.where + ".samples", smp, "must be a map: {count: N, seed: S, keys: {...}}");
  if (!smp["count"]) o.fail(s.where + ".samples.count", smp, "must be a whole number >= 1");
  const auto count = static_cast<int>(read_unsigned(smp["count"], o, s.where + ".samples.count", 1, kMaxCount));
  std::mt19937_64 rng(smp["seed"] ? read_unsigned(smp["seed"], o, s.where + ".samples.seed", 0, UINT64_MAX) : 1);
  const auto keys = read_sample_keys(smp["keys"], s.where + ".samples.keys", o);
  check_count(s, s.sets->rows * static_cast<std::size_t>(count), "samples", smp, o);
  ParameterTable& t = *s.sets;
  const std::size_t width = t.keys.size();
  std::vector<std::uint32_t> next;
  next.reserve(t.rows * static_cast<std::size_t>(count) * (width + keys.size()));
  for (std::size_t r = 0; r < t.rows; ++r)
    for (int i = 0; i < count; ++i) {
      next.insert(next.end(), t.cells.begin() + static_cast<std::ptrdiff_t>(r * width), t.cells.begin() + static_cast<std::ptrdiff_t>((r + 1) * width));
      for (const auto& [spec, bounds] : keys) {
        // u in [0, 1) from 53 random bits: the same on every platform, unlike std::uniform_real_distribution.
        const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
        next.push_back(t.add_value(set_text(*spec, bounds.first + (bounds.second - bounds.first) * u)));
      }
    }
  for (const auto& [spec, bounds] : keys) t.keys.emplace_back(spec->key);
  t.cells = std::move(next);
  t.rows *= static_cast<std::size_t>(count);
}

void read_uncertainty(const YAML::Node& st, Study& s, const Origin& o) {
  const std::string where = s.where + ".uncertainty";
  const YAML::Node u = st["uncertainty"];
  if (!u) o.fail(where, st, "missing key: samples, seed, reliability, distributions");
  if (!u.IsMap()) o.fail(where, u, "must be a map: samples, seed, reliability, distributions");
  UncertaintySpec& unc = s.uncertainty;
  std::vector<std::string> keys;
  for (const char* k : {"samples", "seed", "reliability", "sampling", "sobol", "distributions"}) keys.push_back(where + "." + k);
  reject_unknown(u, where, keys, o);
  // The batch layer's limit on draws (batch/limits.hpp: kMaxUncertaintySamples) is checked after loading.
  if (u["samples"]) unc.samples = static_cast<int>(read_unsigned(u["samples"], o, where + ".samples", 0, kMaxUncertaintyDraws));
  if (unc.samples < 10) o.fail(where + ".samples", u["samples"], "needs at least 10 samples");
  if (u["seed"]) unc.seed = read_unsigned(u["seed"], o, where + ".seed", 0, UINT64_MAX);
  if (u["reliability"]) unc.reliability = read_value(dim::none, u["reliability"], o, where + ".reliability");
  if (!(unc.reliability > 0 && unc.reliability < 1)) o.fail(where + ".reliability", u["reliability"], "must lie in (0, 1)");
  unc.sampling = read_enum_or_default<Sampling>(u["sampling"], o, where + ".sampling");
  if (u["sobol"]) unc.sobol = read_bool(u["sobol"], o, where + ".sobol");
  const YAML::Node dists = u["distributions"];
  if (!dists || !dists.IsMap()) o.fail(where + ".distributions", u, "missing key");
  unc.distributions = read_distribution_block(dists, where + ".distributions", o);
}

// vary, or objectives with eps and points: one front per case (checked against the problem by the batch layer).
void read_tradeoff(const YAML::Node& st, Study& s, const Origin& o) {
  TradeoffStudy& t = s.tradeoff;
  if (st["vary"]) t.vary = read_text(st["vary"], o, s.where + ".vary");
  if (st["objectives"]) t.objectives = read_text(st["objectives"], o, s.where + ".objectives");
  if (t.vary.empty() == t.objectives.empty())
    o.fail(s.where + (st["vary"] ? ".objectives" : ".vary"), st,
           "a tradeoff study takes one of vary (KEY=LO:HI:N) and objectives (payload,drive_mass | payload,cost_of_transport)");
  for (const char* k : {"eps", "points"})
    if (st[k] && t.objectives.empty()) o.fail(s.where + "." + k, st[k], "goes with objectives (a Pareto front)");
  if (st["eps"]) t.eps = read_text(st["eps"], o, s.where + ".eps");
  if (st["points"]) t.points = static_cast<int>(read_unsigned(st["points"], o, s.where + ".points", 2, 10000));
}

Study read_study(const YAML::Node& st, std::set<std::string>& names, std::set<std::string>& inputs,
                 const ManifestLimits& limits, const Origin& o) {
  Study s;
  s.max_cases = limits.max_cases;
  read_study_header(st, s, names, o);
  read_study_inputs(st, s, inputs, o);
  read_parameters(st, s, o);
  read_samples(st, s, o);
  // The solver: `solvers`, or a parameter optimize.solver (the file's key, set per case), not both; an optimize
  // study with neither runs Ipopt.
  const auto& keys = s.sets->keys;
  const bool solver_parameter = std::find(keys.begin(), keys.end(), "optimize.solver") != keys.end();
  if (solver_parameter && !s.solvers.empty())
    o.fail(s.where + ".solvers", st["solvers"], "names the solver, and parameters vary optimize.solver: give one of the two");
  if (s.solvers.empty()) s.solvers.push_back(s.kind == StudyKind::optimize && !solver_parameter ? "ipopt" : "");
  if (s.kind == StudyKind::uncertainty) read_uncertainty(st, s, o);
  if (s.kind == StudyKind::sweep) {
    if (!st["x"]) o.fail(s.where + ".x", st, "missing key: KEY=LO:HI:N");
    s.sweep_x = read_text(st["x"], o, s.where + ".x");
    if (st["y"]) s.sweep_y = read_text(st["y"], o, s.where + ".y");  // none: a 1-D sweep over x
  }
  if (s.kind == StudyKind::tradeoff) read_tradeoff(st, s, o);
  return s;
}

// The substrates of one file's cases: the named ones, or each one the problem lists (all at once for
// all-terrain; none for replays, which name their own).
std::vector<std::vector<std::string>> case_substrates(const Study& s, const std::string& file, const YAML::Node& st,
                                                     const Origin& o) {
  std::vector<std::string> subs = s.substrates;
  if (s.kind != StudyKind::replay && subs.empty()) {
    try {
      for (const auto& sub : load_problem(file).substrates) subs.push_back(sub.name);
    } catch (const ConfigError& e) {
      o.fail(s.where + ".problems", st["problems"], e.what());
    }
  }
  if (s.kind == StudyKind::replay) return {{}};
  if ((s.kind == StudyKind::optimize || s.kind == StudyKind::tradeoff) && s.all_terrain) return {subs};
  std::vector<std::vector<std::string>> lists;
  for (const auto& sub : subs) lists.push_back({sub});
  return lists;
}

// Expand: file, substrate, solver, parameter set, in this order; each case gets its index and slot (the
// batch layer adds the content part of its id). A case is its group and a row of the study's parameter
// table: the table is held once, whatever the number of files, substrates and solvers.
void expand(Study&& s, const YAML::Node& st, const Origin& o, Manifest& m) {
  m.studies.push_back(s.name);
  const std::shared_ptr<const ParameterTable> table = s.sets;
  for (std::size_t fi = 0; fi < s.files.size(); ++fi) {
    const std::string& file = s.files[fi];
    const std::string head = s.name + "|" + s.kind_text + "|" + fs::path(file).filename().string() + "|";
    const auto sub_lists = case_substrates(s, file, st, o);
    check_count(s, m.cases.size() + sub_lists.size() * s.solvers.size() * table->rows, "problems", st["problems"], o);
    const std::size_t need = m.cases.size() + sub_lists.size() * s.solvers.size() * table->rows;
    if (need > m.cases.capacity()) m.cases.reserve(std::max(need, 2 * m.cases.capacity()));
    for (std::size_t si = 0; si < sub_lists.size(); ++si)
      for (std::size_t vi = 0; vi < s.solvers.size(); ++vi) {
        const auto& subs = sub_lists[si];
        const auto& solver = s.solvers[vi];
        auto g = std::make_shared<CaseGroup>();
        g->study = s.name;
        g->kind = s.kind;
        g->file = file;
        g->substrates = subs;
        if (!solver.empty()) g->solver = parse_solver(solver);
        g->all_terrain = s.all_terrain;
        g->sweep_x = s.sweep_x;
        g->sweep_y = s.sweep_y;
        g->uncertainty = s.uncertainty;
        g->tradeoff = s.tradeoff;
        g->parameters = table;
        m.groups.push_back(g);
        // The slot hashes "name|kind|file name|substrates|solver|all_terrain|k=v;k=v|x|y", piece by piece.
        std::string canon = head;
        for (std::size_t k = 0; k < subs.size(); ++k) (canon += k ? "+" : "") += subs[k];
        ((canon += '|') += solver) += s.all_terrain ? "|true|" : "|false|";
        const std::uint64_t before = fnv1a_extend(kFnv1aOffset, canon);
        std::string after = "|" + s.sweep_x + "|" + s.sweep_y;
        if (s.kind == StudyKind::tradeoff) (after += '|') += s.tradeoff.text();  // other kinds' ids as before
        const std::size_t width = table->keys.size();
        for (std::size_t r = 0; r < table->rows; ++r) {
          BatchCase c;
          c.index = static_cast<int>(m.cases.size());
          c.row = static_cast<std::uint32_t>(r);
          c.group = g.get();
          std::uint64_t h = before;
          for (std::size_t k = 0; k < width; ++k) {
            if (k) h = fnv1a_extend(h, ";");
            h = fnv1a_extend(fnv1a_extend(fnv1a_extend(h, table->keys[k]), "="), table->text(r, k));
          }
          c.slot_hash = fnv1a_extend(h, after);
          m.cases.push_back(c);
        }
      }
  }
}

Manifest read_manifest(const std::string& path, const ManifestLimits& limits) {
  Manifest m;
  m.path = path;
  const YAML::Node root = load_yaml(path);
  const Origin o{path, {}};
  if (!root.IsMap()) o.fail("", root, "a manifest is a map: name, studies");
  reject_unknown(root, "", {"name", "studies"}, o);
  m.name = root["name"] ? read_text(root["name"], o, "name") : fs::path(path).stem().string();
  const YAML::Node studies = root["studies"];
  if (!studies || !studies.IsSequence() || studies.size() == 0) o.fail("studies", studies ? studies : root, "needs a list of studies");
  std::set<std::string> inputs, names;
  for (const auto& st : studies) expand(read_study(st, names, inputs, limits, o), st, o, m);
  m.inputs.assign(inputs.begin(), inputs.end());
  return m;
}
}  // namespace

Manifest load_manifest(const std::string& path, const ManifestLimits& limits) {
  return guard_yaml(path, [&] { return read_manifest(path, limits); });
}

}  // namespace screwprop
