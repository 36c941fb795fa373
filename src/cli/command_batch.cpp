// `screwprop batch` and `screwprop merge`.
#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <sstream>
#include <filesystem>

#include "screwprop/batch/batch_runner.hpp"
#include "screwprop/cli/commands.hpp"
#include "screwprop/config/errors.hpp"
#include "screwprop/report/table.hpp"

namespace screwprop::cli {
namespace fs = std::filesystem;

namespace {
// The summary table: per study its counts and, for studies of up to 24 cases, every case.
void print_summary(const std::vector<SummaryLine>& lines) {
  Table t({"study", "kind", "file", "substrate", "solver", "parameters", "status", "output", "value"});
  for (const auto& l : lines)
    t.add({l.study, l.kind, l.file, l.substrate, l.solver, l.parameters.size() > 40 ? l.parameters.substr(0, 37) + "..." : l.parameters,
           l.status, l.output, l.value});
  std::cout << t.str();
}
}  // namespace

int run_batch_command(const BatchArgs& a) {
  if (a.max_cases < 1) throw ConfigError("--max-cases", "--max-cases", 0, "needs at least 1");
  if (!(a.case_timeout > 0 && a.case_timeout <= 1e7))
    throw ConfigError("--case-timeout", "--case-timeout", 0, fmt::format("{} s: give a limit in (0, 1e7] s", a.case_timeout));
  if (a.jobs < 1 || a.jobs > kMaxJobs) throw ConfigError("-j", "-j", 0, fmt::format("{} jobs: give 1 to {}", a.jobs, kMaxJobs));
  BatchOptions o;
  o.jobs = a.jobs;
  o.out = a.out;
  o.resume = a.resume;
  o.quiet = a.quiet;
  o.case_timeout = a.case_timeout;
  o.max_cases = a.max_cases;
  if (!a.shard.empty()) {
    int k = 0, n = 0;
    char slash = 0;
    std::istringstream in(a.shard);
    if (!(in >> k >> slash >> n) || slash != '/' || !in.eof() || n < 1 || k < 1 || k > n)
      throw ConfigError("--shard", "--shard", 0, fmt::format("'{}' is not K/N with 1 <= K <= N", a.shard));
    o.shard_index = k;
    o.shard_count = n;
  }
  const Manifest m = prepare_manifest(a.manifest, ManifestLimits{a.max_cases});
  install_batch_signal_handlers();
  const BatchSummary s = run_batch(m, o);
  for (const auto& note : s.notes) std::cerr << note << "\n";
  std::cout << fmt::format("{}: {} cases selected ({} already done), {} run: {} finished, {} failed{}, in {:.2f} s{}\n", m.name, s.selected,
                           s.skipped, s.run, s.ok, s.failed, s.timed_out ? fmt::format(" ({} past --case-timeout)", s.timed_out) : "",
                           s.seconds, s.interrupted ? " (interrupted: --resume finishes it)" : "");
  int code = s.interrupted ? 130 : s.failed ? kExitNotConverged : kExitOk;
  if (!s.error.empty()) {
    std::cerr << fmt::format("screwprop: error: the batch stopped: {}; the {} finished cases are on disk, --resume finishes it\n", s.error,
                             s.skipped + s.run);
    code = kExitBatchStopped;
  } else if (!a.quiet) {
    print_summary(s.table);
  }
  if (s.abandoned > 0) {
    // Case threads still running (past their time limit, or after a second signal) would race the
    // destructors of static objects: leave without running them.
    std::cout.flush();
    std::fflush(nullptr);
    std::_Exit(code);
  }
  return code;
}

int run_merge(const MergeArgs& a) {
  const MergeResult r = merge_batches(a.dirs, a.out, a.allow_partial);
  for (const auto& w : r.warnings) std::cerr << "screwprop: warning: " << w << "\n";
  std::cout << fmt::format("merged {} folders: {} cases in {}{}\n", a.dirs.size(), r.cases, a.out,
                           r.warnings.empty() ? "" : " (partial: see the warnings)");
  return kExitOk;
}

}  // namespace screwprop::cli
