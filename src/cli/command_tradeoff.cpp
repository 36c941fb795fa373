// `screwprop tradeoff`: a trade-off front, the optimum re-found for each value of one key.
#include <fmt/format.h>

#include <unistd.h>

#include <cctype>
#include <filesystem>
#include <iostream>

#include "screwprop/cli/commands.hpp"
#include "screwprop/io/atomic_file.hpp"
#include "screwprop/model/units.hpp"
#include "screwprop/report/json.hpp"
#include "screwprop/report/table.hpp"
#include "screwprop/study/tradeoff.hpp"

namespace screwprop::cli {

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

std::string front_csv(const TradeoffAxis& axis, const std::vector<TradeoffFront>& fronts,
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

}  // namespace

int run_tradeoff(const CommonArgs& args, const TradeoffArgs& t) {
  const Problem p = load_problem(args.problem, args.sets);
  const OptimizeSection section = read_optimize_section(p);
  const TradeoffAxis axis = parse_tradeoff_axis(t.vary, p, "--vary");
  TradeoffRequest req;
  req.problem = args.problem;
  req.sets = args.sets;
  req.substrates = args.substrates;
  req.all_terrain = t.optimize.all_terrain;
  req.solver = chosen_solver(section, t.optimize);
  req.options = chosen_solve_options(section, t.optimize);
  (void)select_substrates(p, args.substrates);  // an unknown --substrate fails before any solve
  const auto fronts = run_tradeoff(req, axis, [&](std::size_t done, std::size_t total) {
    if (!args.json && (isatty(2) ? true : done == total || done % 10 == 0))
      std::cerr << fmt::format("{}tradeoff: {} of {} optima", isatty(2) ? "\r" : "", done, total)
                << (done == total || !isatty(2) ? "\n" : "");
  });

  nlohmann::json out = envelope("tradeoff", p, p.vehicle, args.sets);
  out["axis"] = {{"key", axis.key}, {"unit", axis.unit}, {"values", axis.values}};
  out["solver"] = std::string(solver_info(*req.solver).name);
  out["all_terrain"] = req.all_terrain;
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
    write_file_atomic((dir / "tradeoff.csv").string(), front_csv(axis, fronts, section.spec.variables));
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
