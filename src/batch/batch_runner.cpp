#include "screwprop/batch/batch_runner.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <system_error>
#include <thread>
#include <unordered_map>
#include <unordered_set>
#include <optional>

#include "case_file.hpp"
#include "screwprop/batch/uncertainty.hpp"
#include "screwprop/config/optimize_section.hpp"
#include "screwprop/config/problem_file.hpp"
#include "screwprop/config/replay_file.hpp"
#include "screwprop/io/atomic_file.hpp"
#include "screwprop/io/journal_file.hpp"
#include "screwprop/model/check.hpp"
#include "screwprop/model/design_batch.hpp"
#include "screwprop/model/units.hpp"
#include "screwprop/optimize/design_optimizer.hpp"
#include "screwprop/report/json.hpp"
#include "screwprop/study/sweep.hpp"
#include "screwprop/study/tradeoff.hpp"
#include "screwprop/version.hpp"

namespace screwprop {
namespace fs = std::filesystem;
using nlohmann::json;

std::atomic<bool>& batch_stop_flag() {
  static std::atomic<bool> flag{false};
  return flag;
}

std::atomic<bool>& batch_abandon_flag() {
  static std::atomic<bool> flag{false};
  return flag;
}

namespace {
extern "C" void on_stop_signal(int) {
  if (batch_stop_flag().exchange(true)) batch_abandon_flag().store(true);
}

const char* const kCsvFolders[] = {"sweeps", "replays", "uncertainty", "uncertainty_samples", "tradeoffs"};
// Payload cases of one problem, substrate and key set evaluated together through payload_batch.
constexpr std::size_t kPayloadChunk = 512;

// Every write of the batch's output goes through here, so that any failure (ENOSPC, EACCES, a folder that
// cannot be made) is a BatchOutputError with the path, which stops the batch, and never a case error.
void write_output(const fs::path& path, const std::string& content, bool sync) {
  try {
    write_file_atomic(path.string(), content, sync);
  } catch (const std::exception& e) {
    throw BatchOutputError(e.what());
  }
}

// A running case that is past its time limit sees this and stops at its next check (sweeps, uncertainty
// studies); optimisations and replays do not look, and are abandoned instead.
struct Cancelled : std::runtime_error {
  Cancelled() : std::runtime_error("cancelled") {}
};
void check_cancel(const std::atomic<bool>& cancel) {
  if (cancel.load()) throw Cancelled();
}

// A parameter applied to a copy of the parsed vehicle (a numeric key), rather than through the parser. The
// pitch keys are not: a --set of one of them re-derives the other (docs/config.md#pitch).
bool numeric_key(const std::string& k) { return find_problem_key(k) && k != "drive.pitch_angle" && k != "drive.pitch_length"; }

// Problems parsed once per distinct content: keyed by the hashes of the files the case reads (the problem
// file and its substrate files) and the overrides that are not numeric keys (options such as
// optimize.hessian), which go through the parser. Shared by the worker threads. A case without such
// overrides takes the parse that addressed it (Manifest::problems), whose text its id's hashes are of.
class ProblemCache {
 public:
  explicit ProblemCache(const ParsedProblems& parsed) : parsed_(parsed) {}
  static std::string key(const BatchCase& c) {
    std::string k = c.file();
    if (c.input_files())
      for (const auto& [f, h] : *c.input_files()) (k += "|") += h;
    for (std::size_t j = 0; j < c.set_count(); ++j)
      if (!numeric_key(c.key(j))) (((k += "|") += c.key(j)) += "=") += c.value(j);
    return k;
  }
  std::shared_ptr<const Problem> base(const BatchCase& c) {
    const std::string k = key(c);
    {
      std::lock_guard<std::mutex> g(m_);
      if (const auto it = cache_.find(k); it != cache_.end()) return it->second;
    }
    std::vector<std::string> other;
    for (std::size_t j = 0; j < c.set_count(); ++j)
      if (!numeric_key(c.key(j))) (other.emplace_back(c.key(j)) += "=") += c.value(j);
    const auto parsed = other.empty() ? parsed_.find(c.file()) : parsed_.end();
    auto p = parsed != parsed_.end() && parsed_text_is_hashed(*parsed->second, c)
                 ? parsed->second
                 : std::make_shared<const Problem>(load_problem(c.file(), other));  // a ConfigError is the case's error
    std::lock_guard<std::mutex> g(m_);
    return cache_.try_emplace(k, std::move(p)).first->second;
  }
  Problem with(const BatchCase& c) {
    Problem p = *base(c);
    bool numeric = false;
    for (std::size_t j = 0; j < c.set_count(); ++j)
      if (numeric_key(c.key(j))) set_value(p.vehicle, c.key(j), parse_value(c.key(j), std::string(c.value(j)), c.file())), numeric = true;
    if (numeric) check_vehicle(p.vehicle, c.file() + " (" + c.label() + ")");
    return p;
  }

 private:
  // Whether the case's input hashes are those of the text `p` parsed (always, but for a file that changed
  // between two reads of the preparation).
  static bool parsed_text_is_hashed(const Problem& p, const BatchCase& c) {
    if (!c.input_files() || p.source_fnv1a.size() != p.sources.size()) return false;
    for (const auto& [f, h] : *c.input_files()) {
      const auto at = std::find(p.sources.begin(), p.sources.end(), f);
      if (at == p.sources.end() || fmt::format("{:016x}", p.source_fnv1a[static_cast<std::size_t>(at - p.sources.begin())]) != h) return false;
    }
    return true;
  }

