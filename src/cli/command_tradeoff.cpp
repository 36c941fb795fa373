// `screwprop tradeoff`: a trade-off front, the optimum re-found for each value of one key.
#include <fmt/format.h>

#include <unistd.h>

#include <filesystem>
#include <functional>
#include <iostream>

#include "screwprop/cli/commands.hpp"
#include "screwprop/io/atomic_file.hpp"
#include "screwprop/model/units.hpp"
#include "screwprop/report/json.hpp"
#include "screwprop/report/table.hpp"
#include "screwprop/study/tradeoff.hpp"

namespace screwprop::cli {

namespace {

// The request of the command line: its problem, overrides, substrates, solver and options.
TradeoffRequest request_of(const CommonArgs& args, const TradeoffArgs& t, const Problem& p, const OptimizeSection& section) {
  TradeoffRequest req;
  req.problem = args.problem;
  req.sets = args.sets;
  req.substrates = args.substrates;
  req.all_terrain = t.optimize.all_terrain;
  req.solver = chosen_solver(section, t.optimize);
  req.options = chosen_solve_options(section, t.optimize);
  (void)select_substrates(p, args.substrates);  // an unknown --substrate fails before any solve
  return req;
}

// Progress on stderr: a line rewritten in place on a terminal, every tenth point otherwise.
std::function<void(std::size_t, std::size_t)> progress_of(const CommonArgs& args) {
  return [&args](std::size_t done, std::size_t total) {
    if (!args.json && (isatty(2) ? true : done == total || done % 10 == 0))
      std::cerr << fmt::format("{}tradeoff: {} of {} optima", isatty(2) ? "\r" : "", done, total)
                << (done == total || !isatty(2) ? "\n" : "");
  };
}

int run_pareto_front(const CommonArgs& args, const TradeoffArgs& t) {
  const Problem p = load_problem(args.problem, args.sets);
  const OptimizeSection section = read_optimize_section(p);
  const ParetoSpec spec = parse_pareto(t.objectives, t.eps, t.points, "--objectives", "--eps");
  const TradeoffRequest req = request_of(args, t, p, section);
  const auto fronts = run_pareto(req, spec, progress_of(args));
  const std::string name = objective_name(spec.objective), unit = objective_unit(spec.objective);
  nlohmann::json out = envelope("tradeoff", p, p.vehicle, args.sets);
  out["objectives"] = {"payload", name};
  out["objective"] = {{"name", name}, {"unit", unit}, {"sense", "minimise"}, {"epsilon_row", name + "_max"}};
  out["solver"] = std::string(solver_info(*req.solver).name);
  put_optimize_setup(out, section.spec, req.all_terrain);  // the file's set-up (a varied limit: the axis)
  bool all_converged = true;
  for (const auto& f : fronts) {
    nlohmann::json jf{{"label", f.label}};
    if (f.payload_optimum) {
      jf["payload_optimum"] = {{"max_payload_kg", f.payload_optimum->max_payload},
                               {name, objective_value(*f.payload_optimum, spec.objective)}};
      jf["objective_minimum"] = {{"max_payload_kg", f.objective_optimum->max_payload},
                                 {name, objective_value(*f.objective_optimum, spec.objective)}};
    }
    for (const auto& pt : f.points) {
      const bool ok = pt.result.solve.status == SolveStatus::converged;
      nlohmann::json j = to_json(pt.result, f.label);
      j["epsilon"] = pt.epsilon;
      j[name] = ok ? nlohmann::json(pt.objective) : nlohmann::json();
      j["dominated"] = pt.dominated;
      j["warm_start"] = pt.warm;
      j["binding"] = ok ? binding_constraint(pt.result) : "";
      jf["points"].push_back(j);
      all_converged = all_converged && ok;
    }
    out["fronts"].push_back(jf);
  }
  if (!t.optimize.out.empty()) {
    const std::filesystem::path dir(t.optimize.out);
    write_file_atomic((dir / "pareto.csv").string(), pareto_csv(spec.objective, fronts, section.spec.variables));
    write_file_atomic((dir / "pareto.json").string(), out.dump(2) + "\n");
  }
  if (args.json) {
    std::cout << out.dump(2) << "\n";
    return all_converged ? kExitOk : kExitNotConverged;
  }
  const std::string u = unit == "-" ? "" : " [" + unit + "]";
  Table tab({"front", "epsilon" + u, "status", "payload [kg]", name + u, "binding", "dominated", "warm"});
  for (const auto& f : fronts)
    for (const auto& pt : f.points) {
      const bool ok = pt.result.solve.status == SolveStatus::converged;
      tab.add({f.label, num(pt.epsilon, 6), std::string(status_name(pt.result.solve.status)), ok ? num(pt.result.max_payload, 7) : "-",
               ok ? num(pt.objective, 6) : "-", ok ? binding_constraint(pt.result) : "-", ok && pt.dominated ? "yes" : "no",
               pt.warm ? "yes" : "no"});
    }
  std::cout << fmt::format("{}: Pareto front of payload and {} ({})\n", p.name, name, solver_info(*req.solver).name) << tab.str();
  return all_converged ? kExitOk : kExitNotConverged;
}

}  // namespace

int run_tradeoff(const CommonArgs& args, const TradeoffArgs& t) {
  if (t.vary.empty() == t.objectives.empty())
    throw ConfigError("--vary", t.vary, 0, "tradeoff takes one of --vary KEY=LO:HI:N and --objectives payload,NAME");
  if (!t.objectives.empty()) return run_pareto_front(args, t);
  const Problem p = load_problem(args.problem, args.sets);
  const OptimizeSection section = read_optimize_section(p);
  const TradeoffAxis axis = parse_tradeoff_axis(t.vary, p, "--vary");
  const TradeoffRequest req = request_of(args, t, p, section);
  const auto fronts = run_tradeoff(req, axis, progress_of(args));

  nlohmann::json out = envelope("tradeoff", p, p.vehicle, args.sets);
  out["axis"] = {{"key", axis.key}, {"unit", axis.unit}, {"values", axis.values}};
  out["solver"] = std::string(solver_info(*req.solver).name);
  put_optimize_setup(out, section.spec, req.all_terrain);  // the file's set-up (a varied limit: the axis)
  bool all_converged = true;
  for (const auto& f : fronts) {
    nlohmann::json jf{{"label", f.label}};
    for (const auto& pt : f.points) {
      nlohmann::json j = to_json(pt.result, f.label);
      j["axis_value"] = pt.value;
      j["warm_start"] = pt.warm;
      j["binding"] = pt.result.solve.status == SolveStatus::converged ? binding_constraint(pt.result) : "";
      jf["points"].push_back(j);
      all_converged = all_converged && pt.result.solve.status == SolveStatus::converged;
    }
    out["fronts"].push_back(jf);
  }
  if (!t.optimize.out.empty()) {
    const std::filesystem::path dir(t.optimize.out);
    write_file_atomic((dir / "tradeoff.csv").string(), tradeoff_csv(axis, fronts, section.spec.variables));
    write_file_atomic((dir / "tradeoff.json").string(), out.dump(2) + "\n");
  }
  if (args.json) {
    std::cout << out.dump(2) << "\n";
    return all_converged ? kExitOk : kExitNotConverged;
  }
  Table tab({"front", axis.key + (axis.unit == "-" ? "" : " [" + axis.unit + "]"), "status", "payload [kg]", "binding",
             "warm"});
  for (const auto& f : fronts)
    for (const auto& pt : f.points) {
      const bool ok = pt.result.solve.status == SolveStatus::converged;
      tab.add({f.label, num(pt.value, 6), std::string(status_name(pt.result.solve.status)),
               ok ? num(pt.result.max_payload, 7) : "-", ok ? binding_constraint(pt.result) : "-", pt.warm ? "yes" : "no"});
    }
  std::cout << fmt::format("{}: trade-off front over {} ({})\n", p.name, axis.key, solver_info(*req.solver).name) << tab.str();
  return all_converged ? kExitOk : kExitNotConverged;
}

}  // namespace screwprop::cli
