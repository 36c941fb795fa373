#include "screwprop/study/tradeoff.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>
#include <tuple>

#include "screwprop/config/numeric_keys.hpp"
#include "screwprop/config/quantity.hpp"
#include "screwprop/model/check.hpp"
#include "screwprop/model/keys.hpp"
#include "screwprop/model/units.hpp"

namespace screwprop {

namespace {

// The dimension of any key a front may vary, and whether a factor of the file's value applies to it.
std::optional<NumericKey> axis_kind(const std::string& key, const Problem& p) {
  std::vector<std::string> names;
  for (const auto& s : p.substrates) names.push_back(s.name);
  return numeric_key(key, &names);
}

// One point of a front: from the previous point's optimum when there is one (its design variables and payload
// as the start), else, or when that start fails, from the file's design. `warm` says which.
DesignResult solve_point(const Vehicle& file, const std::vector<Substrate>& here, const OptimizeSpec& spec,
                         SolverKind solver, const SolveOptions& options, const DesignResult* previous, bool& warm) {
  warm = false;
  if (previous) {
    Vehicle start = file;
    for (const auto& var : spec.variables) set_value(start, var.key, get_value(previous->design, var.key));
    start.rover.payload = previous->max_payload;
    try {
      DesignResult r = optimize_design(start, here, spec, solver, options);
      if (r.solve.status == SolveStatus::converged) {
        warm = true;
        return r;
      }
    } catch (const DesignError&) {
      // the warm start left the model's domain: start from the file's design
    }
  }
  return optimize_design(file, here, spec, solver, options);
}

std::vector<std::vector<Substrate>> substrate_groups(const Problem& p, const TradeoffRequest& req) {
  std::vector<std::vector<Substrate>> groups;
  if (req.all_terrain) return {select_substrates(p, req.substrates)};
  for (const auto& s : select_substrates(p, req.substrates)) groups.push_back({s});
  return groups;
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
  // The equalities (eq 50-51, the tier's Bekker and Janosi balances) are active at every point, and bounds are
  // reported as such: what sets the payload are the active inequality limits (the kind the active set gave).
  std::string out;
  for (const auto& a : r.active)
    if (a.kind == ActiveConstraint::Kind::inequality) out += (out.empty() ? "" : "+") + a.name;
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
  const auto groups = substrate_groups(problems.front(), req);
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
      TradeoffPoint pt;
      pt.value = axis.values[i];
      pt.result = solve_point(p.vehicle, here, sections[i].spec, tradeoff_solver(req, sections[i]), req.options, previous, pt.warm);
      front.points.push_back(std::move(pt));
      previous = front.points.back().result.solve.status == SolveStatus::converged ? &front.points.back().result : nullptr;
      if (progress) progress(++done, total);
    }
    fronts.push_back(std::move(front));
  }
  return fronts;
}

DesignObjective parse_objectives(const std::string& text, const std::string& option) {
  for (const DesignObjective o : {DesignObjective::cost_of_transport, DesignObjective::drive_mass})
    if (text == "payload," + objective_name(o)) return o;
  throw ConfigError(option, text, 0, "takes payload,cost_of_transport or payload,drive_mass (the payload, maximised, "
                                     "and a second objective, minimised)");
}

ParetoSpec parse_pareto(const std::string& objectives, const std::string& eps, int points,
                        const std::string& objectives_option, const std::string& eps_option) {
  ParetoSpec spec;
  spec.objective = parse_objectives(objectives, objectives_option);
  spec.points = points;
  if (points < 2 || points > 10000) {
    // --objectives goes with --points, a manifest's studies.S.objectives with studies.S.points.
    const std::string points_option = objectives_option.substr(0, objectives_option.rfind("objectives")) + "points";
    throw ConfigError(points_option, std::to_string(points), 0, "the number of points must be from 2 to 10000");
  }
  if (eps.empty()) return spec;
  const auto c1 = eps.find(':'), c2 = eps.rfind(':');
  if (c1 == std::string::npos || c1 == c2) throw ConfigError(eps_option, eps, 0, "is not LO:HI:N");
  spec.points = parse_axis_count(eps.substr(c2 + 1));
  if (spec.points < 2 || spec.points > 10000) throw ConfigError(eps_option, eps, 0, "N must be a whole number from 2 to 10000");
  const Dimension d = spec.objective == DesignObjective::drive_mass ? dim::mass : dim::none;
  auto bound = [&](const std::string& text) {
    try {
      return parse_quantity(text, d);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(eps_option, eps, 0, fmt::format("'{}': {}", text, e.what()));
    }
  };
  const double lo = bound(eps.substr(0, c1)), hi = bound(eps.substr(c1 + 1, c2 - c1 - 1));
  if (!(lo > 0 && hi > lo)) throw ConfigError(eps_option, eps, 0, "needs 0 < LO < HI");
  spec.eps = std::pair{lo, hi};
  return spec;
}