  const ParsedProblems& parsed_;
  std::mutex m_;
  std::map<std::string, std::shared_ptr<const Problem>> cache_;
};

json run_case(const BatchCase& c, const fs::path& out, ProblemCache& cache, const std::atomic<bool>& cancel) {
  json outputs = json::object();
  std::string status = "ok";
  auto one_substrate = [&](const Problem& p) { return select_substrates(p, {c.substrates().at(0)}).front(); };
  // The case's CSV, named by its slot; not written by a case abandoned meanwhile.
  auto write_csv = [&](const char* folder, const std::string& text) {
    const std::string csv = (fs::path(folder) / (c.slot() + ".csv")).string();
    check_cancel(cancel);
    write_output(out / csv, text, false);
    return csv;
  };
  switch (c.kind()) {
    case StudyKind::check: {
      const Problem p = cache.with(c);
      const CheckResult r = check_design(p.vehicle, one_substrate(p));
      outputs = {{"utilization", r.utilization}, {"tau_max_pa", r.tau_max}, {"strength_pa", r.strength},
                 {"normal_force_n", r.steady.normal_force}, {"motor_torque_nm", r.steady.motor_torque}, {"fails", r.fails}};
      break;
    }
    case StudyKind::payload: {
      const Problem p = cache.with(c);
      const Substrate sub = one_substrate(p);
      PayloadResult r = max_payload(p.vehicle, sub);
      add_payload_window(r, p, sub);
      status = std::string(status_name(r.status));
      // The first payload window of a rover that fails empty (docs/model.md §9.5), null where there is none.
      const bool w = r.window && r.window->found;
      outputs = {{"max_payload_kg", r.status == PayloadStatus::ok ? json(r.max_payload) : json(nullptr)},
                 {"window_min_payload_kg", w ? json(r.window->lower) : json(nullptr)},
                 {"window_max_payload_kg", w ? json(r.window->upper) : json(nullptr)},
                 {"limit_below", w ? json(std::string(limit_name(r.window->limit_below))) : json(nullptr)}};
      break;
    }
    case StudyKind::sweep: {
      const Problem p = cache.with(c);
      const SweepAxis x = parse_axis(c.sweep_x(), p.vehicle, "x");
      const SweepAxis y = c.sweep_y().empty() ? SweepAxis{} : parse_axis(c.sweep_y(), p.vehicle, "y");  // none: 1-D
      const auto points = run_sweep(p.vehicle, one_substrate(p), x, y, &cancel);
      const std::string csv = write_csv("sweeps", sweep_csv(x, y, points, tier_on(p.vehicle)));
      double best = 0;
      int ok = 0;
      for (const auto& pt : points)
        if (pt.status == SweepStatus::ok) ++ok, best = std::max(best, pt.payload.max_payload);
      outputs = {{"points", points.size()}, {"ok", ok}, {"best_max_payload_kg", best}, {"csv", csv}};
      break;
    }
    case StudyKind::optimize: {
      const Problem p = cache.with(c);
      const OptimizeSection sec = read_optimize_section(p);
      const std::vector<Substrate> subs = select_substrates(p, c.substrates());
      SolveOptions so;
      so.starts = sec.starts.value_or(1);
      so.seed = sec.seed.value_or(1u);
      so.exact_hessian = sec.exact_hessian.value_or(true);
      const DesignResult r = optimize_design(p.vehicle, subs, sec.spec, c.solver().value_or(sec.solver.value_or(kDefaultSolver)), so);
      json j = to_json(r, c.all_terrain() ? "all_terrain" : c.substrates().at(0));
      j.erase("seconds");  // timings live in timings.csv, so that results.csv is the same whatever -j is
      status = j.at("status").get<std::string>();
      outputs = j;
      break;
    }
    case StudyKind::replay: {
      const ReplayFile rf = load_replay(c.file(), c.overrides());
      const ReplaySettings& st = rf.input.settings;
      if (!(st.duration / st.output_interval <= static_cast<double>(kMaxReplaySamples)))
        throw ConfigError(c.file(), "output_interval", 0,
                          fmt::format("duration / output_interval = {:.0f} samples, more than the limit of {}",
                                      st.duration / st.output_interval, kMaxReplaySamples));
      const ReplayResult r = run_replay(rf.input);
      const Verification v = verify(r, rf.expect, rf.input.motors[0] == rf.input.motors[1]);
      const std::string csv = write_csv("replays", replay_csv(r));
      json vj = to_json(v, r);
      vj.erase("integrator");
      outputs = {{"replay", rf.name}, {"substrate", rf.input.substrate.name}, {"payload_kg", rf.input.vehicle.rover.payload},
                 {"verification", vj}, {"csv", csv}};
      status = v.passed ? "passed" : "not_passed";
      break;
    }
    case StudyKind::tradeoff: {
      // The front of `screwprop tradeoff` on the case's problem (its parameter set as --set), CSV per case.
      const Problem p = cache.with(c);
      const OptimizeSection sec = read_optimize_section(p);
      TradeoffRequest req;
      req.problem = c.file();
      req.sets = c.overrides();
      req.substrates = c.substrates();
      req.all_terrain = c.all_terrain();
      req.solver = c.solver();
      req.options.starts = sec.starts.value_or(1);
      req.options.seed = sec.seed.value_or(1u);
      req.options.exact_hessian = sec.exact_hessian.value_or(true);
      const TradeoffStudy& t = c.tradeoff();
      const std::string label = c.all_terrain() ? "all_terrain" : c.substrates().at(0);
      std::size_t points = 0, converged = 0;
      double best = 0;
      auto count = [&](const DesignResult& r) {
        ++points;
        if (r.solve.status != SolveStatus::converged) return;
        ++converged;
        best = std::max(best, r.max_payload);
      };
      std::string csv;
      if (!t.vary.empty()) {
        const TradeoffAxis axis = parse_tradeoff_axis(t.vary, p, "vary");
        const auto fronts = run_tradeoff(req, axis);
        for (const auto& pt : fronts.at(0).points) count(pt.result);
        csv = write_csv("tradeoffs", tradeoff_csv(axis, fronts, sec.spec.variables));
      } else {
        const ParetoSpec spec = parse_pareto(t.objectives, t.eps, t.points, "objectives", "eps");
        const auto fronts = run_pareto(req, spec);
        std::size_t dominated = 0;
        for (const auto& pt : fronts.at(0).points) count(pt.result), dominated += pt.dominated;
        csv = write_csv("tradeoffs", pareto_csv(spec.objective, fronts, sec.spec.variables));
        outputs["dominated"] = dominated;
        outputs["objective"] = objective_name(spec.objective);
      }
      status = converged == points ? "converged" : converged ? "partly_converged" : "not_converged";
      outputs["front"] = label;
      outputs["points"] = points;
      outputs["converged"] = converged;
      outputs["best_max_payload_kg"] = best;
      outputs["csv"] = csv;
      break;
    }
    case StudyKind::uncertainty: {
      const Problem p = cache.with(c);
      // The substrate file's own distributions stand in for the keys the manifest leaves out.
      UncertaintySpec spec = c.uncertainty();
      const Substrate sub = one_substrate(p);
      if (const auto it = p.substrate_distributions.find(sub.name); it != p.substrate_distributions.end())
        for (const auto& [key, d] : it->second) spec.distributions.try_emplace(key, d);
      const ReliabilityResult r = reliability_study(p.vehicle, sub, spec, &cancel);
      const std::string csv = write_csv("uncertainty", reliability_csv(r));
      const std::string table = write_csv("uncertainty_samples", samples_csv(r));
      outputs = {{"nominal_payload_kg", std::isfinite(r.nominal_payload) ? json(r.nominal_payload) : json(nullptr)},
                 {"reliable_payload_kg", std::isfinite(r.reliable_payload) ? json(r.reliable_payload) : json(nullptr)},
                 {"reliability", c.uncertainty().reliability},
                 {"probability_of_failure_at_nominal", r.probability_at_nominal},
                 {"samples", r.sample_payloads.size()},
                 {"rejected_draws", r.rejected},
                 {"sampling", std::string(option_name(spec.sampling))},
                 {"csv", csv},
                 {"samples_csv", table}};
      if (spec.sobol) {
        // First-order and total Sobol indices of m* per uncertain property (null: m* not finite or constant).
        json sobol = json::object();
        if (r.sobol)
          for (const auto& x : *r.sobol) sobol[x.property] = {{"first_order", x.first_order}, {"total", x.total}};
        outputs["sobol"] = r.sobol ? sobol : json(nullptr);
      }
      break;
    }
  }
  return {{"status", status}, {"outputs", outputs}};
}

std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string csv_field(std::string_view s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return std::string(s);
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

bool is_temporary(const fs::path& p) { return p.filename().string().find(".tmp.") != std::string::npos; }

// The slot of a case id "<slot>-<content>" (or of a CSV "<slot>.csv").
std::string slot_of_id(const std::string& id) {
  const auto dash = id.rfind('-');
  return dash == std::string::npos || dash == 0 ? id : id.substr(0, dash);
}

// The journal files of a folder: journal/*.jsonl, without the temporaries of an unfinished compaction.
std::vector<fs::path> journal_files(const fs::path& out) {
  std::vector<fs::path> files;
  const fs::path dir = out / "journal";
  if (!fs::is_directory(dir)) return files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".jsonl" && !is_temporary(e.path())) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

// Every record of a folder's journals, validated; a record given twice (a compaction killed between its
// rename and its deletes) counts once.
struct ScannedRecord {
  CaseRecord record;
  std::string line;                           ///< kept verbatim on compaction and merge
  std::shared_ptr<const std::string> inputs;  ///< the inputs line it takes its files from (null: its own)
};
struct JournalScan {
  std::vector<ScannedRecord> records;
  std::vector<std::string> problems;  ///< "<file>:<line> (<why>)"
};

// A record appended to a journal being rewritten (a compaction, a merge), after its inputs line unless that
// is the last one written; `last` tracks it.
void append_scanned(std::string& out, const ScannedRecord& r, const std::string*& last) {
  if (r.inputs && r.inputs.get() != last) {
    out += *r.inputs;
    out += '\n';
    last = r.inputs.get();
  }
  out += r.line;
  out += '\n';
}
JournalScan scan_journals(const fs::path& out) {
  JournalScan scan;
  std::set<std::string> seen;
  for (const fs::path& f : journal_files(out)) {
    JournalLines jl;
    try {
      jl = read_journal(f.string());
    } catch (const std::exception& e) {
      scan.problems.push_back(fmt::format("{} ({})", f.filename().string(), e.what()));
      continue;
    }
    std::shared_ptr<const InputFiles> inputs;  // of the last inputs line: the files of the records after it
    std::shared_ptr<const std::string> inputs_text;
    for (std::size_t k = 0; k < jl.lines.size(); ++k) {
      CaseRecordCheck check = read_case_record(jl.lines[k], inputs);
      if (check.inputs_line) {
        // A valid one holds for the records after it; an invalid one leaves them without files (they run
        // again), rather than under the line before it.
        inputs = std::move(check.inputs);
        inputs_text = inputs ? std::make_shared<const std::string>(std::move(jl.lines[k])) : nullptr;
        if (!inputs) scan.problems.push_back(fmt::format("{}:{} (an inputs line: {})", f.filename().string(), k + 1, check.problem));
        continue;
      }
      if (!check.record) {
        scan.problems.push_back(fmt::format("{}:{} ({})", f.filename().string(), k + 1, check.problem));
        continue;
      }
      if (!seen.insert(check.record->description.id()).second) continue;
      scan.records.push_back({std::move(*check.record), std::move(jl.lines[k]), check.own_inputs ? nullptr : inputs_text});
    }
    if (jl.torn) scan.problems.push_back(fmt::format("{}:{} (torn last record: the write a kill cut short)", f.filename().string(), jl.lines.size() + 1));
  }
  return scan;
}

class Progress {
 public:
  Progress(int total, bool quiet) : total_(total), quiet_(quiet), tty_(::isatty(2)), t0_(std::chrono::steady_clock::now()) {
    if (quiet_) return;
    try {
      thread_ = std::thread([this] { loop(); });
    } catch (const std::system_error&) {
      // No progress thread: the final line still prints.
    }
  }
  ~Progress() {
    {
      std::lock_guard<std::mutex> lock(m_);
      done_flag_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
    if (!quiet_) print(true);
  }
  void tick(int done, int failed) {
    done_ += done;
    failed_ += failed;
  }

 private:
  void loop() {
    std::unique_lock<std::mutex> lock(m_);
    while (!done_flag_) {
      cv_.wait_for(lock, tty_ ? std::chrono::milliseconds(200) : std::chrono::seconds(10));
      if (!done_flag_) print(false);
    }
  }
  void print(bool last) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const int d = done_.load();
    const double rate = t > 0 ? d / t : 0;
    const double eta = rate > 0 ? (total_ - d) / rate : 0;
    const int width = 30, filled = total_ ? width * std::min(d, total_) / total_ : width;
    const std::string line = fmt::format("batch: [{}{}] {}/{} cases, {} failed, {:.1f} cases/s, ETA {:.0f} s", std::string(filled, '#'),
                                         std::string(width - filled, '.'), d, total_, failed_.load(), rate, eta);
    if (tty_)
      fmt::print(stderr, "\r{}{}", line, last ? "\n" : "");
    else
      fmt::print(stderr, "{}\n", line);
  }
  int total_;
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point t0_;
  std::atomic<int> done_{0}, failed_{0};
  std::mutex m_;
  std::condition_variable cv_;
  bool done_flag_ = false;
  std::thread thread_;
};

// An exclusive flock on <out>/batch.lock for as long as the batch (or merge) runs; the kernel drops it when
// the process dies, so a killed batch leaves no stale lock.
class FolderLock {
 public:
  explicit FolderLock(const fs::path& dir) {
    const fs::path p = dir / "batch.lock";
    fd_ = ::open(p.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw BatchOutputError(fmt::format("cannot create {}: {}", p.string(), std::strerror(errno)));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const std::string holder = read_text(p);
      ::close(fd_);
      throw ConfigError(dir.string(), "--out", 0,
                        fmt::format("another batch is running in this folder{}; wait for it, or use another --out",
                                    holder.empty() ? "" : " (pid " + holder.substr(0, holder.find('\n')) + ")"));
    }
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd_, 0) == 0 && ::write(fd_, pid.data(), pid.size()) < 0) {
      // The pid is a courtesy for the message above; the lock holds without it.
    }
  }
  ~FolderLock() {
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
  }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

// One case run on its own thread, so that the worker can stop waiting for it.
struct CaseRun {
  std::mutex m;
  std::condition_variable cv;
  bool finished = false;
  json result;
  std::string error;
  std::exception_ptr output_error;
  std::atomic<bool> cancel{false};
};

json provenance(const Manifest& m, const BatchOptions& o, int selected) {
  json studies = json::array();
  // Cases and parameter keys per study, from the groups (each expands to every row of its study's table).
  std::map<std::string, std::pair<int, std::set<std::string>>> per_study;
  for (const auto& g : m.groups) {
    auto& study = per_study[g->study];
    study.first += static_cast<int>(g->parameters->rows);
    if (g->parameters->rows) study.second.insert(g->parameters->keys.begin(), g->parameters->keys.end());
  }
  for (const auto& name : m.studies) {
    const auto it = per_study.find(name);
    studies.push_back({{"name", name}, {"cases", it == per_study.end() ? 0 : it->second.first},
                       {"parameter_keys", it == per_study.end() ? json::array() : json(it->second.second)}});
  }
  json prov{{"screwprop_version", kVersion},
            {"git_revision", kGitRevision},
            {"manifest", m.path},
            {"manifest_name", m.name},
            {"manifest_fnv1a", fmt::format("{:016x}", fnv1a(read_text(m.path)))},
            {"cases_fnv1a", manifest_digest(m)},
            {"shard", fmt::format("{}/{}", o.shard_index, o.shard_count)},
            {"shard_index", o.shard_index},
            {"shard_count", o.shard_count},
            {"inputs", json::array()},
            {"overrides", "none on the command line; each case's parameter set is in its journal record (overrides)"},
            {"studies", studies},
            {"options",
             {{"jobs", o.jobs}, {"shard", fmt::format("{}/{}", o.shard_index, o.shard_count)}, {"resume", o.resume},
              {"case_timeout_s", o.case_timeout}, {"max_cases", o.max_cases}}},
            {"cases_in_manifest", m.cases.size()},
            {"cases_selected", selected}};
  // The hashes the case ids carry (of the text the cases are computed from); a file no case lists is read.
  std::map<std::string, std::string> files;
  for (const auto& g : m.groups)
    if (g->input_files && g->parameters->rows)
      for (const auto& [f, h] : *g->input_files) files.emplace(f, h);
  for (const auto& f : m.inputs)
    if (!files.count(f)) files.emplace(f, fmt::format("{:016x}", fnv1a(read_text(f))));
  for (const auto& [f, h] : files) prov["inputs"].push_back({{"file", f}, {"fnv1a", h}});
  return prov;
}

// What changed in a case's inputs since `old` was written: the files whose content differs, or its settings.
std::string change_reason(const CaseRecord& old, const BatchCase& c) {
  std::vector<std::string> files;
  for (const auto& [f, h] : *c.input_files()) {
    const auto it = old.input_files ? old.input_files->find(f) : InputFiles::const_iterator();
    if (!old.input_files || it == old.input_files->end() || it->second != h) files.push_back(fs::path(f).filename().string());
  }
  if (!files.empty()) return fmt::format("{} changed", fmt::join(files, ", "));
  if (!old.input_files || old.input_files->empty()) return "written by an older screwprop";
  return "settings changed (uncertainty block or screwprop version)";
}

// Resume: sorts the journal's records into current ones (returned), stale ones (inputs changed: redone),
// unreadable ones (redone) and those of cases no longer in the manifest (dropped), noting why; then compacts
// the journal to the current records (journal/done.jsonl, written atomically and fsync'ed, the other
// journal files deleted after), so that what a folder holds is exactly what its tables say.
std::vector<Outcome> resume_journal(const fs::path& out, const std::vector<const BatchCase*>& selected, BatchSummary& s) {
  std::unordered_map<std::string, const BatchCase*> by_id, by_slot;
  for (const BatchCase* c : selected) by_id[c->id()] = c, by_slot[c->slot()] = c;
  JournalScan scan = scan_journals(out);
  std::vector<Outcome> done;
  std::set<std::string> done_ids;
  std::map<std::string, int> reasons;
  std::string compacted;
  const std::string* last_inputs = nullptr;
  for (ScannedRecord& r : scan.records) {
    CaseRecord& rec = r.record;
    const std::string& id = rec.description.id();
    const auto it = by_id.find(id);
    if (it != by_id.end() && rec.outcome.index == it->second->index) {
      done_ids.insert(id);
      append_scanned(compacted, r, last_inputs);
      done.push_back(std::move(rec.outcome));
      continue;
    }
    const auto slot = by_slot.find(slot_of_id(id));
    if (slot != by_slot.end()) {
      ++s.redone_changed;
      ++reasons[change_reason(rec, *slot->second)];
    } else {
      ++s.removed;
    }
  }
  scan.records.clear();
  const fs::path dir = out / "journal";
  const std::vector<fs::path> old = journal_files(out);
  write_output(dir / "done.jsonl", compacted, true);
  for (const auto& f : old)
    if (f.filename() != "done.jsonl") fs::remove(f);
  for (const auto& e : fs::directory_iterator(dir))
    if (is_temporary(e.path())) fs::remove(e.path());  // a compaction a kill cut short
  // A CSV belongs to a current case or to none: stale ones go, and a case to be run starts without one.
  for (const char* folder : kCsvFolders) {
    if (!fs::exists(out / folder)) continue;
    for (const auto& e : fs::directory_iterator(out / folder)) {
      const auto it = by_slot.find(e.path().stem().string());
      if (is_temporary(e.path()) || it == by_slot.end() || !done_ids.count(it->second->id())) fs::remove(e.path());
    }
  }
  s.redone_corrupt = static_cast<int>(scan.problems.size());
  if (s.redone_changed) {
    std::vector<std::string> why;
    for (const auto& [r, n] : reasons) why.push_back(fmt::format("{}: {}", r, n));
    s.notes.push_back(fmt::format("resume: {} finished case{} redone because {} inputs changed ({})", s.redone_changed,
                                  s.redone_changed == 1 ? "" : "s", s.redone_changed == 1 ? "its" : "their", fmt::join(why, "; ")));
  }
  if (!scan.problems.empty())
    s.notes.push_back(fmt::format("resume: {} unreadable or incomplete journal record{} dropped (their cases run again): {}",
                                  scan.problems.size(), scan.problems.size() == 1 ? "" : "s", fmt::join(scan.problems, ", ")));
  if (s.removed)
    s.notes.push_back(fmt::format("resume: {} record{} of cases no longer in the manifest dropped", s.removed, s.removed == 1 ? "" : "s"));
  return done;
}

// Resume into a folder of another manifest or shard: refused, as its cases would mix with these.
void check_same_batch(const fs::path& out, const Manifest& m, const BatchOptions& o) {
  const fs::path p = out / "provenance.json";
  if (!fs::exists(p)) return;
  json prov;
  try {
    prov = json::parse(read_text(p));
  } catch (const std::exception&) {
    return;  // unreadable provenance: the records decide, one by one
  }
  if (!prov.is_object()) return;
  const std::string name = prov.value("manifest_name", std::string());
  if (!name.empty() && name != m.name)
    throw ConfigError(out.string(), "--resume", 0,
                      fmt::format("this folder holds batch '{}' (manifest {}), not '{}': use another --out", name,
                                  prov.value("manifest", std::string("?")), m.name));
  const std::string shard = prov.value("shard", std::string());
  const std::string mine = fmt::format("{}/{}", o.shard_index, o.shard_count);
  if (!shard.empty() && shard != mine)
    throw ConfigError(out.string(), "--shard", 0, fmt::format("this folder holds shard {}, not {}: use the folder of shard {}", shard, mine, mine));
}

// ---- Tables, from memory

// The column suffix of a problem key's SI unit (angles in degrees, as the sweep CSVs).
std::string unit_suffix(const KeySpec& spec) {
  const Dimension& d = spec.dimension;
  if (d == dim::length) return "_m";
  if (d == dim::mass) return "_kg";
  if (d == dim::angle) return "_deg";
  if (d == dim::inertia) return "_kgm2";
  if (d == dim::pressure) return "_pa";
  if (d == dim::force) return "_n";
  if (d == dim::torque) return "_nm";
  if (d == dim::power) return "_w";
  if (d == dim::density) return "_kgm3";
  return "";
}

// results.csv: index, id, study, kind, file, substrate, solver, status, one column per parameter key (numeric
// keys in SI with the unit in the name, angles in degrees; option keys as text), one per output (flattened,
// docs/batch.md#output), error. Columns are ordered by first appearance in index order, so the table is the
// same whatever -j, the shards or a resume did. timings.csv: index, id, seconds.
// A hash for looking up a string_view in a map of strings without making a string of it.
struct TextHash {
  using is_transparent = void;
  std::size_t operator()(std::string_view s) const { return std::hash<std::string_view>{}(s); }
};
template <class V>
using TextMap = std::unordered_map<std::string, V, TextHash, std::equal_to<>>;

// Whether two rows are cases of one group (so share study, kind, file, substrates, solver and keys); a
// journal record knows no group.
bool same_group(const BatchCase& a, const BatchCase& b) { return a.group == b.group; }
bool same_group(const CaseDescription&, const CaseDescription&) { return false; }

template <class Case>
std::string id_text(const Case& c) {
  std::string out;
  put_id(out, c);
  return out;
}

// Rows of the tables: a case of the manifest (BatchCase) or of a journal record (CaseDescription).
template <class Case>
void write_tables_from(const fs::path& dir, std::vector<std::pair<const Case*, const Outcome*>>& rows) {
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.first->index < b.first->index; });
  for (std::size_t k = 1; k < rows.size(); ++k)
    if (rows[k].first->index == rows[k - 1].first->index)
      throw ConfigError(dir.string(), "", 0,
                        fmt::format("two records of case {}: {} and {}", rows[k].first->index, id_text(*rows[k - 1].first), id_text(*rows[k].first)));
  struct Input {
    std::string key;
    const KeySpec* spec;
    TextMap<std::string> cells;  // value text -> cell (a grid repeats its values)
  };
  std::vector<Input> inputs;
  TextMap<std::size_t> input_at;
  std::vector<std::size_t> output_at;  // by output column id: position + 1, 0 when unused
  std::vector<std::uint32_t> outputs;
  for (const auto& [c, o] : rows) {
    for (std::size_t j = 0; j < c->set_count(); ++j)
      if (input_at.try_emplace(c->key(j), inputs.size()).second) inputs.push_back({c->key(j), find_problem_key(c->key(j)), {}});
    for (const Cell& cell : o->cells) {
      if (cell.column >= output_at.size()) output_at.resize(cell.column + 1, 0);
      if (!output_at[cell.column]) outputs.push_back(cell.column), output_at[cell.column] = outputs.size();
    }
  }
  std::set<std::string> fixed{"index", "id", "study", "kind", "file", "substrate", "solver", "status", "error"};
  std::string results = "index,id,study,kind,file,substrate,solver,status";
  for (const Input& in : inputs) {
    const std::string name = in.spec ? in.key + unit_suffix(*in.spec) : in.key;
    fixed.insert(name);
    results += "," + csv_field(name);
  }
  for (std::uint32_t col : outputs) {
    const std::string& name = output_column_name(col);
    results += "," + csv_field(fixed.count(name) ? "result." + name : name);  // an optimum's "status", "solver"
  }
  results += ",error\n";
  std::string timings = "index,id,seconds\n";
  // Streamed through temporaries and renamed into place: memory of a quarter megabyte, not of the table;
  // each piece is handed to write(2) as it is (the writers copy none of this size).
  constexpr std::size_t kSpill = std::size_t{1} << 18;
  results.reserve(kSpill + (std::size_t{1} << 16));
  timings.reserve(kSpill / 2);
  std::optional<AtomicFileWriter> results_file, timings_file;
  auto spill = [&](bool last) {
    if (!last && results.size() < kSpill) return;
    results_file->append(results);
    timings_file->append(timings);
    results.clear();
    timings.clear();
  };
  try {
    results_file.emplace((dir / "results.csv").string());
    timings_file.emplace((dir / "timings.csv").string());
  std::vector<const Cell*> line(outputs.size());
  std::vector<std::optional<std::string_view>> values(inputs.size());
  // The descriptive cells of a row repeat along a study: formatted once per run of equal ones; so do the
  // columns of its keys.
  const Case* last = nullptr;
  std::string describe, seconds_cell;
  double last_seconds = 0;
  std::vector<std::size_t> columns_of_keys;
  for (const auto& [c, o] : rows) {
    const bool group_as_last = last && same_group(*c, *last);  // then the same description and keys
    if (!last || (!group_as_last && (c->study() != last->study() || c->file() != last->file() || c->substrates() != last->substrates() ||
                                     c->solver() != last->solver() || c->kind() != last->kind()))) {
      describe = fmt::format("{},{},{},{},{},", csv_field(c->study()), study_kind_name(c->kind()), csv_field(c->file()),
                             csv_field(c->substrate_label()), c->solver_name());
    }
    put_index(results, c->index);
    results += ',';
    put_id(results, *c);
    results += ',';
    results += describe;
    results += csv_field(o->status);
    std::fill(values.begin(), values.end(), std::nullopt);
    // columns_of_keys are those of `last`'s keys: kept for a case of its group, else compared key by key.
    const auto keys_as_last = [&](const Case& row) {  // the row as a parameter: clang 14 captures no structured binding
      if (columns_of_keys.size() != row.set_count()) return false;
      for (std::size_t j = 0; j < row.set_count(); ++j)
        if (inputs[columns_of_keys[j]].key != row.key(j)) return false;
      return true;
    };
    if (!group_as_last && !keys_as_last(*c)) {
      columns_of_keys.clear();
      for (std::size_t j = 0; j < c->set_count(); ++j) columns_of_keys.push_back(input_at.find(c->key(j))->second);
    }
    last = c;
    for (std::size_t j = 0; j < c->set_count(); ++j) values[columns_of_keys[j]] = c->value(j);
    for (std::size_t k = 0; k < inputs.size(); ++k) {
      results += ',';
      if (!values[k]) continue;
      Input& in = inputs[k];
      auto it = in.cells.find(*values[k]);
      if (it == in.cells.end()) {
        std::string cell;
        const std::string text(*values[k]);
        if (in.spec) {
          try {
            const double si = parse_value(in.key, text, c->file());
            put_number(cell, in.spec->dimension == dim::angle ? si * kDegreesPerRadian : si);
          } catch (const std::exception&) {
            cell = csv_field(text);  // not a number after all: the text, as given
          }
        } else {
          cell = csv_field(text);
        }
        it = in.cells.emplace(text, std::move(cell)).first;
      }
      results += it->second;
    }
    std::fill(line.begin(), line.end(), nullptr);
    for (const Cell& cell : o->cells) line[output_at[cell.column] - 1] = &cell;
    for (const Cell* cell : line) {
      results += ',';
      if (!cell) continue;
      if (cell->is_text) results += csv_field(cell->text);
      else put_number(results, cell->number);
    }
    results += ',';
    results += csv_field(o->error);
    results += '\n';
    put_index(timings, c->index);
    timings += ',';
    put_id(timings, *c);
    if (o->seconds != last_seconds || seconds_cell.empty()) {  // the cases of a chunk share theirs
      last_seconds = o->seconds;
      seconds_cell = ",";
      put_fixed6(seconds_cell, o->seconds);
      seconds_cell += '\n';
    }
    timings += seconds_cell;
    spill(false);
  }
  spill(true);
  results_file->commit(true);
  timings_file->commit(true);
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const ConfigError*>(&e)) throw;
    throw BatchOutputError(e.what());
  }
}

