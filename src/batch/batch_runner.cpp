#include "screwprop/batch/batch_runner.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "screwprop/batch/uncertainty.hpp"
#include "screwprop/report/json.hpp"
#include "screwprop/study/sweep.hpp"
#include "screwprop/config/optimize_section.hpp"
#include "screwprop/config/problem_file.hpp"
#include "screwprop/config/replay_file.hpp"
#include "screwprop/io/atomic_file.hpp"
#include "screwprop/model/check.hpp"
#include "screwprop/optimize/design_optimizer.hpp"
#include "screwprop/version.hpp"

namespace screwprop {
namespace fs = std::filesystem;
using nlohmann::json;

std::atomic<bool>& batch_stop_flag() {
  static std::atomic<bool> flag{false};
  return flag;
}

namespace {
extern "C" void on_stop_signal(int) { batch_stop_flag().store(true); }

std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Problems parsed once per thread; a parameter set of numeric keys is applied to a copy of the vehicle,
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
    if (!numeric) {
      std::vector<std::string> sets;
      for (const auto& [k, v] : c.sets) sets.push_back(k + "=" + v);
      return load_problem(c.file, sets);
    }
    Problem p = base(c.file);
    for (const auto& [k, v] : c.sets) set_value(p.vehicle, k, parse_value(k, v, c.file));
    check_vehicle(p.vehicle, c.file + " (" + c.label() + ")");
    return p;
  }

 private:
  std::map<std::string, Problem> cache_;
};

