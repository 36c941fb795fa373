// screwprop: design optimisation for screw-propelled rovers. A thin layer over the library.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <iostream>

#include "screwprop/batch/batch_runner.hpp"
#include "screwprop/cli/commands.hpp"
#include "screwprop/config/errors.hpp"
#include "screwprop/model/check.hpp"
#include "screwprop/simulate/replay.hpp"
#include "screwprop/version.hpp"

int main(int argc, char** argv) {
  using namespace screwprop::cli;
  CLI::App app{"screwprop: payload, substrate failure and design optimisation for helical-drive rovers"};
  app.set_version_flag("--version", fmt::format("screwprop {} ({})", screwprop::kVersion, screwprop::kGitRevision));
  app.require_subcommand(1);
  std::string footer = "Exit codes:\n";
  for (const auto& e : kExitCodes) footer += fmt::format("  {:>3}  {}\n", e.code, e.meaning);
  app.footer(footer);

  // An empty --out would write into the working folder under a name the user did not give.
  const CLI::Validator non_empty([](std::string& text) { return text.empty() ? std::string("must not be empty") : std::string(); },
                                 "DIR");
  CommonArgs check_args, payload_args, sweep_args;
  SweepArgs sweep;
  auto* check = app.add_subcommand("check", "steady state, stress tensor and failure check at the file's payload");
  add_common_options(*check, check_args);
  auto* payload = app.add_subcommand("payload", "maximum payload per substrate (ok | infeasible | unbounded)");
  add_common_options(*payload, payload_args);
  auto* sw = app.add_subcommand("sweep", "CSV grid of maximum payload over one or two keys, per substrate");
  add_common_options(*sw, sweep_args);
  sw->add_option("--x", sweep.x, "KEY=LO:HI:N; LO/HI with units or as factors of the file's value (0.5x)")->required();
  sw->add_option("--y", sweep.y, "KEY=LO:HI:N; without it the sweep is 1-D over --x");
  sw->add_option("--out", sweep.out, "output folder (one CSV per substrate and sweep.json)")->required()->check(non_empty);
  sw->add_option("-j,--threads", sweep.threads, "worker threads (0: one per core; the CSV is the same)")
      ->check(CLI::Range(0, 1024));
  sw->add_flag("--windows", sweep.windows,
               "add window_min_payload_kg, window_max_payload_kg, limit_below: the first window of payloads that "
               "hold every limit at each point that fails empty (docs/model.md 9.5; slower where many do)");

  CommonArgs traction_args;
  TractionArgs traction;
  auto* tra = app.add_subcommand("traction", "drawbar-pull curve over slip per substrate: pull, torque, tractive efficiency");
  add_common_options(*tra, traction_args);
  tra->add_option("--out", traction.out, "output folder (traction_<substrate>.csv per substrate and traction.json)")
      ->check(non_empty);
  tra->add_option("--points", traction.points, "samples of the curve over slip 0..1 (default 101)")
      ->check(CLI::Range(2, 100000));

  CommonArgs optimize_args;
  OptimizeArgs optimize;
  auto* opt = app.add_subcommand("optimize", "maximise the payload over the drive geometry (Ipopt or NLopt)");
  add_common_options(*opt, optimize_args);
  opt->add_option("--solver", optimize.solver, "ipopt | slsqp | mma | cobyla | isres (default: the file's, else slsqp)");
  opt->add_flag("--all-terrain", optimize.all_terrain, "one design that holds on every selected substrate at once");
  opt->add_option("--out", optimize.out, "folder for the result JSON")->check(non_empty);
  opt->add_option("--starts", optimize.starts, "multi-start: number of starting points (seeded)")->check(CLI::Range(1, 100000));
  opt->add_option("--seed", optimize.seed, "seed of the multi-start points")->check(CLI::Range(0LL, 4294967295LL));
  opt->add_option("--hessian", optimize.hessian, "Ipopt: exact (default: AutoDiff + eigenvalue perturbation) | lbfgs");

  CommonArgs tradeoff_args;
  TradeoffArgs tradeoff;
  auto* tro = app.add_subcommand("tradeoff", "trade-off front: the optimum re-found for each value of one key, "
                                              "or a two-objective Pareto front (--objectives)");
  add_common_options(*tro, tradeoff_args);
  auto* vary = tro->add_option("--vary", tradeoff.vary,
                               "KEY=LO:HI:N: a problem key, substrate.KEY / NAME.KEY, or an optimize limit "
                               "(optimize.motor_torque_max=2:6:9); LO, HI with units or as factors (0.8x)");
  auto* objectives = tro->add_option("--objectives", tradeoff.objectives,
                                     "payload,drive_mass | payload,cost_of_transport: a Pareto front by the epsilon-"
                                     "constraint method, the payload maximised with the second objective <= epsilon");
  tro->add_option("--eps", tradeoff.eps,
                  "LO:HI:N: epsilon's values (kg for drive_mass, bare for cost_of_transport); default: N = --points from "
                  "the second objective's own minimum to its value at the payload optimum")
      ->needs(objectives);
  tro->add_option("--points", tradeoff.points, "epsilon values of the default range (default 9)")
      ->check(CLI::Range(2, 10000))
      ->needs(objectives);
  vary->excludes(objectives);
  tro->add_option("--solver", tradeoff.optimize.solver, "as for optimize");
  tro->add_flag("--all-terrain", tradeoff.optimize.all_terrain, "one front for a design holding on every substrate");
  tro->add_option("--out", tradeoff.optimize.out,
                  "folder for tradeoff.csv and tradeoff.json (pareto.csv and pareto.json with --objectives)")
      ->check(non_empty);
  tro->add_option("--starts", tradeoff.optimize.starts, "multi-start at every point")->check(CLI::Range(1, 100000));
  tro->add_option("--seed", tradeoff.optimize.seed, "seed of the multi-start points")->check(CLI::Range(0LL, 4294967295LL));
  tro->add_option("--hessian", tradeoff.optimize.hessian, "Ipopt: exact | lbfgs");

  ReplayArgs replay;
  auto* rep = app.add_subcommand("replay", "replay a design with the transient planar model and verify it");
  rep->add_option("file", replay.file, "replay file (YAML), e.g. problems/replays/verify_snow_optimum.yaml")->required();
  rep->add_option("--set", replay.sets, "override a replay key (duration=5s) or problem.KEY=VALUE (repeatable)");
  rep->add_option("--out", replay.out, "folder for the time-series CSV and the verification JSON")->check(non_empty);
  rep->add_flag("--json", replay.json, "print the verification as JSON");

  BatchArgs batch;
  auto* bat = app.add_subcommand("batch", "run a manifest of studies in parallel, durably (resume, shards)");
  bat->add_option("manifest", batch.manifest, "batch manifest (YAML)")->required();
  bat->add_option("-j,--jobs", batch.jobs, "worker threads");
  bat->add_option("--out", batch.out, "output folder (journal/, results.csv, timings.csv, provenance.json)")->check(non_empty);
  bat->add_option("--shard", batch.shard, "K/N: run the K-th of N deterministic parts");
  bat->add_flag("--resume", batch.resume, "finish a stopped batch in --out without redoing finished cases");
  bat->add_flag("--quiet", batch.quiet, "no progress and no summary table");
  bat->add_option("--case-timeout", batch.case_timeout, "seconds a case may run before it is abandoned and recorded failed (default 3600)");
  bat->add_option("--max-cases", batch.max_cases, "refuse a manifest that expands to more cases (default 10000000)");
  MergeArgs merge;
  auto* mer = app.add_subcommand("merge", "join shard folders into what one unsharded run gives");
  mer->add_option("dirs", merge.dirs, "batch output folders")->required();
  mer->add_option("--out", merge.out, "merged output folder (new or empty)")->required()->check(non_empty);
  mer->add_flag("--allow-partial", merge.allow_partial, "merge missing or incomplete shards too, with a warning for each");

  FitSubstrateArgs fit;
  auto* fsub = app.add_subcommand("fit-substrate", "Bekker and Janosi-Hanamoto parameters from plate-sinkage and shear tests");
  fsub->add_option("--sinkage", fit.sinkage, "plate-sinkage tests (CSV: [test,] plate_width|plate_radius [unit], sinkage [unit], pressure [unit])");
  fsub->add_option("--shear", fit.shear, "shear tests (CSV: [test,] normal_pressure [unit], displacement [unit], shear_stress [unit])");
  fsub->add_option("--name", fit.name, "name of the substrate")->required();
  fsub->add_option("--out", fit.out, "write a substrate file (YAML); needs --shear and --density")->check(non_empty);
  fsub->add_option("--density", fit.density, "bulk density [kg/m^3] for the substrate file (not fitted)")->check(CLI::PositiveNumber);
  fsub->add_option("--weights", fit.weights,
                   "Bekker fit: estimated (the spread sd^2 = a + b p^2 from a first fit's residuals, default) | uniform "
                   "(same sd for every pressure) | relative (sd proportional to p)")
      ->check(CLI::IsMember({"estimated", "uniform", "relative"}));
  fsub->add_option("--covariance", fit.covariance,
                   "standard errors of the Bekker and Janosi fits: sandwich (HC3, right whatever the readings' spread, "
                   "default) | classical (s^2 (J^T W J)^-1, right only when the weights match the spread)")
      ->check(CLI::IsMember({"sandwich", "classical"}));
  fsub->add_option("--shear-model", fit.shear_model,
                   "shear curves: janosi (tau_max (1 - e^-j/K), default) | hump (Wong's type B: a peak at K_w and a "
                   "fall to K_r of it) | auto (the lower AIC, by more than 10, decides)")
      ->check(CLI::IsMember({"janosi", "hump", "auto"}));
  fsub->add_option("--strength", fit.strength, "Mohr-Coulomb points: peak (largest shear stress of a test, default) | residual (last)")
      ->check(CLI::IsMember({"peak", "residual"}));
  fsub->add_option("--json-out", fit.json_out, "also write the --json answer to this file (for scripts/plot_substrate_fit.py)")
      ->check(non_empty);
  fsub->add_flag("--json", fit.json, "print one JSON object (the data, the fits, their residuals)");
  SubstratesArgs subs;
  auto* sublist = app.add_subcommand("substrates", "list every substrate file of a folder with its values");
  sublist->add_option("dir", subs.dir, "folder (default problems/substrates)");
  sublist->add_flag("--json", subs.json, "print one JSON object");

  auto* keys = app.add_subcommand("keys", "list every key of problem and substrate files, with units and options");
  bool keys_markdown = false;
  keys->add_flag("--markdown", keys_markdown, "print the tables in Markdown (as docs/config.md holds them)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }
  try {
    if (*keys) return run_keys(keys_markdown);
    if (*fsub) return run_fit_substrate(fit);
    if (*sublist) return run_substrates(subs);
    if (*opt) return run_optimize(optimize_args, optimize);
    if (*tro) return run_tradeoff(tradeoff_args, tradeoff);
    if (*rep) return run_replay(replay);
    if (*bat) return run_batch_command(batch);
    if (*mer) return run_merge(merge);
    if (*check) return run_check(check_args);
    if (*payload) return run_payload(payload_args);
    if (*sw) return run_sweep(sweep_args, sweep);
    if (*tra) return run_traction(traction_args, traction);
  } catch (const screwprop::ConfigError& e) {
    std::cerr << "screwprop: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const screwprop::BatchOutputError& e) {
    std::cerr << "screwprop: error: " << e.what() << "\n";
    return kExitBatchStopped;
  } catch (const screwprop::DesignError& e) {
    std::cerr << "screwprop: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const screwprop::IntegrationError& e) {
    std::cerr << "screwprop: replay failed: " << e.what() << "\n";
    return kExitNotConverged;
  } catch (const std::exception& e) {
    std::cerr << "screwprop: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  return kExitInternal;
}
