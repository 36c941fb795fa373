// Checks on an expanded manifest, before the first case runs: a mistake in a manifest is exit 2 at load,
// naming the study and the key, not a column of failed cases (exit 3) an hour later. Runs on the parsed
// Manifest, not on its YAML, so it does not care who reads the file.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <unordered_set>

#include "screwprop/batch/limits.hpp"
#include "screwprop/batch/manifest.hpp"
#include "screwprop/config/numeric_keys.hpp"
#include "screwprop/config/errors.hpp"
#include "screwprop/config/optimize_section.hpp"
#include "screwprop/config/problem_file.hpp"
#include "screwprop/config/quantity.hpp"
#include "screwprop/config/replay_file.hpp"
#include "screwprop/model/options.hpp"
#include "screwprop/study/sweep.hpp"
#include "screwprop/study/tradeoff.hpp"

namespace screwprop {

namespace {
// The names an option key takes, or nullopt when `key` is not an option key.
std::optional<std::string> option_choices(const std::string& key, const std::string& value, bool& ok) {
  std::optional<std::string> names;
  for_each_option_enum([&]<class E>(E) {
    if (names || key != EnumTable<E>::key) return;
    ok = parse_enum<E>(value).has_value();
    names = enum_names<E>();
  });
  return names;
}

// A key of the optimize: section (`screwprop keys`): its values are read with the problem, by the section's
// own reader (validate_manifest), not here.
bool is_optimize_key(const std::string& key) {
  // optimize.variables.KEY: one decision variable's bounds (its KEY and the pair: the section's reader).
  if (key.rfind("optimize.variables.", 0) == 0 && key.size() > 19) return true;
  const auto& keys = optimize_section_keys();
  return std::any_of(keys.begin(), keys.end(), [&](const SectionKeyDoc& d) { return d.key == key; });
}

// One parameter value of a problem study: the key exists, the value reads with its unit and lies in range.
void check_problem_parameter(const std::string& manifest, const std::string& where, const std::string& key,
                             const std::string& value) {
  const std::string origin = fmt::format("{} ({})", manifest, where);
  if (find_problem_key(key)) {
    (void)parse_value(key, value, origin);  // throws ConfigError: unit, number, range
    return;
  }
  bool ok = false;
  if (const auto names = option_choices(key, value, ok)) {
    if (!ok) throw ConfigError(origin, key, 0, fmt::format("'{}' is not one of {}", value, *names));
    return;
  }
  if (const auto nk = numeric_key(key); nk && key.rfind("substrate.", 0) != 0) {
    // NAME.KEY of a named substrate, or a numeric optimize limit: the value reads in its dimension here; that
    // the problem has the substrate NAME, or the limit's section, is checked with the problem (check_overrides).
    double v = 0;
    try {
      v = parse_quantity(value, nk->dimension);
    } catch (const std::exception& e) {
      throw ConfigError(origin, key, 0, e.what());
    }
    if (!std::isfinite(v)) throw ConfigError(origin, key, 0, fmt::format("'{}' is not finite", value));
    return;
  }
  if (key.rfind("substrate.", 0) == 0) {
    for (const auto& spec : substrate_keys()) {
      if (spec.key != key.substr(10)) continue;
      double v = 0;
      try {
        v = parse_quantity(value, spec.dimension);
      } catch (const std::exception& e) {
        throw ConfigError(origin, key, 0, e.what());
      }
      if (!std::isfinite(v) || !in_range(spec, v)) throw ConfigError(origin, key, 0, fmt::format("'{}' is out of range", value));
      return;
    }
    std::vector<std::string> names;
    for (const auto& spec : substrate_keys()) names.push_back("substrate." + std::string(spec.key));
    const std::string guess = closest_match(key, names);
    throw ConfigError(origin, key, 0, guess.empty() ? "unknown substrate key" : fmt::format("unknown substrate key; did you mean '{}'?", guess));
  }
  if (is_optimize_key(key)) return;
  auto names = all_problem_key_names();
  for (const auto& d : optimize_section_keys()) names.push_back(d.key);
  const std::string guess = closest_match(key, names);
  throw ConfigError(origin, key, 0, guess.empty() ? "unknown parameter key" : fmt::format("unknown parameter key; did you mean '{}'?", guess));
}

void check_distribution(const std::string& origin, const std::string& key, const Distribution& d) {
  if (!std::isfinite(d.cv) || d.cv < 0 || d.cv > kMaxCoefficientOfVariation)
    throw ConfigError(origin, key + ".cv", 0, fmt::format("{} is not a coefficient of variation in [0, {}]", d.cv, kMaxCoefficientOfVariation));
  if (!std::isfinite(d.sd) || d.sd < 0) throw ConfigError(origin, key + ".sd", 0, fmt::format("{} is not a standard deviation >= 0", d.sd));
  if (!(d.cv > 0 || d.sd > 0)) throw ConfigError(origin, key, 0, "needs cv > 0 (relative) or sd > 0");
  if (key.ends_with("friction_angle") && d.sd >= std::numbers::pi / 2)
    throw ConfigError(origin, key + ".sd", 0, "a friction-angle spread of 90 deg or more leaves no draw in the model's domain");
}

void check_replay_size(const std::string& origin, const ReplayFile& rf) {
  const double n = rf.input.settings.duration / rf.input.settings.output_interval;
  if (!(n <= static_cast<double>(kMaxReplaySamples)))
    throw ConfigError(origin, "output_interval", 0,
                      fmt::format("duration / output_interval = {:.0f} samples, more than the limit of {}", n, kMaxReplaySamples));
}
}  // namespace

void validate_manifest(const Manifest& m, const ManifestLimits& limits, ParsedProblems* parsed) {
  if (m.cases.size() > limits.max_cases)
    throw ConfigError(m.path, "studies", 0, fmt::format("expands to {} cases, more than the limit of {} (--max-cases)", m.cases.size(), limits.max_cases));
  std::map<std::string, std::size_t> per_study;
  for (const auto& c : m.cases) ++per_study[c.study()];
  for (const auto& s : m.studies)
    if (!per_study.count(s))
      throw ConfigError(m.path, "studies." + s, 0, "expands to no case (an empty list of parameter values, substrates or files)");

  ParsedProblems own;  // each problem file loaded once
  ParsedProblems& problems = parsed ? *parsed : own;
  auto problem = [&](const BatchCase& c) -> const Problem& {
    auto it = problems.find(c.file());
    if (it == problems.end()) {
      try {
        it = problems.emplace(c.file(), std::make_shared<const Problem>(load_problem(c.file()))).first;
      } catch (const ConfigError& e) {
        throw ConfigError(m.path, "studies." + c.study(), 0, e.what());
      }
    }
    return *it->second;
  };
  // Each distinct thing once: (study, key, value), (study, file), (study, file, substrate). A value of a
  // study is a value number of its parameter table, checked once whatever the number of its cases.
  std::unordered_set<std::string> seen;
  auto first = [&](const std::string& what) { return seen.insert(what).second; };
  std::map<const ParameterTable*, std::vector<char>> checked;
  const CaseGroup* last_group = nullptr;
  std::vector<char>* values_checked = nullptr;
  for (const auto& c : m.cases) {
    const std::string& study = c.study();
    const std::string& file = c.file();
    if (c.kind() == StudyKind::replay) {
      const std::string where = "studies." + study;
      for (std::size_t j = 0; j < c.set_count(); ++j) {
        const std::string k = c.key(j), v(c.value(j));
        if (!first(fmt::format("{}|{}|{}={}", study, file, k, v))) continue;
        try {
          check_replay_size(m.path, load_replay(file, {k + "=" + v}));
        } catch (const ConfigError& e) {
          throw ConfigError(m.path, where + ".parameters." + k, 0, e.what());
        }
      }
      if (first(study + "|" + file)) {
        try {
          check_replay_size(m.path, load_replay(file));
        } catch (const ConfigError& e) {
          throw ConfigError(m.path, where + ".replays", 0, e.what());
        }
      }
      continue;
    }
    const bool same_group = c.group == last_group;
    if (!same_group) {
      last_group = c.group;
      const ParameterTable* t = c.group->parameters.get();
      values_checked = &checked[t];
      values_checked->resize(t->ends.size(), 0);
    }
    const ParameterTable& t = *c.group->parameters;
    for (std::size_t j = 0; j < c.set_count(); ++j) {
      const std::uint32_t v = t.cells[c.row * t.keys.size() + j];
      if ((*values_checked)[v]) continue;
      (*values_checked)[v] = 1;
      if (first(fmt::format("{}|{}={}", study, c.key(j), c.value(j))))
        check_problem_parameter(m.path, "studies." + study + ".parameters", c.key(j), std::string(c.value(j)));
    }
    if (same_group) continue;  // the rest is the same for every case of a group
    const std::string where = "studies." + study;
    const Problem& p = problem(c);
    // NAME.KEY and the optimize limits need the problem: its substrate NAME, its optimize: section (the group's
    // first case stands for the rest: the same keys, values already read above).
    bool named = false, optimize_limits = false;
    for (const auto& k : t.keys) {
      named = named || (numeric_key(k) && !find_problem_key(k) && k.rfind("substrate.", 0) != 0 && k.rfind("optimize.", 0) != 0);
      optimize_limits = optimize_limits || k.rfind("optimize.", 0) == 0;
    }
    if (named || optimize_limits) {
      try {
        const Problem q = load_problem(file, c.overrides());
        if (optimize_limits) (void)read_optimize_section(q);
      } catch (const ConfigError& e) {
        throw ConfigError(m.path, where + ".parameters", 0, e.what());
      }
    }
    // Each value of an optimize key that is not a numeric limit (a choice, a count, ...), read by the problem's
    // optimize-section reader once per study, file, key and value; the first case above stands for one only.
    for (std::size_t j = 0; j < t.keys.size(); ++j) {
      const std::string& k = t.keys[j];
      if (k.rfind("optimize.", 0) != 0 || optimize_limit_dimension(k)) continue;
      std::set<std::uint32_t> values;
      for (std::size_t r = 0; r < t.rows; ++r) values.insert(t.cells[r * t.keys.size() + j]);
      for (const std::uint32_t v : values) {
        const std::string text(t.value(v));
        if (!first(fmt::format("{}|{}|{}={}", study, file, k, text))) continue;
        try {
          (void)read_optimize_section(load_problem(file, {k + "=" + text}));
        } catch (const ConfigError& e) {
          throw ConfigError(m.path, where + ".parameters." + k, 0, e.what());
        }
      }
    }
    for (const auto& s : c.substrates()) {
      if (!first(fmt::format("{}|{}|substrate {}", study, file, s))) continue;
      try {
        (void)select_substrates(p, {s});
      } catch (const ConfigError& e) {
        throw ConfigError(m.path, where + ".substrates", 0, e.what());
      }
    }
    if (!first(study + "|" + file)) continue;
    if (c.kind() == StudyKind::optimize) {
      std::optional<int> starts;
      try {
        starts = read_optimize_section(p).starts;
      } catch (const ConfigError& e) {
        throw ConfigError(m.path, where + ".problems", 0, e.what());
      }
      if (starts && *starts > kMaxStarts)
        throw ConfigError(m.path, where + ".problems", 0, fmt::format("{}: optimize.starts = {} is more than the limit of {}", file, *starts, kMaxStarts));
    }
    if (c.kind() == StudyKind::sweep) {
      try {
        const SweepAxis x = parse_axis(c.sweep_x(), p.vehicle, where + ".x");
        const SweepAxis y = c.sweep_y().empty() ? SweepAxis{} : parse_axis(c.sweep_y(), p.vehicle, where + ".y");
        if (x.key == y.key) throw ConfigError(m.path, where + ".y", 0, fmt::format("{} is the x axis too", y.key));
        const std::size_t points = x.values.size() * (y.key.empty() ? 1 : y.values.size());
        if (points > kMaxSweepPoints)
          throw ConfigError(m.path, where, 0, fmt::format("a sweep of {} points, more than the limit of {}", points, kMaxSweepPoints));
      } catch (const ConfigError& e) {
        if (e.file() == m.path) throw;
        throw ConfigError(m.path, where, 0, e.what());
      }
    }
    if (c.kind() == StudyKind::tradeoff) {
      // The front's spec against the problem: the axis key and range, or the objectives and eps; and the
      // optimize: section it re-solves.
      const TradeoffStudy& front = c.tradeoff();
      try {
        const OptimizeSection sec = read_optimize_section(p);
        if (sec.starts && *sec.starts > kMaxStarts)
          throw ConfigError(file, "optimize.starts", 0, fmt::format("{} is more than the limit of {}", *sec.starts, kMaxStarts));
        if (!front.vary.empty()) (void)parse_tradeoff_axis(front.vary, p, where + ".vary");
        else (void)parse_pareto(front.objectives, front.eps, front.points, where + ".objectives", where + ".eps");
      } catch (const ConfigError& e) {
        if (e.file() == m.path) throw;
        throw ConfigError(m.path, e.file().rfind("studies.", 0) == 0 ? e.file() : where + ".problems", 0, e.what());
      }
    }
    if (c.kind() == StudyKind::uncertainty) {
      const auto& u = c.uncertainty();
      if (u.samples > kMaxUncertaintySamples)
        throw ConfigError(m.path, where + ".uncertainty.samples", 0, fmt::format("{} is more than the limit of {}", u.samples, kMaxUncertaintySamples));
      for (const auto& [key, d] : u.distributions) check_distribution(m.path, where + ".uncertainty.distributions." + key, d);
    }
  }
}

}  // namespace screwprop
