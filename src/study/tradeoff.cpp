#include "screwprop/study/tradeoff.hpp"

#include <fmt/format.h>

#include <cmath>

#include "screwprop/config/quantity.hpp"
#include "screwprop/model/keys.hpp"
#include "screwprop/model/units.hpp"

namespace screwprop {

namespace {

// The dimension of any key a front may vary, and whether a factor of the file's value applies to it.
struct AxisKind {
  Dimension dimension;
  bool factor;
};

std::optional<AxisKind> axis_kind(const std::string& key, const Problem& p) {
  if (const KeySpec* k = find_problem_key(key)) return AxisKind{k->dimension, true};
  if (const auto d = optimize_limit_dimension(key)) return AxisKind{*d, false};
  const auto dot = key.find('.');
  if (dot == std::string::npos) return std::nullopt;
  const std::string section = key.substr(0, dot), leaf = key.substr(dot + 1);
  bool substrate = section == "substrate";
  for (const auto& s : p.substrates) substrate = substrate || s.name == section;
  if (!substrate) return std::nullopt;
  for (const auto& k : substrate_keys())
    if (k.key == leaf) return AxisKind{k.dimension, true};
  return std::nullopt;
}

}  // namespace

TradeoffAxis parse_tradeoff_axis(const std::string& text, const Problem& p, const std::string& option) {
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw ConfigError(option, text, 0, "takes KEY=LO:HI:N, e.g. optimize.motor_torque_max=2:6:9 or drive.length=0.8x:1.2x:5");
  TradeoffAxis axis;
  axis.key = text.substr(0, eq);
  const auto kind = axis_kind(axis.key, p);
  if (!kind)
    throw ConfigError(option, axis.key, 0,
                      "is not a numeric problem key, substrate key (substrate.KEY or NAME.KEY) or numeric optimize limit");
  const bool angle = kind->dimension == dim::angle;
  axis.unit = angle ? "deg" : kind->dimension == dim::none ? "-" : si_unit_name(kind->dimension);
  const std::string range = text.substr(eq + 1);
  const auto c1 = range.find(':'), c2 = range.rfind(':');
  if (c1 == std::string::npos || c1 == c2) throw ConfigError(option, axis.key, 0, fmt::format("range '{}' is not LO:HI:N", range));
  const int n = parse_axis_count(range.substr(c2 + 1));
  if (n < 2 || n > 10000) throw ConfigError(option, axis.key, 0, fmt::format("N in '{}' must be a whole number from 2 to 10000", range));
  // A bound: {value, is a factor}.
  auto bound = [&](std::string s) -> std::pair<double, bool> {
    while (!s.empty() && s.back() == ' ') s.pop_back();
    if (is_factor_text(s)) {
      if (!kind->factor) throw ConfigError(option, axis.key, 0, "takes values with units, not a factor of the file's value");
      if (const auto f = parse_factor(s)) return {*f, true};
      throw ConfigError(option, axis.key, 0, fmt::format("'{}' is not a factor of the file's value", s));
    }
    try {
      return {parse_quantity(s, kind->dimension), false};
    } catch (const std::invalid_argument& e) {
      throw ConfigError(option, axis.key, 0, fmt::format("'{}': {}", s, e.what()));
    }
  };
  const auto [lo, lo_factor] = bound(range.substr(0, c1));
  const auto [hi, hi_factor] = bound(range.substr(c1 + 1, c2 - c1 - 1));
  if (lo_factor != hi_factor) throw ConfigError(option, axis.key, 0, "LO and HI must both be factors or both values");
  for (int i = 0; i < n; ++i) {
    const double v = lo + (hi - lo) * i / (n - 1);
    if (lo_factor) {
      axis.settings.push_back(fmt::format("{:.17g}x", v));
    } else {
      axis.settings.push_back(fmt::format("{:.17g}{}", v, angle ? " rad" : ""));
    }
    axis.values.push_back(angle && !lo_factor ? v * kDegreesPerRadian : v);  // shown in deg
  }
  if (lo_factor) axis.unit = "x";  // a factor of each file's own value (substrates may differ)
  return axis;
}

SolverKind tradeoff_solver(const TradeoffRequest& req, const OptimizeSection& section) {
  return req.solver.value_or(section.solver.value_or(kDefaultSolver));
}

std::string binding_constraint(const DesignResult& r) {
  // The equalities (eq 50-51, the tier's balances) are active at every point, and bounds are reported as
  // such: what sets the payload are the active inequality limits.
  std::string out;
  for (const auto& a : r.active)
    if (a.name.find("balance") == std::string::npos && a.name.find("bound)") == std::string::npos)
      out += (out.empty() ? "" : "+") + a.name;
  return out.empty() ? "bounds" : out;
}

std::vector<TradeoffFront> run_tradeoff(const TradeoffRequest& req, const TradeoffAxis& axis,
                                        const std::function<void(std::size_t, std::size_t)>& progress) {
  // Each point is the problem loaded with the axis value as one more --set: every key kind, its units and
  // its checks go through the one reader.
  std::vector<Problem> problems;
  std::vector<OptimizeSection> sections;
  for (const auto& setting : axis.settings) {
    auto sets = req.sets;
    sets.push_back(axis.key + "=" + setting);
    problems.push_back(load_problem(req.problem, sets));
    sections.push_back(read_optimize_section(problems.back()));
  }
  std::vector<std::vector<Substrate>> groups;
  const auto subs = select_substrates(problems.front(), req.substrates);
  if (req.all_terrain) {
    groups.push_back({});
  } else {
    for (const auto& s : subs) groups.push_back({s});
  }
  std::vector<TradeoffFront> fronts;
  const std::size_t total = groups.size() * axis.settings.size();
  std::size_t done = 0;
  for (const auto& group : groups) {
    TradeoffFront front;
    front.label = req.all_terrain ? "all_terrain" : group.front().name;
    front.points.reserve(axis.settings.size());  // `previous` points into it
    const DesignResult* previous = nullptr;
    for (std::size_t i = 0; i < axis.settings.size(); ++i) {
      const Problem& p = problems[i];
      // The point's substrates: the axis may change a substrate key, so they come from this point's problem.
      std::vector<Substrate> here = select_substrates(p, req.all_terrain ? req.substrates : std::vector{front.label});
      const SolverKind solver = tradeoff_solver(req, sections[i]);
      TradeoffPoint pt;
      pt.value = axis.values[i];
      bool solved = false;
      if (previous) {
        // Warm start: the previous optimum's design variables and payload as the starting design.
        Vehicle start = p.vehicle;
        for (const auto& var : sections[i].spec.variables) set_value(start, var.key, get_value(previous->design, var.key));
        start.rover.payload = previous->max_payload;
        try {
          pt.result = optimize_design(start, here, sections[i].spec, solver, req.options);
          solved = pt.result.solve.status == SolveStatus::converged;
          pt.warm = solved;
        } catch (const DesignError&) {
          solved = false;  // the warm start left the model's domain: start from the file's design
        }
      }
      if (!solved) pt.result = optimize_design(p.vehicle, here, sections[i].spec, solver, req.options);
      front.points.push_back(std::move(pt));
      previous = front.points.back().result.solve.status == SolveStatus::converged ? &front.points.back().result : nullptr;
      if (progress) progress(++done, total);
    }
    fronts.push_back(std::move(front));
  }
  return fronts;
}

}  // namespace screwprop