std::string objective_name(DesignObjective o) {
  switch (o) {
    case DesignObjective::payload: return "payload";
    case DesignObjective::cost_of_transport: return "cost_of_transport";
    case DesignObjective::drive_mass: return "drive_mass";
  }
  return "";
}

std::string objective_unit(DesignObjective o) {
  return o == DesignObjective::cost_of_transport ? "-" : "kg";
}

double objective_value(const DesignResult& r, DesignObjective o) {
  switch (o) {
    case DesignObjective::payload: return r.max_payload;
    case DesignObjective::drive_mass: return r.drive_mass;
    case DesignObjective::cost_of_transport: {
      // The model's own check at the design (docs/model.md: 2 tau omega / (m g v)), largest over the substrates.
      double most = 0;
      for (const auto& s : r.substrates) {
        const CheckResult c = check_design(r.design, s);
        most = std::max(most, c.steady.cost_of_transport);
      }
      return most;
    }
  }
  return 0;
}

std::vector<ParetoFront> run_pareto(const TradeoffRequest& req, const ParetoSpec& spec,
                                    const std::function<void(std::size_t, std::size_t)>& progress) {
  const Problem p = load_problem(req.problem, req.sets);
  const OptimizeSection section = read_optimize_section(p);
  const SolverKind solver = tradeoff_solver(req, section);
  if (spec.points < 2 || spec.points > 10000) throw std::invalid_argument("run_pareto: points must be from 2 to 10000");
  const auto groups = substrate_groups(p, req);
  const std::size_t ends = spec.eps ? 0 : 2, total = groups.size() * (spec.points + ends);
  std::size_t done = 0;
  auto step = [&] {
    if (progress) progress(++done, total);
  };
  // epsilon on the spec: the one limit of the second objective.
  auto bounded = [&](double eps) {
    OptimizeSpec s = section.spec;
    (spec.objective == DesignObjective::drive_mass ? s.drive_mass_max : s.cost_of_transport_max) = eps;
    return s;
  };
  std::vector<ParetoFront> fronts;
  for (const auto& group : groups) {
    ParetoFront front;
    front.label = req.all_terrain ? "all_terrain" : group.front().name;
    double lo = 0, hi = 0;
    if (spec.eps) {
      std::tie(lo, hi) = *spec.eps;
    } else {
      // The two ends: objective2 at the payload optimum, and objective2's own minimum (payload free in its bounds).
      front.payload_optimum = optimize_design(p.vehicle, group, section.spec, solver, req.options);
      step();
      OptimizeSpec own = section.spec;
      own.objective = spec.objective;
      front.objective_optimum = optimize_design(p.vehicle, group, own, solver, req.options);
      step();
      for (const auto* end : {&*front.payload_optimum, &*front.objective_optimum})
        if (end->solve.status != SolveStatus::converged)
          throw ConfigError("--objectives", "payload," + objective_name(spec.objective), 0,
                            fmt::format("the front's end at {} on {} did not converge ({}): give its range with --eps LO:HI:N",
                                        end == &*front.payload_optimum ? "the payload optimum" : "the " + objective_name(spec.objective) + " minimum",
                                        front.label, end->solve.message));
      const double most = objective_value(*front.payload_optimum, spec.objective);
      const double least = objective_value(*front.objective_optimum, spec.objective);
      // The ends sit kParetoEndOffset of the range inside the minimum and outside the payload optimum's value:
      // at the minimum itself only the minimising designs are feasible, and at the payload optimum's value the
      // bound is active with a zero multiplier; at both the multipliers are not defined and no KKT check of
      // the answer can pass.
      if (!(most - least > 1e-6 * std::max(std::abs(most), 1e-12)))
        throw ConfigError("--objectives", "payload," + objective_name(spec.objective), 0,
                          fmt::format("no front to draw on {}: {} is {:.6g} at the payload optimum and at its own minimum "
                                      "(a fixed drive.mass_model, or no design variable it depends on)",
                                      front.label, objective_name(spec.objective), most));
      lo = least + kParetoEndOffset * (most - least);
      hi = most + kParetoEndOffset * (most - least);
    }
    front.points.reserve(spec.points);  // `previous` points into it
    const DesignResult* previous = nullptr;
    for (int i = 0; i < spec.points; ++i) {
      ParetoPoint pt;
      pt.epsilon = lo + (hi - lo) * i / (spec.points - 1);
      pt.result = solve_point(p.vehicle, group, bounded(pt.epsilon), solver, req.options, previous, pt.warm);
      const bool ok = pt.result.solve.status == SolveStatus::converged;
      pt.objective = ok ? objective_value(pt.result, spec.objective) : 0.0;
      front.points.push_back(std::move(pt));
      previous = ok ? &front.points.back().result : nullptr;
      step();
    }
    // Dominance among the converged points, to 1e-6 of each objective's size (a flat stretch is not dominated).
    auto ok = [](const ParetoPoint& q) { return q.result.solve.status == SolveStatus::converged; };
    for (auto& a : front.points) {
      if (!ok(a)) continue;
      for (const auto& b : front.points) {
        if (&a == &b || !ok(b)) continue;
        const double tm = 1e-6 * std::max({1.0, std::abs(a.result.max_payload), std::abs(b.result.max_payload)});
        const double to = 1e-6 * std::max({1e-12, std::abs(a.objective), std::abs(b.objective)});
        const bool no_worse = b.result.max_payload >= a.result.max_payload - tm && b.objective <= a.objective + to;
        const bool better = b.result.max_payload > a.result.max_payload + tm || b.objective < a.objective - to;
        if (no_worse && better) a.dominated = true;
      }
    }
    fronts.push_back(std::move(front));
  }
  return fronts;
}

