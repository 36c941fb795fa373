#include "screwprop/batch/batch_runner.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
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

#include "case_file.hpp"
#include "screwprop/batch/uncertainty.hpp"
#include "screwprop/config/optimize_section.hpp"
#include "screwprop/config/problem_file.hpp"
#include "screwprop/config/replay_file.hpp"
#include "screwprop/io/atomic_file.hpp"
#include "screwprop/model/check.hpp"
#include "screwprop/optimize/design_optimizer.hpp"
#include "screwprop/report/json.hpp"
#include "screwprop/study/sweep.hpp"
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

const char* const kCsvFolders[] = {"sweeps", "replays", "uncertainty"};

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

// Problems parsed once per worker; a parameter set of numeric keys is applied to a copy of the vehicle,
// anything else (options, substrate keys) goes through the parser with --set overrides.
class ProblemCache {
 public:
  const Problem& base(const std::string& file) {
    auto it = cache_.find(file);
    if (it == cache_.end()) it = cache_.emplace(file, load_problem(file)).first;
    return it->second;
  }
  Problem with(const BatchCase& c) {
    bool numeric = true;
    for (const auto& [k, v] : c.sets) numeric = numeric && find_problem_key(k) && k != "drive.pitch_angle" && k != "drive.pitch_length";
    if (!numeric) return load_problem(c.file, c.overrides());
    Problem p = base(c.file);
    for (const auto& [k, v] : c.sets) set_value(p.vehicle, k, parse_value(k, v, c.file));
    check_vehicle(p.vehicle, c.file + " (" + c.label() + ")");
    return p;
  }

 private:
  std::map<std::string, Problem> cache_;
};