// The summary table of the CLI: per study its counts and, for studies of up to 24 cases, every case.
template <class Case>
std::vector<SummaryLine> summary_lines(const std::vector<std::pair<const Case*, const Outcome*>>& rows) {
  struct Study {
    int cases = 0, good = 0;
    std::vector<std::pair<const Case*, const Outcome*>> rows;
  };
  std::map<std::string, Study> studies;
  std::vector<std::string> order;
  for (const auto& r : rows) {
    auto& st = studies[r.first->study()];
    if (st.cases == 0) order.push_back(r.first->study());
    ++st.cases;
    st.good += r.second->good();
    if (st.rows.size() <= 24) st.rows.push_back(r);
  }
  std::vector<SummaryLine> out;
  for (const auto& name : order) {
    const Study& st = studies[name];
    const std::string kind(study_kind_name(st.rows[0].first->kind()));
    const std::string primary = primary_output(kind);
    if (st.cases <= 24) {
      for (const auto& [c, o] : st.rows) {
        std::string value;
        for (const Cell& cell : o->cells)
          if (output_column_name(cell.column) == primary) {
            if (cell.is_text) value = cell.text;
            else put_number(value, cell.number);
          }
        out.push_back({c->study(), kind, fs::path(c->file()).stem().string(), c->substrate_label(), c->solver_name(), c->label(), o->status,
                       primary, value});
      }
    } else {
      out.push_back({name, kind, "", "", "", fmt::format("{} cases", st.cases), fmt::format("{} good", st.good), primary, "(see results.csv)"});
    }
  }
  return out;
}