namespace {

// A variable's value in the unit its column names: mm for lengths, deg for angles.
double shown(const std::string& key, double si) {
  const KeySpec* k = find_problem_key(key);
  return k && k->dimension == dim::angle ? si * kDegreesPerRadian : si;
}
std::string column_unit(const std::string& key) {
  const KeySpec* k = find_problem_key(key);
  if (!k) return "";
  if (k->dimension == dim::angle) return "_deg";
  if (k->dimension == dim::length) return "_m";
  if (k->dimension == dim::mass) return "_kg";
  return "";
}
std::string axis_column(const TradeoffAxis& a) {
  if (a.unit == "x") return a.key + "_factor";
  if (a.unit == "-") return a.key;
  std::string u;  // "N m" -> nm, "kg/m^3" -> kg_m3, "m/s" -> m_s: the JSON fields' spelling
  for (char c : a.unit)
    if (c == '/') u += '_';
    else if (std::isalnum(static_cast<unsigned char>(c))) u += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return a.key + "_" + u;
}

}  // namespace

std::string tradeoff_csv(const TradeoffAxis& axis, const std::vector<TradeoffFront>& fronts,
                      const std::vector<DesignVariable>& variables) {
  std::string out = fmt::format("front,{},status,max_payload_kg", axis_column(axis));
  for (const auto& v : variables) out += "," + v.key + column_unit(v.key);
  out += ",motor_torque_nm,drive_mass_kg,binding,active,warm_start,iterations\n";
  for (const auto& f : fronts) {
    for (const auto& pt : f.points) {
      const DesignResult& r = pt.result;
      const bool ok = r.solve.status == SolveStatus::converged;
      out += fmt::format("{},{:.17g},{},{}", f.label, pt.value, status_name(r.solve.status),
                         ok ? fmt::format("{:.17g}", r.max_payload) : "");
      for (const auto& v : variables)
        out += ok ? fmt::format(",{:.17g}", shown(v.key, get_value(r.design, v.key))) : std::string(",");
      std::string active;
      for (const auto& a : r.active) active += (active.empty() ? "" : ";") + a.name;
      out += fmt::format(",{},{},{},{},{},{}\n", ok ? fmt::format("{:.17g}", r.motor_torque) : "",
                         ok ? fmt::format("{:.17g}", r.drive_mass) : "", ok ? binding_constraint(r) : "", active,
                         pt.warm ? "true" : "false", r.solve.iterations);
    }
  }
  return out;
}

std::string pareto_csv(DesignObjective objective, const std::vector<ParetoFront>& fronts,
                       const std::vector<DesignVariable>& variables) {
  const std::string unit = objective == DesignObjective::drive_mass ? "_kg" : "";
  std::string out = fmt::format("front,epsilon{},status,max_payload_kg,{}{},dominated,binding,epsilon_binds",
                                unit, objective_name(objective), unit);
  for (const auto& v : variables) out += "," + v.key + column_unit(v.key);
  out += ",motor_torque_nm,drive_mass_kg,cost_of_transport,warm_start,iterations\n";
  const std::string eps_row = objective_name(objective) + "_max";
  for (const auto& f : fronts) {
    for (const auto& pt : f.points) {
      const DesignResult& r = pt.result;
      const bool ok = r.solve.status == SolveStatus::converged;
      auto value = [&](double x) { return ok ? fmt::format("{:.17g}", x) : std::string(); };
      const std::string binding = ok ? binding_constraint(r) : "";
      const bool binds = ok && binding.find(eps_row) != std::string::npos;
      out += fmt::format("{},{:.17g},{},{},{},{},{},{}", f.label, pt.epsilon, status_name(r.solve.status), value(r.max_payload),
                         value(pt.objective), ok ? (pt.dominated ? "true" : "false") : "", binding, ok ? (binds ? "true" : "false") : "");
      for (const auto& v : variables) out += "," + value(shown(v.key, get_value(r.design, v.key)));
      out += fmt::format(",{},{},{},{},{}\n", value(r.motor_torque), value(r.drive_mass),
                         value(ok ? objective_value(r, DesignObjective::cost_of_transport) : 0.0), pt.warm ? "true" : "false",
                         r.solve.iterations);
    }
  }
  return out;
}

}  // namespace screwprop
