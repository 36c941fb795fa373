// `screwprop optimize`: maximum payload over the drive geometry, per substrate or all-terrain.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <numbers>

#include "screwprop/cli/commands.hpp"
#include "screwprop/report/json.hpp"
#include "screwprop/report/table.hpp"
#include "screwprop/config/distribution.hpp"
#include "screwprop/config/optimize_section.hpp"
#include "screwprop/io/atomic_file.hpp"
#include "screwprop/optimize/design_optimizer.hpp"
#include "screwprop/model/units.hpp"

namespace screwprop::cli {


SolverKind chosen_solver(const OptimizeSection& section, const OptimizeArgs& opt) {
  if (opt.solver.empty()) return section.solver.value_or(kDefaultSolver);
  const auto k = parse_solver(opt.solver);
  if (!k) throw ConfigError("--solver", "--solver", 0, fmt::format("'{}' is not one of {}", opt.solver, solver_names()));
  return *k;
}

SolveOptions chosen_solve_options(const OptimizeSection& section, const OptimizeArgs& opt) {
  SolveOptions so;
  so.starts = opt.starts > 0 ? opt.starts : section.starts.value_or(1);
  so.seed = opt.seed >= 0 ? static_cast<unsigned>(opt.seed) : section.seed.value_or(1u);
  if (!opt.hessian.empty() && opt.hessian != "exact" && opt.hessian != "lbfgs")
    throw ConfigError("--hessian", "--hessian", 0, fmt::format("'{}' is not one of exact | lbfgs", opt.hessian));
  so.exact_hessian = opt.hessian.empty() ? section.exact_hessian.value_or(true) : opt.hessian == "exact";
  return so;
}

int run_optimize(const CommonArgs& args, const OptimizeArgs& opt) {
  const Problem p = load_problem(args.problem, args.sets);
  const OptimizeSection section = read_optimize_section(p);
  const SolverKind solver = chosen_solver(section, opt);
  const SolveOptions so = chosen_solve_options(section, opt);
  const auto subs = select_substrates(p, args.substrates);

  std::vector<std::pair<std::string, DesignResult>> results;
  if (opt.all_terrain) {
    std::string label = "all_terrain";
    results.emplace_back(label, optimize_design(p.vehicle, subs, section.spec, solver, so));
  } else {
    for (const auto& s : subs) {
      if (!args.json) std::cerr << fmt::format("optimize: {} with {} ...\n", s.name, solver_info(solver).name);
      results.emplace_back(s.name, optimize_design(p.vehicle, {s}, section.spec, solver, so));
    }
  }
  auto out = envelope("optimize", p, p.vehicle, args.sets);
  put_optimize_setup(out, section.spec, opt.all_terrain);
  bool all_converged = true;
  for (const auto& [label, r] : results) {
    out["results"].push_back(to_json(r, label));
    all_converged = all_converged && r.solve.status == SolveStatus::converged;
  }
  if (!opt.out.empty())
    write_file_atomic((std::filesystem::path(opt.out) / (opt.all_terrain ? "optimize_all_terrain.json" : "optimize.json")).string(),
                      out.dump(2) + "\n");
  if (args.json) {
    std::cout << out.dump(2) << "\n";
  } else {
    Table t({"substrate", "status", "payload [kg]", "D [mm]", "h [mm]", "phi [deg]", "P [mm]", "m_HD [kg]", "tau [N m]",
             "max U", "iter", "evals", "ms"});
    for (const auto& [label, r] : results) {
      double umax = 0;
      for (double u : r.utilization) umax = std::max(umax, u);
      const Drive& d = r.design.drive;
      const bool converged = r.solve.status == SolveStatus::converged;
      t.add({label, std::string(status_name(r.solve.status)), converged ? num(r.max_payload, 7) : std::string("-"), num(d.ballast_diameter * 1e3, 5),
             num(d.blade_height * 1e3, 5), num(d.pitch_angle * kDegreesPerRadian, 4), num(d.pitch_length * 1e3, 5), num(r.drive_mass, 4),
             num(r.motor_torque, 4), num(umax, 6), std::to_string(r.solve.iterations), std::to_string(r.solve.evaluations),
             num(r.solve.seconds * 1e3, 3)});
    }
    const auto& rel = section.spec.reliability;
    std::cout << fmt::format("{}: maximum payload over the drive geometry ({}, SF = {}{})\n", p.name,
                             solver_info(solver).name, section.spec.safety_factor,
                             rel ? fmt::format(", P(SF U <= 1) >= {} over {} {} draws", rel->target, rel->samples,
                                               option_name(rel->sampling))
                                 : std::string())
              << t.str();
    for (const auto& [label, r] : results) {
      if (r.solve.status != SolveStatus::converged) {
        std::cout << fmt::format("  {}: {}\n", label, r.solve.message);
        continue;
      }
      std::string act;
      for (const auto& a : r.active) act += (act.empty() ? "" : ", ") + a.name;
      std::cout << fmt::format("  {}: active: {}\n", label, act);
      std::string sens;
      for (std::size_t k = 0; k < r.sensitivities.size() && k < 4; ++k)
        sens += fmt::format("{}{} {:+.3g}", k ? ", " : "", r.sensitivities[k].parameter, r.sensitivities[k].elasticity);
      std::cout << fmt::format("  {}: largest elasticities: {}\n", label, sens);
      for (const auto& x : r.reliability)
        std::cout << fmt::format("  {}: reliability on {}: target {:.4g}; fixed sample ({} draws, {}) {:.4f} +- {:.4f}; fresh Monte Carlo "
                                 "({} draws) {:.4f} +- {:.4f}, {}; nominal U = {:.4f}\n",
                                 label, x.substrate, x.target, x.samples, x.sampling, x.sample_reliability, x.sample_standard_error,
                                 x.fresh_samples, x.fresh_reliability, x.fresh_standard_error,
                                 x.active ? (x.within_sampling_error ? "on the target to the sampling error" : "NOT on the target to the sampling error")
                                          : (x.within_sampling_error ? "row inactive, target reached" : "row inactive, target NOT reached"),
                                 x.nominal_utilization);
    }
  }
  return all_converged ? kExitOk : kExitNotConverged;
}

}  // namespace screwprop::cli