// ---- Running cases

// One unit of work for a worker: a case on its own, or a chunk of payload cases evaluated together.
struct Unit {
  std::size_t begin = 0, end = 0;  ///< into the list of cases to run
  bool chunk = false;
};

// Payload cases that payload_batch can take together: the same problem (file, content, non-numeric
// overrides), substrate and numeric keys, in order.
bool batchable(const BatchCase& c) {
  if (c.kind() != StudyKind::payload) return false;
  for (std::size_t j = 0; j < c.set_count(); ++j)
    if (numeric_key(c.key(j)) && !batch_key(c.key(j))) return false;
  return true;
}
// `numeric` holds numeric_key() of each key of a's set (the keys are the same along a chunk).
bool same_group(const BatchCase& a, const BatchCase& b, const std::vector<char>& numeric) {
  if (a.group != b.group && (a.study() != b.study() || a.file() != b.file() || a.input_files() != b.input_files() ||
                             a.substrates() != b.substrates() || a.set_count() != b.set_count()))
    return false;
  const ParameterTable& ta = *a.group->parameters;
  const ParameterTable& tb = *b.group->parameters;
  for (std::size_t k = 0; k < a.set_count(); ++k) {
    if (&ta != &tb && a.key(k) != b.key(k)) return false;
    if (!numeric[k] && ta.text(a.row, k) != tb.text(b.row, k)) return false;
  }
  return true;
}

