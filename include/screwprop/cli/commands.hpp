#pragma once
// The subcommands of the `screwprop` program. Each returns the process exit code.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "screwprop/config/optimize_section.hpp"

namespace screwprop::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitNotConverged = 3;
inline constexpr int kExitBatchStopped = 4;  ///< a batch stopped on an error of its own (its output, its threads)
inline constexpr int kExitInterrupted = 130; ///< SIGINT / SIGTERM (128 + SIGINT, the shell's convention)

/// One exit code and what it means: the one table of `--help` and the README (tests/docs checks they agree).
struct ExitCode {
  int code;
  const char* meaning;
};
inline constexpr ExitCode kExitCodes[] = {
    {kExitOk, "success; `check` and `payload` also exit 0 for a design that fails or carries nothing: the verdict "
              "is in the report"},
    {kExitInternal, "internal error (a bug: please report it with the command line)"},
    {kExitBadInput, "bad input: a file, key, value or option is wrong; the message names the file, the key and the line"},
    {kExitNotConverged, "no answer: an optimisation did not converge or is infeasible, a replay's verification failed, "
                        "a batch case or a trade-off point failed"},
    {kExitBatchStopped, "a batch stopped on an error of its own (writing its output, starting its workers); "
                        "--resume finishes it"},
    {kExitInterrupted, "interrupted by SIGINT or SIGTERM; a batch keeps what finished, --resume goes on"},
};

/// PROBLEM [--substrate NAME]... [--set key=value]... [--json]: shared by every subcommand.
struct CommonArgs {
  std::string problem;
  std::vector<std::string> substrates;
  std::vector<std::string> sets;
  bool json = false;
};
void add_common_options(CLI::App& cmd, CommonArgs& args);

/// Every key of every section; `markdown`: as the tables of docs/config.md.
int run_keys(bool markdown = false);
int run_check(const CommonArgs& args);
int run_payload(const CommonArgs& args);

struct TractionArgs {
  std::string out;   ///< folder for traction_<substrate>.csv and traction.json; empty: none
  int points = 101;  ///< samples of the curve over slip [0, 1] (kDefaultTractionPoints)
};
/// The drawbar-pull curve per substrate (docs/traction.md); exit 2 unless model.traction = janosi.
int run_traction(const CommonArgs& args, const TractionArgs& traction);

struct SweepArgs {
  std::string x, y, out;
  int threads = 1;       ///< -j: worker threads of the payload kernel (0: the hardware's)
  bool windows = false;  ///< --windows: the first payload window of every point that fails empty (§9.5)
};
int run_sweep(const CommonArgs& args, const SweepArgs& sweep);

struct OptimizeArgs {
  std::string solver;
  bool all_terrain = false;
  std::string out;
  int starts = 0;  ///< 0: the file's, else 1
  long long seed = -1;
  std::string hessian;  ///< exact | lbfgs; empty: the file's, else exact
};
int run_optimize(const CommonArgs& args, const OptimizeArgs& opt);

/// The solver and its options from the command line, else the file's optimize: section, else the defaults.
SolverKind chosen_solver(const OptimizeSection& section, const OptimizeArgs& opt);
SolveOptions chosen_solve_options(const OptimizeSection& section, const OptimizeArgs& opt);

struct TradeoffArgs {
  OptimizeArgs optimize;  ///< --solver, --all-terrain, --out, --starts, --seed, --hessian as for optimize
  std::string vary;       ///< KEY=LO:HI:N
  std::string objectives; ///< payload,NAME: a Pareto front (instead of --vary)
  std::string eps;        ///< LO:HI:N of epsilon; empty: the default range
  int points = 9;         ///< epsilon values of the default range
};
/// The optimum re-found along one key (docs/optimize.md#trade-off-fronts); exit 3 when a point did not converge.
int run_tradeoff(const CommonArgs& args, const TradeoffArgs& t);

struct ReplayArgs {
  std::string file;
  std::vector<std::string> sets;
  std::string out;
  bool json = false;
};
/// Exit 0 when the verification passed, 3 when it did not.
int run_replay(const ReplayArgs& args);

struct BatchArgs {
  std::string manifest, out = "results/batch", shard;
  int jobs = 1;
  bool resume = false, quiet = false;
  double case_timeout = 3600;          ///< [s]
  std::size_t max_cases = 10'000'000;
};
/// Exit 0 when every case finished well, 3 when a case failed, 130 when interrupted, 4 when the batch
/// stopped on an error of its own (writing its output, starting threads), 2 for bad input.
int run_batch_command(const BatchArgs& args);

struct MergeArgs {
  std::vector<std::string> dirs;
  std::string out;
  bool allow_partial = false;
};
int run_merge(const MergeArgs& args);

struct FitSubstrateArgs {
  std::string sinkage, shear, name, out, json_out;
  std::string weights = "estimated";  ///< estimated | uniform | relative (Bekker fit)
  std::string covariance = "sandwich";  ///< sandwich | classical (standard errors of the nonlinear fits)
  std::string shear_model = "janosi";   ///< janosi | hump | auto (the shear curves' shape)
  std::string strength = "peak";    ///< peak | residual (Mohr-Coulomb points)
  double density = 0;               ///< [kg/m^3], required with --out (not fitted)
  bool json = false;
};
/// Fits the substrate parameters of bevameter tests (docs/config.md "Fitting a substrate"); exit 2 for bad data.
int run_fit_substrate(const FitSubstrateArgs& args);

struct SubstratesArgs {
  std::string dir = "problems/substrates";
  bool json = false;
};
/// Every substrate file of a folder, with its values.
int run_substrates(const SubstratesArgs& args);

}  // namespace screwprop::cli