json run_case(const BatchCase& c, const std::string& out, ProblemCache& cache) {
  json outputs = json::object();
  std::string status = "ok";
  switch (c.kind) {
    case StudyKind::check: {
      const Problem p = cache.with(c);
      const CheckResult r = check_design(p.vehicle, select_substrates(p, {c.substrate}).front());
      outputs = {{"utilization", r.utilization}, {"tau_max_pa", r.tau_max}, {"strength_pa", r.strength},
                 {"normal_force_n", r.steady.normal_force}, {"motor_torque_nm", r.steady.motor_torque}, {"fails", r.fails}};
      break;
    }
    case StudyKind::payload: {
      const Problem p = cache.with(c);
      const PayloadResult r = max_payload(p.vehicle, select_substrates(p, {c.substrate}).front());
      status = std::string(status_name(r.status));
      outputs = {{"max_payload_kg", r.status == PayloadStatus::ok ? json(r.max_payload) : json(nullptr)}};
      break;
    }
    case StudyKind::sweep: {
      const Problem p = cache.with(c);
      const SweepAxis x = parse_axis(c.sweep_x, p.vehicle, "x"), y = parse_axis(c.sweep_y, p.vehicle, "y");
      const auto points = run_sweep(p.vehicle, select_substrates(p, {c.substrate}).front(), x, y);
      const std::string csv = (fs::path("sweeps") / (c.id + ".csv")).string();
      write_file_atomic((fs::path(out) / csv).string(), sweep_csv(x, y, points));
      double best = 0;
      int ok = 0;
      for (const auto& pt : points)
        if (pt.status == "ok") ++ok, best = std::max(best, pt.payload.max_payload);
      outputs = {{"points", points.size()}, {"ok", ok}, {"best_max_payload_kg", best}, {"csv", csv}};
      break;
    }
    case StudyKind::optimize: {
      const Problem p = cache.with(c);
      const OptimizeSection sec = read_optimize_section(p);
      std::vector<Substrate> subs;
      if (c.all_terrain) {
        std::string names = c.substrate;
        for (std::size_t a = 0, b; a <= names.size(); a = b + 1) {
          b = names.find('+', a);
          if (b == std::string::npos) b = names.size();
          subs.push_back(select_substrates(p, {names.substr(a, b - a)}).front());
        }
      } else {
        subs = select_substrates(p, {c.substrate});
      }
      SolveOptions so;
      so.starts = sec.starts.value_or(1);
      so.seed = sec.seed.value_or(1u);
      so.exact_hessian = sec.exact_hessian.value_or(true);
      const DesignResult r = optimize_design(p.vehicle, subs, sec.spec, *parse_solver(c.solver), so);
      json j = to_json(r, c.all_terrain ? "all_terrain" : c.substrate);
      j.erase("seconds");  // timings live in timings.csv, so that results.csv is the same whatever -j is
      status = j["status"];
      outputs = j;
      break;
    }
    case StudyKind::replay: {
      std::vector<std::string> sets;
      for (const auto& [k, v] : c.sets) sets.push_back(k + "=" + v);
      const ReplayFile rf = load_replay(c.file, sets);
      const ReplayResult r = run_replay(rf.input);
      const Verification v = verify(r, rf.expect, rf.input.motors[0] == rf.input.motors[1]);
      const std::string csv = (fs::path("replays") / (c.id + ".csv")).string();
      write_file_atomic((fs::path(out) / csv).string(), replay_csv(r));
      json vj = to_json(v, r);
      vj.erase("integrator");
      outputs = {{"replay", rf.name}, {"substrate", rf.input.substrate.name}, {"payload_kg", rf.input.vehicle.rover.payload},
                 {"verification", vj}, {"csv", csv}};
      status = v.passed ? "passed" : "not_passed";
      break;
    }
    case StudyKind::uncertainty: {
      const Problem p = cache.with(c);
      const ReliabilityResult r = reliability_study(p.vehicle, select_substrates(p, {c.substrate}).front(), c.uncertainty);
      const std::string csv = (fs::path("uncertainty") / (c.id + ".csv")).string();
      write_file_atomic((fs::path(out) / csv).string(), reliability_csv(r));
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
  return {{"index", c.index},   {"id", c.id},           {"study", c.study},         {"kind", std::string(study_kind_name(c.kind))},
          {"file", c.file},     {"substrate", c.substrate}, {"solver", c.solver},   {"parameters", c.label()}};
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

const char* primary_output(const std::string& kind) {
  if (kind == "check") return "utilization";
  if (kind == "sweep") return "best_max_payload_kg";
  if (kind == "uncertainty") return "reliable_payload_kg";
  if (kind == "replay") return "payload_kg";
  return "max_payload_kg";
}

class Progress {
 public:
  Progress(int total, bool quiet) : total_(total), quiet_(quiet), tty_(::isatty(2)), t0_(std::chrono::steady_clock::now()) {
    if (!quiet_) thread_ = std::thread([this] { loop(); });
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
  if (!o.resume && fs::exists(cases_dir) && !fs::is_empty(cases_dir))
    throw ConfigError("--out", "--out", 0,
                      fmt::format("{} already holds batch results: pass --resume to finish that batch, or another --out", o.out));
  fs::create_directories(cases_dir);
  std::vector<const BatchCase*> todo;
  BatchSummary s;
  for (const auto& c : m.cases) {
    if (c.index % o.shard_count != o.shard_index - 1) continue;
    ++s.selected;
    if (o.resume && fs::exists(cases_dir / (c.id + ".json"))) {
      ++s.skipped;
      continue;
    }
    todo.push_back(&c);
  }
  json prov{{"screwprop_version", kVersion},
            {"git_revision", kGitRevision},
            {"manifest", m.path},
            {"manifest_fnv1a", fmt::format("{:016x}", fnv1a(read_text(m.path)))},
            {"inputs", json::array()},
            {"options", {{"jobs", o.jobs}, {"shard", fmt::format("{}/{}", o.shard_index, o.shard_count)}, {"resume", o.resume}}},
            {"cases_in_manifest", m.cases.size()},
            {"cases_selected", s.selected}};
  for (const auto& f : m.inputs) prov["inputs"].push_back({{"file", f}, {"fnv1a", fmt::format("{:016x}", fnv1a(read_text(f)))}});
  write_file_atomic((out / "provenance.json").string(), prov.dump(2) + "\n");

  std::atomic<std::size_t> next{0};
  std::atomic<int> ok{0}, failed{0}, run{0};
  {
    Progress progress(static_cast<int>(todo.size()), o.quiet);
    auto worker = [&] {
      ProblemCache cache;
      for (;;) {
        if (batch_stop_flag().load()) return;
        const std::size_t k = next.fetch_add(1);
        if (k >= todo.size()) return;
        const BatchCase& c = *todo[k];
        const auto start = std::chrono::steady_clock::now();
        json j = case_header(c);
        try {
          json r = run_case(c, o.out, cache);
          j["status"] = r["status"];
          j["outputs"] = r["outputs"];
          j["error"] = nullptr;
        } catch (const std::exception& e) {
          j["status"] = "error";
          j["outputs"] = json::object();
          j["error"] = e.what();
        }
        j["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const bool bad = j["status"] == "error";
        // One file per finished case, written whole or not at all: a killed batch loses no finished case.
        write_file_atomic((cases_dir / (c.id + ".json")).string(), j.dump(1) + "\n", false);
        (bad ? failed : ok)++;
        ++run;
        progress.tick(bad);
      }
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < std::max(1, o.jobs); ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  s.run = run;
  s.ok = ok;
  s.failed = failed;
  s.interrupted = batch_stop_flag().load() && static_cast<std::size_t>(s.run) < todo.size();
  write_tables(o.out);
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json sum{{"selected", s.selected}, {"skipped_done", s.skipped}, {"run", s.run}, {"ok", s.ok}, {"failed", s.failed},
           {"interrupted", s.interrupted}, {"seconds", s.seconds}};
  write_file_atomic((out / "summary.json").string(), sum.dump(2) + "\n");
  return s;
}

int write_tables(const std::string& dir) {
  std::vector<json> rows;
  for (const auto& e : fs::directory_iterator(fs::path(dir) / "cases")) {
    if (e.path().extension() != ".json") continue;
    try {
      rows.push_back(json::parse(read_text(e.path())));
    } catch (const std::exception&) {
      continue;  // not a finished case file (cannot happen with atomic writes, but never trust a folder)
    }
  }
  std::sort(rows.begin(), rows.end(), [](const json& a, const json& b) { return a["index"] < b["index"]; });
  std::string results = "index,id,study,kind,file,substrate,solver,parameters,status,primary_output,primary_value,outputs,error\n";
  std::string timings = "index,id,seconds\n";
  for (const auto& r : rows) {
    const std::string kind = r["kind"];
    const char* primary = primary_output(kind);
    const json& outs = r["outputs"];
    const std::string value = outs.contains(primary) && !outs[primary].is_null() ? outs[primary].dump() : "";
    results += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r["index"].get<int>(), r["id"].get<std::string>(),
                           csv_field(r["study"]), kind, csv_field(r["file"]), csv_field(r["substrate"]), r["solver"].get<std::string>(),
                           csv_field(r["parameters"]), r["status"].get<std::string>(), primary, value, csv_field(outs.dump()),
                           csv_field(r["error"].is_null() ? "" : r["error"].get<std::string>()));
    timings += fmt::format("{},{},{:.6f}\n", r["index"].get<int>(), r["id"].get<std::string>(), r["seconds"].get<double>());
  }
  write_file_atomic((fs::path(dir) / "results.csv").string(), results);
  write_file_atomic((fs::path(dir) / "timings.csv").string(), timings);
  return static_cast<int>(rows.size());
}

int merge_batches(const std::vector<std::string>& dirs, const std::string& out) {
  const fs::path cases = fs::path(out) / "cases";
  fs::create_directories(cases);
  json prov{{"merged_from", json::array()}};
  for (const auto& d : dirs) {
    const fs::path src = fs::path(d) / "cases";
    if (!fs::exists(src)) throw ConfigError(d, "", 0, "not a batch folder (no cases/)");
    for (const auto& e : fs::directory_iterator(src))
      if (e.path().extension() == ".json") write_file_atomic((cases / e.path().filename()).string(), read_text(e.path()), false);
    for (const char* sub : {"sweeps", "replays", "uncertainty"})
      if (fs::exists(fs::path(d) / sub))
        for (const auto& e : fs::directory_iterator(fs::path(d) / sub))
          write_file_atomic((fs::path(out) / sub / e.path().filename()).string(), read_text(e.path()), false);
    const fs::path p = fs::path(d) / "provenance.json";
    prov["merged_from"].push_back({{"folder", d}, {"provenance", fs::exists(p) ? json::parse(read_text(p)) : json(nullptr)}});
  }
  write_file_atomic((fs::path(out) / "provenance.json").string(), prov.dump(2) + "\n");
  return write_tables(out);
}

}  // namespace screwprop