std::vector<Unit> plan_units(const std::vector<const BatchCase*>& todo) {
  std::vector<Unit> units;
  std::vector<char> numeric;  // of the keys of the first case of the last unit
  for (std::size_t k = 0; k < todo.size(); ++k) {
    if (!units.empty() && units.back().chunk && units.back().end - units.back().begin < kPayloadChunk &&
        todo[k]->kind() == StudyKind::payload && same_group(*todo[units.back().begin], *todo[k], numeric)) {
      ++units.back().end;
      continue;
    }
    units.push_back({k, k + 1, batchable(*todo[k])});
    numeric.clear();
    for (std::size_t j = 0; j < todo[k]->set_count(); ++j) numeric.push_back(numeric_key(todo[k]->key(j)));
  }
  return units;
}

void put_payload_outputs(std::string& out, const PayloadResult& r) {
  out = "{\"max_payload_kg\":";
  if (r.status == PayloadStatus::ok && std::isfinite(r.max_payload)) put_number(out, r.max_payload);
  else out += "null";
  out += '}';
}

// What the workers of a batch share: in the process's memory for threads, in a shared mapping for the worker
// processes of Ipopt cases (atomics of these sizes are lock-free, so they work across processes).
struct Shared {
  std::atomic<std::size_t> next{0};
  std::atomic<int> ok{0}, failed{0}, run{0}, timed_out{0}, abandoned{0};
  std::atomic<bool> halt{false};  // an error of the batch's own: no new case starts
  std::atomic<bool> fatal_set{false};
  char fatal[2048] = {};
  void fail(const std::string& why) {
    if (!fatal_set.exchange(true)) std::snprintf(fatal, sizeof fatal, "%s", why.c_str());
    halt = true;
  }
};

class Runner {
 public:
  Runner(const std::vector<const BatchCase*>& todo, const std::vector<Unit>& units, const fs::path& out, const BatchOptions& o,
         ProblemCache& cache, Shared& shared, Progress* progress)
      : todo_(todo), units_(units), out_(out), o_(o), cache_(cache), sh_(shared), progress_(progress) {}

