#pragma once
// Running a manifest: worker threads over its cases (worker processes for Ipopt cases), an append-only
// journal per worker with one record per finished case (so a killed batch loses at most the cases in
// flight), resume from the journals, shards, and the tables built from memory (docs/batch.md).
#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include "screwprop/batch/limits.hpp"
#include "screwprop/batch/manifest.hpp"

namespace screwprop {

struct BatchOptions {
  int jobs = 1;                 ///< worker threads (worker processes for Ipopt cases), 1 .. kMaxJobs
  std::string out = "results/batch";
  int shard_index = 1, shard_count = 1;  ///< --shard K/N: cases with index % N == K - 1
  bool resume = false;
  bool quiet = false;  ///< no progress on stderr
  double case_timeout = kDefaultCaseTimeout;  ///< [s] a case still running after this is abandoned, recorded failed
  std::size_t max_cases = ManifestLimits{}.max_cases;  ///< recorded in the provenance
};

/// One line of the summary table the CLI prints: a case of a small study, or a large study's counts.
struct SummaryLine {
  std::string study, kind, file, substrate, solver, parameters, status, output, value;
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
  int rows = 0;                    ///< rows of results.csv as written
  std::vector<SummaryLine> table;  ///< the summary table (a line per case for studies of up to 24 cases)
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
/// Set by a second SIGINT/SIGTERM: the cases in flight are abandoned too (no record; --resume runs them).
std::atomic<bool>& batch_abandon_flag();
void install_batch_signal_handlers();

/// Runs the cases of `m` that the shard selects. Throws ConfigError for an output folder that holds another
/// batch's results (unless resuming a batch of the same manifest and shard) or that another batch holds
/// locked; throws BatchOutputError when the output folder cannot be written before any case ran. Errors
/// later stop the batch and are returned in BatchSummary::error.
BatchSummary run_batch(const Manifest& m, const BatchOptions& o);

/// Rebuilds results.csv (deterministic: inputs, status, outputs) and timings.csv (seconds per case) in `dir`
/// from its journal/*.jsonl, and returns the number of rows. Every record is validated against its schema;
/// an invalid one, or two of one index, throws ConfigError naming the file and line.
int write_tables(const std::string& dir);

struct MergeResult {
  int cases = 0;
  std::vector<std::string> warnings;  ///< with allow_partial: what is missing or was skipped
};

/// Joins the journal records of shard folders into `out` (which must be empty or absent; journal/done.jsonl)
/// and writes the tables there. Refuses (ConfigError) shards of different manifests or shard counts, missing
/// shards, shards with missing or invalid records, unless `allow_partial` (then each is a warning). Ignores
/// temporary files.
MergeResult merge_batches(const std::vector<std::string>& dirs, const std::string& out, bool allow_partial = false);

}  // namespace screwprop