json run_case(const BatchCase& c, const fs::path& out, ProblemCache& cache, const std::atomic<bool>& cancel) {
  json outputs = json::object();
  std::string status = "ok";
  auto one_substrate = [&](const Problem& p) { return select_substrates(p, {c.substrates.at(0)}).front(); };
  // The case's CSV, named by its slot; not written by a case abandoned meanwhile.
  auto write_csv = [&](const char* folder, const std::string& text) {
    const std::string csv = (fs::path(folder) / (c.slot + ".csv")).string();
    check_cancel(cancel);
    write_output(out / csv, text, false);
    return csv;
  };
  switch (c.kind) {
    case StudyKind::check: {
      const Problem p = cache.with(c);
      const CheckResult r = check_design(p.vehicle, one_substrate(p));
      outputs = {{"utilization", r.utilization}, {"tau_max_pa", r.tau_max}, {"strength_pa", r.strength},
                 {"normal_force_n", r.steady.normal_force}, {"motor_torque_nm", r.steady.motor_torque}, {"fails", r.fails}};
      break;
    }
    case StudyKind::payload: {
      const Problem p = cache.with(c);
      const PayloadResult r = max_payload(p.vehicle, one_substrate(p));
      status = std::string(status_name(r.status));
      outputs = {{"max_payload_kg", r.status == PayloadStatus::ok ? json(r.max_payload) : json(nullptr)}};
      break;
    }
    case StudyKind::sweep: {
      const Problem p = cache.with(c);
      const SweepAxis x = parse_axis(c.sweep_x, p.vehicle, "x"), y = parse_axis(c.sweep_y, p.vehicle, "y");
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
      const std::vector<Substrate> subs = select_substrates(p, c.substrates);
      SolveOptions so;
      so.starts = sec.starts.value_or(1);
      so.seed = sec.seed.value_or(1u);
      so.exact_hessian = sec.exact_hessian.value_or(true);
      const DesignResult r = optimize_design(p.vehicle, subs, sec.spec, c.solver.value_or(sec.solver.value_or(kDefaultSolver)), so);
      json j = to_json(r, c.all_terrain ? "all_terrain" : c.substrates.at(0));
      j.erase("seconds");  // timings live in timings.csv, so that results.csv is the same whatever -j is
      status = j.at("status").get<std::string>();
      outputs = j;
      break;
    }
    case StudyKind::replay: {
      const ReplayFile rf = load_replay(c.file, c.overrides());
      const ReplaySettings& st = rf.input.settings;
      if (!(st.duration / st.output_interval <= static_cast<double>(kMaxReplaySamples)))
        throw ConfigError(c.file, "output_interval", 0,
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
    case StudyKind::uncertainty: {
      const Problem p = cache.with(c);
      // The substrate file's own distributions stand in for the keys the manifest leaves out.
      UncertaintySpec spec = c.uncertainty;
      const Substrate sub = one_substrate(p);
      if (const auto it = p.substrate_distributions.find(sub.name); it != p.substrate_distributions.end())
        for (const auto& [key, d] : it->second) spec.distributions.try_emplace(key, d);
      const ReliabilityResult r = reliability_study(p.vehicle, sub, spec, &cancel);
      const std::string csv = write_csv("uncertainty", reliability_csv(r));
      outputs = {{"nominal_payload_kg", std::isfinite(r.nominal_payload) ? json(r.nominal_payload) : json(nullptr)},
                 {"reliable_payload_kg", std::isfinite(r.reliable_payload) ? json(r.reliable_payload) : json(nullptr)},
                 {"reliability", c.uncertainty.reliability},
                 {"probability_of_failure_at_nominal", r.probability_at_nominal},
                 {"samples", r.sample_payloads.size()},
                 {"rejected_draws", r.rejected},
                 {"csv", csv}};
      break;
    }
  }
  return {{"status", status}, {"outputs", outputs}};
}

json case_header(const BatchCase& c) {
  json inputs = json::object();
  for (const auto& [file, hash] : c.input_files) inputs[file] = hash;
  return {{"index", c.index},
          {"id", c.id},
          {"study", c.study},
          {"kind", std::string(study_kind_name(c.kind))},
          {"file", c.file},
          {"substrate", c.substrate_label()},
          {"substrates", c.substrates},
          {"solver", c.solver_name()},
          {"parameters", c.label()},
          {"overrides", c.overrides()},
          {"inputs", inputs}};
}

std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

bool is_temporary(const fs::path& p) { return p.filename().string().find(".tmp.") != std::string::npos; }

// The slot of a case file name "<slot>-<content>.json" (or of a CSV "<slot>.csv").
std::string slot_of_id(const std::string& id) {
  const auto dash = id.rfind('-');
  return dash == std::string::npos || dash == 0 ? id : id.substr(0, dash);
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
  void tick(bool failed) {
    ++done_;
    if (failed) ++failed_;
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
    const int width = 30, filled = total_ ? width * d / total_ : width;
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
  std::map<std::string, std::pair<int, std::set<std::string>>> per_study;
  for (const auto& c : m.cases) {
    auto& [count, keys] = per_study[c.study];
    ++count;
    for (const auto& [k, v] : c.sets) keys.insert(k);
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
            {"overrides", "none on the command line; each case's parameter set is in cases/<id>.json (overrides)"},
            {"studies", studies},
            {"options",
             {{"jobs", o.jobs}, {"shard", fmt::format("{}/{}", o.shard_index, o.shard_count)}, {"resume", o.resume},
              {"case_timeout_s", o.case_timeout}, {"max_cases", o.max_cases}}},
            {"cases_in_manifest", m.cases.size()},
            {"cases_selected", selected}};
  std::set<std::string> files(m.inputs.begin(), m.inputs.end());
  for (const auto& c : m.cases)
    for (const auto& [f, h] : c.input_files) files.insert(f);
  for (const auto& f : files) prov["inputs"].push_back({{"file", f}, {"fnv1a", fmt::format("{:016x}", fnv1a(read_text(f)))}});
  return prov;
}

// What changed in a case's inputs since `old` was written: the files whose content differs, or its settings.
std::string change_reason(const CaseRecord& old, const BatchCase& c) {
  std::vector<std::string> files;
  for (const auto& [f, h] : c.input_files) {
    const auto it = old.input_files.find(f);
    if (it == old.input_files.end() || it->second != h) files.push_back(fs::path(f).filename().string());
  }
  if (!files.empty()) return fmt::format("{} changed", fmt::join(files, ", "));
  if (old.input_files.empty()) return "written by an older screwprop";
  return "settings changed (uncertainty block or screwprop version)";
}

// Resume: sorts the case files of the folder into current ones (returned, by id), and removes the rest,
// noting why: stale (inputs changed: redone), corrupt (redone), or of a case no longer in the manifest.
std::set<std::string> sort_case_files(const fs::path& cases_dir, const fs::path& out, const std::vector<const BatchCase*>& selected,
                                      BatchSummary& s) {
  std::map<std::string, const BatchCase*> by_id, by_slot;
  for (const BatchCase* c : selected) by_id[c->id] = c, by_slot[c->slot] = c;
  std::set<std::string> done;
  std::map<std::string, int> reasons;
  std::vector<std::string> corrupt;
  for (const auto& e : fs::directory_iterator(cases_dir)) {
    const fs::path p = e.path();
    if (is_temporary(p)) {
      fs::remove(p);  // a write that a killed batch never renamed
      continue;
    }
    if (p.extension() != ".json") continue;
    const CaseFileCheck check = read_case_file(p);
    const std::string id = p.stem().string();
    if (!check.record) {
      corrupt.push_back(fmt::format("{} ({})", p.filename().string(), check.problem));
      fs::remove(p);
      continue;
    }
    const auto it = by_id.find(id);
    if (it != by_id.end() && check.record->row.index == it->second->index) {
      done.insert(id);
      continue;
    }
    const auto slot = by_slot.find(slot_of_id(id));
    if (slot != by_slot.end()) {
      ++s.redone_changed;
      ++reasons[change_reason(*check.record, *slot->second)];
    } else {
      ++s.removed;
    }
    fs::remove(p);
  }
  // A CSV belongs to a current case or to none: stale ones go, and a case to be run starts without one.
  for (const char* folder : kCsvFolders) {
    if (!fs::exists(out / folder)) continue;
    for (const auto& e : fs::directory_iterator(out / folder)) {
      const auto it = by_slot.find(e.path().stem().string());
      if (is_temporary(e.path()) || it == by_slot.end() || !done.count(it->second->id)) fs::remove(e.path());
    }
  }
  s.redone_corrupt = static_cast<int>(corrupt.size());
  if (s.redone_changed) {
    std::vector<std::string> why;
    for (const auto& [r, n] : reasons) why.push_back(fmt::format("{}: {}", r, n));
    s.notes.push_back(fmt::format("resume: {} finished case{} redone because {} inputs changed ({})", s.redone_changed,
                                  s.redone_changed == 1 ? "" : "s", s.redone_changed == 1 ? "its" : "their", fmt::join(why, "; ")));
  }
  if (!corrupt.empty())
    s.notes.push_back(fmt::format("resume: {} unreadable or incomplete case file{} redone: {}", corrupt.size(), corrupt.size() == 1 ? "" : "s",
                                  fmt::join(corrupt, ", ")));
  if (s.removed)
    s.notes.push_back(fmt::format("resume: {} case file{} of cases no longer in the manifest removed", s.removed, s.removed == 1 ? "" : "s"));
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
    return;  // unreadable provenance: the case files decide, one by one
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
  const fs::path out(o.out), cases_dir = out / "cases";
  if (o.jobs < 1 || o.jobs > kMaxJobs) throw ConfigError("-j", "-j", 0, fmt::format("{} jobs: give 1 to {}", o.jobs, kMaxJobs));
  if (!(o.case_timeout > 0)) throw ConfigError("--case-timeout", "--case-timeout", 0, "needs a time limit > 0 s");
  try {
    fs::create_directories(cases_dir);
  } catch (const std::exception& e) {
    throw BatchOutputError(fmt::format("cannot create {}: {}", cases_dir.string(), e.what()));
  }
  const FolderLock lock(out);
  if (!o.resume && !fs::is_empty(cases_dir))
    throw ConfigError("--out", "--out", 0,
                      fmt::format("{} already holds batch results: pass --resume to finish that batch, or another --out", o.out));
  if (o.resume) check_same_batch(out, m, o);

  BatchSummary s;
  std::vector<const BatchCase*> selected;
  for (const auto& c : m.cases)
    if (c.index % o.shard_count == o.shard_index - 1) selected.push_back(&c);
  s.selected = static_cast<int>(selected.size());
  const std::set<std::string> done = sort_case_files(cases_dir, out, selected, s);
  std::vector<const BatchCase*> todo;
  for (const BatchCase* c : selected) {
    if (done.count(c->id)) ++s.skipped;
    else todo.push_back(c);
  }
  write_output(out / "provenance.json", provenance(m, o, s.selected).dump(2) + "\n", true);

  std::atomic<std::size_t> next{0};
  std::atomic<int> ok{0}, failed{0}, run{0}, timed_out{0}, abandoned{0};
  std::atomic<bool> halt{false};  // an error of the batch's own: no new case starts
  std::mutex error_mutex;
  std::string fatal;
  auto fail_batch = [&](const std::string& why) {
    std::lock_guard<std::mutex> g(error_mutex);
    if (fatal.empty()) fatal = why;
    halt = true;
  };
  const auto limit = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(o.case_timeout));
  {
    Progress progress(static_cast<int>(todo.size()), o.quiet);
    auto worker = [&] {
      auto cache = std::make_shared<ProblemCache>();
      for (;;) {
        if (batch_stop_flag().load() || halt.load()) return;
        const std::size_t k = next.fetch_add(1);
        if (k >= todo.size()) return;
        const BatchCase& c = *todo[k];
        const auto start = std::chrono::steady_clock::now();
        auto cr = std::make_shared<CaseRun>();
        std::thread th;
        try {
          th = std::thread([cr, cache, c, out] {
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
          fail_batch(fmt::format("cannot start a thread for case {}: {}", c.id, e.what()));
          return;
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
          // Abandoned: told to stop at its next check, left to finish on its own; its cache goes with it.
          cr->cancel = true;
          th.detach();
          ++abandoned;
          cache = std::make_shared<ProblemCache>();
          if (!timeout) return;  // a second signal: no case file, --resume runs it
        } else {
          th.join();
        }
        if (cr->output_error) {
          try {
            std::rethrow_exception(cr->output_error);
          } catch (const std::exception& e) {
            fail_batch(e.what());
          }
          return;
        }
        json j = case_header(c);
        if (timeout) {
          ++timed_out;
          j["status"] = "error";
          j["outputs"] = json::object();
          j["error"] = fmt::format("exceeded --case-timeout of {} s; abandoned", o.case_timeout);
        } else if (!cr->error.empty()) {
          j["status"] = "error";
          j["outputs"] = json::object();
          j["error"] = cr->error;
        } else {
          j["status"] = cr->result.at("status");
          j["outputs"] = cr->result.at("outputs");
          j["error"] = nullptr;
        }
        j["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const bool bad = j.at("status") == "error";
        // One file per finished case, written whole or not at all: a killed batch loses no finished case.
        try {
          write_output(cases_dir / (c.id + ".json"), j.dump(1) + "\n", false);
        } catch (const std::exception& e) {
          fail_batch(e.what());
          return;
        }
        (bad ? failed : ok)++;
        ++run;
        progress.tick(bad);
      }
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < o.jobs; ++t) {
      try {
        pool.emplace_back(worker);
      } catch (const std::system_error& e) {
        if (pool.empty()) fail_batch(fmt::format("cannot start a worker thread: {}", e.what()));
        else s.notes.push_back(fmt::format("started {} of {} worker threads: {}", pool.size(), o.jobs, e.what()));
        break;
      }
    }
    for (auto& t : pool) t.join();
  }
  s.run = run;
  s.ok = ok;
  s.failed = failed;
  s.timed_out = timed_out;
  s.abandoned = abandoned;
  s.error = fatal;
  s.interrupted = batch_stop_flag().load() && static_cast<std::size_t>(s.run) < todo.size();
  try {
    s.rows = write_tables(o.out);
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

std::vector<ResultRow> write_tables(const std::string& dir) {
  std::vector<ResultRow> rows;
  for (const auto& e : fs::directory_iterator(fs::path(dir) / "cases")) {
    if (e.path().extension() != ".json" || is_temporary(e.path())) continue;
    CaseFileCheck check = read_case_file(e.path());
    if (!check.record) throw ConfigError(e.path().string(), "", 0, "not a valid case file: " + check.problem);
    rows.push_back(std::move(check.record->row));
  }
  std::sort(rows.begin(), rows.end(), [](const ResultRow& a, const ResultRow& b) { return a.index < b.index; });
  for (std::size_t k = 1; k < rows.size(); ++k)
    if (rows[k].index == rows[k - 1].index)
      throw ConfigError(dir, "", 0, fmt::format("two case files of case {}: {} and {}", rows[k].index, rows[k - 1].id, rows[k].id));
  std::string results = "index,id,study,kind,file,substrate,solver,parameters,status,primary_output,primary_value,outputs,error\n";
  std::string timings = "index,id,seconds\n";
  for (const auto& r : rows) {
    results += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r.index, r.id, csv_field(r.study), r.kind, csv_field(r.file),
                           csv_field(r.substrate), r.solver, csv_field(r.parameters), r.status, r.primary_output, r.primary_value,
                           csv_field(r.outputs), csv_field(r.error));
    timings += fmt::format("{},{},{:.6f}\n", r.index, r.id, r.seconds);
  }
  write_output(fs::path(dir) / "results.csv", results, true);
  write_output(fs::path(dir) / "timings.csv", timings, true);
  return rows;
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
  std::vector<std::pair<fs::path, std::vector<fs::path>>> sources;  // folder, its valid case files
  for (const auto& d : dirs) {
    const fs::path src = fs::path(d) / "cases";
    if (!fs::is_directory(src)) throw ConfigError(d, "", 0, "not a batch folder (no cases/)");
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
    std::vector<fs::path> files;
    std::vector<std::string> bad;
    for (const auto& e : fs::directory_iterator(src)) {
      if (e.path().extension() != ".json" || is_temporary(e.path())) continue;
      const CaseFileCheck check = read_case_file(e.path());
      if (check.record) files.push_back(e.path());
      else bad.push_back(fmt::format("{} ({})", e.path().filename().string(), check.problem));
    }
    if (!bad.empty()) problem(d, fmt::format("{} invalid case file{}: {}", bad.size(), bad.size() == 1 ? "" : "s", fmt::join(bad, ", ")));
    const int selected = p.value("cases_selected", -1);
    if (static_cast<int>(files.size()) != selected)
      problem(d, fmt::format("shard {}/{} holds {} of its {} cases", k, n, files.size(), selected));
    prov["merged_from"].push_back({{"folder", d}, {"provenance", p}});
    sources.emplace_back(d, std::move(files));
  }
  std::vector<std::string> missing;
  for (int k = 1; k <= count; ++k)
    if (!seen.count(k)) missing.push_back(fmt::format("{}/{}", k, count));
  if (!missing.empty()) problem(out, fmt::format("shard{} {} of manifest {} missing", missing.size() == 1 ? "" : "s", fmt::join(missing, ", "), manifest));

  try {
    fs::create_directories(fs::path(out) / "cases");
  } catch (const std::exception& e) {
    throw BatchOutputError(fmt::format("cannot create {}: {}", out, e.what()));
  }
  const FolderLock lock{fs::path(out)};
  for (const auto& [d, files] : sources) {
    for (const auto& f : files) write_output(fs::path(out) / "cases" / f.filename(), read_text(f), false);
    for (const char* sub : kCsvFolders)
      if (fs::exists(d / sub))
        for (const auto& e : fs::directory_iterator(d / sub))
          if (!is_temporary(e.path())) write_output(fs::path(out) / sub / e.path().filename(), read_text(e.path()), false);
  }
  prov["cases_fnv1a"] = digest;
  prov["manifest"] = manifest;
  prov["complete"] = result.warnings.empty();
  write_output(fs::path(out) / "provenance.json", prov.dump(2) + "\n", true);
  result.rows = write_tables(out);
  return result;
}

}  // namespace screwprop