  /// Takes units until none is left (or a stop), appending each finished case to journal/<name>.jsonl and
  /// to `outcomes` (one slot per case to run, by its place in the list; null in worker processes).
  void work(const std::string& name, std::vector<Outcome>* outcomes) {
    JournalWriter journal;
    auto record = [&](const std::string& lines) {
      try {
        if (!journal.is_open()) {
          // The journal's first write: its inputs line and the first records, in one write(2).
          journal = JournalWriter((out_ / "journal" / (name + ".jsonl")).string());
          journal.append(inputs_line(run_inputs()) + lines);
          return;
        }
        journal.append(lines);
      } catch (const std::exception& e) {
        throw BatchOutputError(e.what());
      }
    };
    auto cache = std::shared_ptr<ProblemCache>(&cache_, [](ProblemCache*) {});
    std::string lines;  // a chunk's records, the buffer kept from chunk to chunk
    try {
      for (;;) {
        if (batch_stop_flag().load() || sh_.halt.load()) break;
        const std::size_t k = sh_.next.fetch_add(1);
        if (k >= units_.size()) break;
        const Unit& u = units_[k];
        if (u.chunk) {
          run_chunk(u, record, outcomes, lines);
        } else if (!run_single(u.begin, cache, record, outcomes)) {
          break;
        }
      }
      journal.sync();  // the end of a worker is a checkpoint (docs/batch.md#the-journal)
    } catch (const BatchOutputError& e) {
      sh_.fail(e.what());
    } catch (const std::exception& e) {
      sh_.fail(e.what());
    }
  }

 private:
  // The input files of every case this run may take, with their hashes: a journal's inputs line.
  InputFiles run_inputs() const {
    InputFiles files;
    const CaseGroup* last = nullptr;
    for (const BatchCase* c : todo_) {
      if (c->group == last) continue;
      last = c->group;
      if (const auto& list = c->input_files())
        for (const auto& [f, h] : *list) files.emplace(f, h);
    }
    return files;
  }

  void count(const Outcome& o, std::vector<Outcome>* outcomes, std::size_t pos, Outcome&& moved) {
    const bool bad = o.status == "error";
    (bad ? sh_.failed : sh_.ok)++;
    ++sh_.run;
    if (progress_) progress_->tick(1, bad);
    if (outcomes) (*outcomes)[pos] = std::move(moved);
  }

  template <class Record>
  void finish(const BatchCase& c, const std::string& status, const json& outputs, const std::string& error, double seconds,
              Record& record, std::vector<Outcome>* outcomes, std::size_t pos, std::string* batch_lines = nullptr) {
    Outcome o;
    o.index = c.index;
    o.status = status;
    o.error = error;
    o.seconds = seconds;
    flatten_outputs(outputs, o.cells);
    const std::string line = case_record_line(c, status, outputs.dump(), error, seconds);
    if (batch_lines) *batch_lines += line;
    else record(line);
    const Outcome& ref = o;
    count(ref, outcomes, pos, std::move(o));
  }

  // A chunk of payload cases through payload_batch; a case it cannot take (a value the parser refuses, a
  // design outside the model's domain) runs alone through the parser's path, for the same message as
  // `screwprop payload`.
  template <class Record>
  void run_chunk(const Unit& u, Record& record, std::vector<Outcome>* outcomes, std::string& lines) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t n = u.end - u.begin;
    const BatchCase& c0 = *todo_[u.begin];
    std::vector<bool> alone(n, false);
    std::vector<PayloadPoint> points(n);
    std::shared_ptr<const Problem> base;
    std::optional<Substrate> sub;
    try {
      base = cache_.base(c0);
      sub = select_substrates(*base, {c0.substrates().at(0)}).front();
    } catch (const std::exception&) {
      std::fill(alone.begin(), alone.end(), true);  // each case then fails with the parser's message
    }
    if (base) {
      std::vector<BatchKey> keys;
      std::vector<std::size_t> at;  // the numeric keys' places in the set
      for (std::size_t j = 0; j < c0.set_count(); ++j)
        if (numeric_key(c0.key(j))) keys.push_back(*batch_key(c0.key(j))), at.push_back(j);
      std::vector<std::vector<double>> values(keys.size(), std::vector<double>(n));
      // By the value's number in the study's table: a grid repeats its values, each is parsed once.
      std::vector<std::unordered_map<std::uint32_t, double>> parsed(keys.size());
      for (std::size_t i = 0; i < n; ++i) {
        const BatchCase& c = *todo_[u.begin + i];
        for (std::size_t k = 0; k < keys.size(); ++k) {
          const std::uint32_t v = c.value_number(at[k]);
          if (const auto it = parsed[k].find(v); it != parsed[k].end()) {
            values[k][i] = it->second;
          } else {
            const std::string& name = c.key(at[k]);
            try {
              values[k][i] = parsed[k][v] = parse_value(name, std::string(c.value(at[k])), c0.file());
            } catch (const std::exception&) {
              alone[i] = true;
              values[k][i] = get_value(base->vehicle, name);
            }
          }
        }
      }
      std::vector<const double*> ptrs;
      for (const auto& col : values) ptrs.push_back(col.data());
      const DesignBatch batch{&base->vehicle, &*sub, keys, ptrs, n};
      payload_batch(batch, 0, n, points.data());
    }
    const double each = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / static_cast<double>(n);
    lines.clear();
    lines.reserve(n * 400);
    RecordParts parts;
    std::string outputs;
    std::atomic<bool> no_cancel{false};
    for (std::size_t i = 0; i < n; ++i) {
      const BatchCase& c = *todo_[u.begin + i];
      if (alone[i] || points[i].invalid) {
        const auto t1 = std::chrono::steady_clock::now();
        json r;
        std::string error;
        try {
          r = run_case(c, out_, cache_, no_cancel);
        } catch (const BatchOutputError&) {
          throw;
        } catch (const std::exception& e) {
          error = e.what();
        }
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
        if (error.empty()) finish(c, r.at("status").get<std::string>(), r.at("outputs"), "", s, record, outcomes, u.begin + i, &lines);
        else finish(c, "error", json::object(), error, s, record, outcomes, u.begin + i, &lines);
        continue;
      }
      const PayloadResult& r = points[i].payload;
      Outcome o;
      o.index = c.index;
      o.status = std::string(status_name(r.status));
      o.seconds = each;
      if (r.status == PayloadStatus::ok && std::isfinite(r.max_payload)) o.cells.push_back({max_payload_column(), false, r.max_payload, {}});
      put_payload_outputs(outputs, r);  // into a buffer kept across the chunk: no allocation a case
      append_case_record(lines, c, parts, o.status, outputs, "", each);
      const Outcome& ref = o;
      count(ref, outcomes, u.begin + i, std::move(o));
    }
    record(lines);  // one write(2) for the chunk: a kill loses at most the chunk in flight
  }

  static std::uint32_t max_payload_column() {
    static const std::uint32_t id = output_column("max_payload_kg");
    return id;
  }

  // One case on a thread of its own, so that its worker can stop waiting for it (the time limit, a second
  // signal). False when the worker should stop.
  template <class Record>
  bool run_single(std::size_t pos, std::shared_ptr<ProblemCache> cache, Record& record, std::vector<Outcome>* outcomes) {
    const BatchCase& c = *todo_[pos];
    const auto limit = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(o_.case_timeout));
    const auto start = std::chrono::steady_clock::now();
    auto cr = std::make_shared<CaseRun>();
    std::thread th;
    const fs::path out = out_;
    try {
      th = std::thread([cr, cache, &c, out] {
        json r;
        std::string error;
        std::exception_ptr output_error;
        try {
          r = run_case(c, out, *cache, cr->cancel);
        } catch (const BatchOutputError&) {
          output_error = std::current_exception();
        } catch (const std::exception& e) {
          error = e.what();
        } catch (...) {
          error = "unknown exception";
        }
        std::lock_guard<std::mutex> g(cr->m);
        cr->result = std::move(r);
        cr->error = std::move(error);
        cr->output_error = output_error;
        cr->finished = true;
        cr->cv.notify_all();
      });
    } catch (const std::system_error& e) {
      sh_.fail(fmt::format("cannot start a thread for case {}: {}", c.id(), e.what()));
      return false;
    }
    bool finished = false, timeout = false;
    {
      std::unique_lock<std::mutex> g(cr->m);
      const auto deadline = start + limit;
      while (!cr->finished) {
        if (batch_abandon_flag().load()) break;
        const auto now = std::chrono::steady_clock::now();
        if (now >= deadline) {
          timeout = true;
          break;
        }
        cr->cv.wait_until(g, std::min(deadline, now + std::chrono::milliseconds(100)));
      }
      finished = cr->finished;
    }
    if (!finished) {
      // Abandoned: told to stop at its next check, left to finish on its own. The case object and the
      // cache outlive it: the process leaves without destructors once a thread is abandoned.
      cr->cancel = true;
      th.detach();
      ++sh_.abandoned;
      if (!timeout) return false;  // a second signal: no record, --resume runs it
    } else {
      th.join();
    }
    if (cr->output_error) std::rethrow_exception(cr->output_error);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (timeout) {
      ++sh_.timed_out;
      finish(c, "error", json::object(), fmt::format("exceeded --case-timeout of {} s; abandoned", o_.case_timeout), seconds, record, outcomes, pos);
    } else if (!cr->error.empty()) {
      finish(c, "error", json::object(), cr->error, seconds, record, outcomes, pos);
    } else {
      finish(c, cr->result.at("status").get<std::string>(), cr->result.at("outputs"), "", seconds, record, outcomes, pos);
    }
    return true;
  }

  const std::vector<const BatchCase*>& todo_;
  const std::vector<Unit>& units_;
  fs::path out_;
  const BatchOptions& o_;
  ProblemCache& cache_;
  Shared& sh_;
  Progress* progress_;
};

