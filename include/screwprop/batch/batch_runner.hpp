#pragma once
// Running a manifest: a thread pool over its cases, one JSON per finished case written atomically (so a
// killed batch loses no finished case), resume, shards, and the tables rebuilt from the case files.
#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include "screwprop/batch/limits.hpp"
#include "screwprop/batch/manifest.hpp"

namespace screwprop {

struct BatchOptions {
  int jobs = 1;                 ///< worker threads, 1 .. kMaxJobs
  std::string out = "results/batch";
  int shard_index = 1, shard_count = 1;  ///< --shard K/N: cases with index % N == K - 1
  bool resume = false;
  bool quiet = false;  ///< no progress on stderr
  double case_timeout = kDefaultCaseTimeout;  ///< [s] a case still running after this is abandoned, recorded failed
  std::size_t max_cases = ManifestLimits{}.max_cases;  ///< recorded in the provenance
};

/// One row of results.csv.
struct ResultRow {
  int index = 0;
  std::string id, study, kind, file, substrate, solver, parameters, status, primary_output, primary_value;
  std::string outputs;  ///< JSON text
  std::string error;    ///< "" when none
  double seconds = 0;
  bool good() const { return status == "ok" || status == "converged" || status == "passed"; }
};

struct BatchSummary {
  int selected = 0, skipped = 0, run = 0, ok = 0, failed = 0;
  int redone_changed = 0;   ///< resume: finished cases whose inputs changed since, run again
  int redone_corrupt = 0;   ///< resume: unreadable or incomplete case files, run again
  int removed = 0;          ///< resume: case files of cases no longer in the manifest, deleted
  int timed_out = 0;        ///< cases abandoned after --case-timeout (recorded as failed)
  int abandoned = 0;        ///< case threads left running (timed out, or a second signal)
  bool interrupted = false;
  std::string error;        ///< set when the batch stopped on an error of its own (writing its output, threads)
  std::vector<std::string> notes;  ///< what the resume found and did, one line each
  std::vector<ResultRow> rows;     ///< results.csv as written, by index
  double seconds = 0;
};

/// The batch could not write its output (a full disk, permissions) or start its threads: it stopped, with
/// the tables of what had finished written where possible. The message names the path.
class BatchOutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Set by SIGINT/SIGTERM: workers take no new case, finish the ones in flight, and the summary is written.
std::atomic<bool>& batch_stop_flag();
/// Set by a second SIGINT/SIGTERM: the cases in flight are abandoned too (no case file; --resume runs them).
std::atomic<bool>& batch_abandon_flag();
void install_batch_signal_handlers();

/// Runs the cases of `m` that the shard selects. Throws ConfigError for an output folder that holds another
/// batch's results (unless resuming a batch of the same manifest and shard) or that another batch holds
/// locked; throws BatchOutputError when the output folder cannot be written before any case ran. Errors
/// later stop the batch and are returned in BatchSummary::error.
BatchSummary run_batch(const Manifest& m, const BatchOptions& o);

/// Rebuilds results.csv (deterministic: inputs, status, outputs) and timings.csv (seconds per case) in `dir`
/// from its cases/*.json, and returns the rows, by index. Every case file is validated against its schema;
/// an invalid one, or two of one index, throws ConfigError naming the file.
std::vector<ResultRow> write_tables(const std::string& dir);

struct MergeResult {
  std::vector<ResultRow> rows;
  std::vector<std::string> warnings;  ///< with allow_partial: what is missing or was skipped
};

/// Copies the case files of shard folders into `out` (which must be empty or absent) and rebuilds the tables
/// there. Refuses (ConfigError) shards of different manifests or shard counts, missing shards, shards with
/// missing or invalid case files, unless `allow_partial` (then each is a warning). Ignores temporary files.
MergeResult merge_batches(const std::vector<std::string>& dirs, const std::string& out, bool allow_partial = false);

}  // namespace screwprop