// Ipopt cases need worker processes to run in parallel: Debian's Ipopt uses sequential MUMPS, whose global
// Fortran state allows one solve at a time per process. A case that names no solver runs its file's
// optimize.solver, unknown here: it goes to a process too, which suits any solver.
bool needs_process(const BatchCase& c) {
  return (c.kind() == StudyKind::optimize || c.kind() == StudyKind::tradeoff) && c.solver().value_or(SolverKind::ipopt) == SolverKind::ipopt;
}

// Worker processes: SIGINT/SIGTERM stop taking cases (the parent forwards the first signal as SIGTERM),
// SIGUSR1 (the parent's answer to a second signal) abandons the case in flight. A SIGTERM that reaches
// every process of a job at once (Slurm's scancel) thus stops them once, not twice.
extern "C" void on_worker_stop(int) { batch_stop_flag().store(true); }
extern "C" void on_worker_abandon(int) {
  batch_stop_flag().store(true);
  batch_abandon_flag().store(true);
}

void run_in_processes(int jobs, const std::vector<const BatchCase*>& todo, const std::vector<Unit>& units, const fs::path& out,
                      const BatchOptions& o, ProblemCache& cache, Shared& totals, Progress& progress, BatchSummary& s) {
  void* mem = ::mmap(nullptr, sizeof(Shared), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (mem == MAP_FAILED) {
    totals.fail(fmt::format("cannot map memory for the worker processes: {}", std::strerror(errno)));
    return;
  }
  Shared* sh = new (mem) Shared();
  std::fflush(nullptr);  // no buffered output duplicated into the children
  std::vector<pid_t> pids;
  const pid_t parent = ::getpid();
  for (int w = 0; w < jobs && static_cast<std::size_t>(w) < units.size(); ++w) {
    const pid_t pid = ::fork();
    if (pid < 0) {
      if (pids.empty()) totals.fail(fmt::format("cannot start a worker process: {}", std::strerror(errno)));
      else s.notes.push_back(fmt::format("started {} of {} worker processes: {}", pids.size(), jobs, std::strerror(errno)));
      break;
    }
    if (pid == 0) {
      // A worker dies with its parent: a SIGKILL of the batch loses the cases in flight, and leaves no
      // process behind holding the folder's lock.
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) std::_Exit(1);
      struct sigaction sa {};
      sigemptyset(&sa.sa_mask);
      sa.sa_handler = on_worker_stop;
      sigaction(SIGINT, &sa, nullptr);
      sigaction(SIGTERM, &sa, nullptr);
      sa.sa_handler = on_worker_abandon;
      sigaction(SIGUSR1, &sa, nullptr);
      Runner runner(todo, units, out, o, cache, *sh, nullptr);
      runner.work(fmt::format("p{}", w + 1), nullptr);
      std::_Exit(0);  // no destructors: an abandoned case thread may still run
    }
    pids.push_back(pid);
  }
  int forwarded = 0, seen_done = 0, seen_failed = 0;
  std::size_t alive = pids.size();
  std::vector<bool> reaped(pids.size(), false);
  while (alive > 0) {
    const int level = batch_abandon_flag().load() ? 2 : batch_stop_flag().load() ? 1 : 0;
    for (; forwarded < level; ++forwarded)
      for (std::size_t k = 0; k < pids.size(); ++k)
        if (!reaped[k]) ::kill(pids[k], forwarded == 0 ? SIGTERM : SIGUSR1);
    for (std::size_t k = 0; k < pids.size(); ++k) {
      if (reaped[k]) continue;
      int status = 0;
      const pid_t r = ::waitpid(pids[k], &status, WNOHANG);
      if (r == pids[k]) {
        reaped[k] = true;
        --alive;
        if (WIFSIGNALED(status)) totals.fail(fmt::format("worker process {} died of signal {}", pids[k], WTERMSIG(status)));
      }
    }
    const int d = sh->run.load(), f = sh->failed.load();
    progress.tick(d - seen_done, f - seen_failed);
    seen_done = d, seen_failed = f;
    if (alive > 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  totals.ok += sh->ok.load();
  totals.failed += sh->failed.load();
  totals.run += sh->run.load();
  totals.timed_out += sh->timed_out.load();
  if (sh->fatal_set.load()) totals.fail(sh->fatal);
  sh->~Shared();
  ::munmap(mem, sizeof(Shared));
}
}  // namespace

void install_batch_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

BatchSummary run_batch(const Manifest& m, const BatchOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path out(o.out), journal_dir = out / "journal";
  if (o.jobs < 1 || o.jobs > kMaxJobs) throw ConfigError("-j", "-j", 0, fmt::format("{} jobs: give 1 to {}", o.jobs, kMaxJobs));
  if (!(o.case_timeout > 0)) throw ConfigError("--case-timeout", "--case-timeout", 0, "needs a time limit > 0 s");
  try {
    fs::create_directories(journal_dir);
  } catch (const std::exception& e) {
    throw BatchOutputError(fmt::format("cannot create {}: {}", journal_dir.string(), e.what()));
  }
  const FolderLock lock(out);
  if (!o.resume && (!fs::is_empty(journal_dir) || (fs::is_directory(out / "cases") && !fs::is_empty(out / "cases"))))
    throw ConfigError("--out", "--out", 0,
                      fmt::format("{} already holds batch results: pass --resume to finish that batch, or another --out", o.out));
  if (o.resume) check_same_batch(out, m, o);

  BatchSummary s;
  std::vector<const BatchCase*> selected;
  for (const auto& c : m.cases)
    if (c.index % o.shard_count == o.shard_index - 1) selected.push_back(&c);
  s.selected = static_cast<int>(selected.size());
  std::vector<Outcome> outcomes;
  if (o.resume) outcomes = resume_journal(out, selected, s);
  std::vector<const BatchCase*> threaded, forked;
  {
    std::unordered_set<int> done;
    for (const Outcome& oc : outcomes) done.insert(oc.index);
    for (const BatchCase* c : selected) {
      if (done.count(c->index)) ++s.skipped;
      else (o.jobs > 1 && needs_process(*c) ? forked : threaded).push_back(c);
    }
  }
  write_output(out / "provenance.json", provenance(m, o, s.selected).dump(2) + "\n", true);

  Shared shared;
  ProblemCache cache(m.problems);
  std::vector<Outcome> ran;
  {
    Progress progress(static_cast<int>(threaded.size() + forked.size()), o.quiet);
    const std::vector<Unit> units = plan_units(threaded);
    Runner runner(threaded, units, out, o, cache, shared, &progress);
    const int threads = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(o.jobs), std::max<std::size_t>(units.size(), 1)));
    // One slot per case, by its place in `threaded`, filled by whichever worker runs it (index -1: not run).
    ran.resize(threaded.size());
    for (Outcome& oc : ran) oc.index = -1;
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) {
      try {
        pool.emplace_back([&, t] { runner.work(fmt::format("t{}", t + 1), &ran); });
      } catch (const std::system_error& e) {
        if (pool.empty()) shared.fail(fmt::format("cannot start a worker thread: {}", e.what()));
        else s.notes.push_back(fmt::format("started {} of {} worker threads: {}", pool.size(), threads, e.what()));
        break;
      }
    }
    for (auto& t : pool) t.join();
    if (!forked.empty() && !shared.halt.load() && !batch_stop_flag().load() && shared.abandoned.load() == 0) {
      const std::vector<Unit> proc_units = plan_units(forked);
      run_in_processes(o.jobs, forked, proc_units, out, o, cache, shared, progress, s);
      // Their outcomes, from their journals.
      for (const fs::path& f : journal_files(out)) {
        if (f.filename().string().rfind('p', 0) != 0) continue;
        try {
          std::shared_ptr<const InputFiles> inputs;
          for (const auto& line : read_journal(f.string()).lines) {
            CaseRecordCheck check = read_case_record(line, inputs);
            if (check.inputs_line) inputs = std::move(check.inputs);
            else if (check.record) outcomes.push_back(std::move(check.record->outcome));
          }
        } catch (const std::exception& e) {
          shared.fail(e.what());
        }
      }
    }
  }
  s.run = shared.run;
  s.ok = shared.ok;
  s.failed = shared.failed;
  s.timed_out = shared.timed_out;
  s.abandoned = shared.abandoned;
  s.error = shared.fatal_set.load() ? std::string(shared.fatal) : "";
  s.interrupted = batch_stop_flag().load() && static_cast<std::size_t>(s.run) < threaded.size() + forked.size();
  try {
    // A case's index is its place in m.cases.
    std::vector<std::pair<const BatchCase*, const Outcome*>> rows;
    rows.reserve(outcomes.size() + ran.size());
    for (const Outcome& oc : ran)
      if (oc.index >= 0) rows.emplace_back(&m.cases[static_cast<std::size_t>(oc.index)], &oc);
    for (const Outcome& oc : outcomes) {
      if (oc.index < 0 || static_cast<std::size_t>(oc.index) >= m.cases.size() || oc.index % o.shard_count != o.shard_index - 1)
        throw std::out_of_range(fmt::format("a record of case {}, which this shard does not select", oc.index));
      rows.emplace_back(&m.cases[static_cast<std::size_t>(oc.index)], &oc);
    }
    write_tables_from(out, rows);
    s.rows = static_cast<int>(rows.size());
    s.table = summary_lines(rows);
  } catch (const std::exception& e) {
    s.error += (s.error.empty() ? "" : "; then ") + std::string("writing the tables: ") + e.what();
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json sum{{"selected", s.selected}, {"skipped_done", s.skipped}, {"run", s.run}, {"ok", s.ok}, {"failed", s.failed},
           {"redone_changed", s.redone_changed}, {"redone_corrupt", s.redone_corrupt}, {"removed", s.removed},
           {"timed_out", s.timed_out}, {"interrupted", s.interrupted}, {"error", s.error.empty() ? json(nullptr) : json(s.error)},
           {"seconds", s.seconds}};
  try {
    write_output(out / "summary.json", sum.dump(2) + "\n", true);
  } catch (const std::exception& e) {
    s.error += (s.error.empty() ? "" : "; then ") + std::string(e.what());
  }
  return s;
}

int write_tables(const std::string& dir) {
  const JournalScan scan = scan_journals(dir);
  if (!scan.problems.empty()) throw ConfigError(dir, "", 0, fmt::format("invalid journal records: {}", fmt::join(scan.problems, ", ")));
  std::vector<std::pair<const CaseDescription*, const Outcome*>> rows;
  for (const ScannedRecord& r : scan.records) rows.emplace_back(&r.record.description, &r.record.outcome);
  write_tables_from(dir, rows);
  return static_cast<int>(rows.size());
}

MergeResult merge_batches(const std::vector<std::string>& dirs, const std::string& out, bool allow_partial) {
  MergeResult result;
  auto problem = [&](const std::string& where, const std::string& what) {
    if (!allow_partial) throw ConfigError(where, "", 0, what + " (--allow-partial merges what there is)");
    result.warnings.push_back(where + ": " + what);
  };
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out)))
    throw ConfigError(out, "--out", 0, "is not empty: merge into a new folder");

  // The shards: one manifest (by its digest), one shard count, each K once, each complete.
  std::string digest, manifest;
  int count = 0;
  std::set<int> seen;
  json prov{{"merged_from", json::array()}};
  std::vector<JournalScan> scans;
  for (const auto& d : dirs) {
    if (!fs::is_directory(fs::path(d) / "journal")) throw ConfigError(d, "", 0, "not a batch folder (no journal/)");
    json p;
    try {
      p = json::parse(read_text(fs::path(d) / "provenance.json"));
      if (!p.is_object()) throw std::runtime_error("not an object");
    } catch (const std::exception& e) {
      throw ConfigError(d, "provenance.json", 0, fmt::format("missing or unreadable ({}): not a batch folder", e.what()));
    }
    const std::string dg = p.value("cases_fnv1a", std::string()), name = p.value("manifest", std::string("?"));
    const int k = p.value("shard_index", 0), n = p.value("shard_count", 0);
    if (dg.empty() || k < 1 || n < 1 || k > n) throw ConfigError(d, "provenance.json", 0, "carries no manifest digest and shard (written by an older screwprop?)");
    if (digest.empty()) digest = dg, manifest = name, count = n;
    if (dg != digest) throw ConfigError(d, "", 0, fmt::format("is a batch of another manifest (or other inputs) than {}: {} vs {}", dirs.front(), dg, digest));
    if (n != count) throw ConfigError(d, "", 0, fmt::format("is shard {}/{}, but {} is of {} shards", k, n, dirs.front(), count));
    if (!seen.insert(k).second) throw ConfigError(d, "", 0, fmt::format("shard {}/{} is given twice", k, n));
    JournalScan scan = scan_journals(d);
    if (!scan.problems.empty())
      problem(d, fmt::format("{} invalid journal record{}: {}", scan.problems.size(), scan.problems.size() == 1 ? "" : "s",
                             fmt::join(scan.problems, ", ")));
    const int selected = p.value("cases_selected", -1);
    if (static_cast<int>(scan.records.size()) != selected)
      problem(d, fmt::format("shard {}/{} holds {} of its {} cases", k, n, scan.records.size(), selected));
    prov["merged_from"].push_back({{"folder", d}, {"provenance", p}});
    scans.push_back(std::move(scan));
  }
  std::vector<std::string> missing;
  for (int k = 1; k <= count; ++k)
    if (!seen.count(k)) missing.push_back(fmt::format("{}/{}", k, count));
  if (!missing.empty()) problem(out, fmt::format("shard{} {} of manifest {} missing", missing.size() == 1 ? "" : "s", fmt::join(missing, ", "), manifest));

  try {
    fs::create_directories(fs::path(out) / "journal");
  } catch (const std::exception& e) {
    throw BatchOutputError(fmt::format("cannot create {}: {}", out, e.what()));
  }
  const FolderLock lock{fs::path(out)};
  std::string merged;
  std::vector<std::pair<const CaseDescription*, const Outcome*>> rows;
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    const std::string* last_inputs = nullptr;  // each shard's records after their own inputs lines
    for (const ScannedRecord& r : scans[k].records) {
      append_scanned(merged, r, last_inputs);
      rows.emplace_back(&r.record.description, &r.record.outcome);
    }
    const fs::path d(dirs[k]);
    for (const char* sub : kCsvFolders)
      if (fs::exists(d / sub))
        for (const auto& e : fs::directory_iterator(d / sub))
          if (!is_temporary(e.path())) write_output(fs::path(out) / sub / e.path().filename(), read_text(e.path()), false);
  }
  write_output(fs::path(out) / "journal" / "done.jsonl", merged, true);
  prov["cases_fnv1a"] = digest;
  prov["manifest"] = manifest;
  prov["complete"] = result.warnings.empty();
  write_output(fs::path(out) / "provenance.json", prov.dump(2) + "\n", true);
  write_tables_from(out, rows);
  result.cases = static_cast<int>(rows.size());
  return result;
}

}  // namespace screwprop
