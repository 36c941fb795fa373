// The batch runner as users run it: kill and resume, SIGINT, determinism across -j, shards and merge, bad
// manifests, and the integrity of what it leaves on disk (stale, corrupt and foreign case files, full disks,
// time limits, locks).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <random>

#include "screwprop/batch/batch_runner.hpp"
#include "screwprop/batch/manifest.hpp"
#include "screwprop/config/design_json.hpp"
#include "screwprop/config/problem_file.hpp"

namespace fs = std::filesystem;

namespace {
const std::string kData = std::string(SCREWPROP_SOURCE_DIR) + "/tests/batch/data/";

std::string read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("screwprop_batch_test_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(p);
  return p;
}

// The program under test; SCREWPROP_TEST_BINARY runs the tests against another build (e.g. an older one,
// to see a test fail on the defect it covers).
const char* binary() {
  const char* env = std::getenv("SCREWPROP_TEST_BINARY");
  return env && *env ? env : SCREWPROP_BINARY;
}

// Runs screwprop with args; returns the exit code, or 128 + the signal that ended it. stdout and stderr go to
// `log`.
int run(const std::vector<std::string>& args, const fs::path& log = "/dev/null") {
  std::string cmd = binary();
  for (const auto& a : args) cmd += " '" + a + "'";
  cmd += " >" + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;  // std::system: a signal shows as 128 + n from the shell
}

pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv{const_cast<char*>(binary())};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, 1);
    ::dup2(devnull, 2);
    ::execv(binary(), argv.data());
    ::_exit(127);
  }
  return pid;
}

// The records of a batch folder's journals (journal/*.jsonl), by case id: whole lines only.
std::map<std::string, std::string> case_files(const fs::path& dir) {
  std::map<std::string, std::string> out;
  if (!fs::exists(dir / "journal")) return out;
  for (const auto& e : fs::directory_iterator(dir / "journal")) {
    if (e.path().extension() != ".jsonl") continue;
    std::istringstream in(read(e.path()));
    for (std::string line; std::getline(in, line);) {
      if (in.eof()) break;  // a last line without its newline: not a record
      const auto at = line.find("\"id\":\"");
      if (at == std::string::npos) continue;
      out[line.substr(at + 6, line.find('"', at + 6) - at - 6)] = line;
    }
  }
  return out;
}

std::string fmt_index(int i) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%06d", i);
  return buf;
}

std::string fmt_double(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// Waits until the batch in `dir` has finished at least `n` cases, or a few seconds.
void wait_for_cases(const fs::path& dir, std::size_t n) {
  for (int i = 0; i < 400 && case_files(dir).size() < n; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
}
}  // namespace

TEST(Batch, SigkillLosesNothingAndResumeFinishesWithoutRedoing) {
  const fs::path ref = scratch("ref"), dir = scratch("killed");
  ASSERT_EQ(run({"batch", kData + "slow.batch.yaml", "--out", ref.string(), "--quiet"}), 0);
  const pid_t pid = spawn({"batch", kData + "slow.batch.yaml", "--out", dir.string(), "--quiet"});
  wait_for_cases(dir, 5);
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  const auto before = case_files(dir);
  ASSERT_GE(before.size(), 5u);
  ASSERT_LT(before.size(), 40u) << "the batch finished before it was killed; make the cases slower";
  for (const auto& e : fs::directory_iterator(dir / "journal")) {
    EXPECT_EQ(e.path().extension(), ".jsonl") << e.path();
    const std::string text = read(e.path());
    EXPECT_TRUE(text.empty() || text.back() == '\n') << "a torn record after SIGKILL: " << e.path();  // one write(2) per record
  }
  // Refuses to mix a new run into the folder, then resumes.
  EXPECT_EQ(run({"batch", kData + "slow.batch.yaml", "--out", dir.string(), "--quiet"}), 2);
  const fs::path log = dir / "resume.log";
  ASSERT_EQ(run({"batch", kData + "slow.batch.yaml", "--out", dir.string(), "--resume", "--quiet"}, log), 0);
  const std::string text = read(log);
  EXPECT_NE(text.find("40 cases selected (" + std::to_string(before.size()) + " already done), " +
                      std::to_string(40 - before.size()) + " run"),
            std::string::npos)
      << text;
  const auto after = case_files(dir);
  EXPECT_EQ(after.size(), 40u);
  for (const auto& [name, content] : before) EXPECT_EQ(after.at(name), content) << name << " was done twice";
  // The journal after a resume: one record per case, each file starting with its inputs line, nothing else.
  std::size_t records = 0;
  for (const auto& e : fs::directory_iterator(dir / "journal")) {
    std::istringstream in(read(e.path()));
    std::string line;
    ASSERT_TRUE(std::getline(in, line)) << e.path();
    EXPECT_EQ(line.rfind("{\"inputs\":{", 0), 0u) << e.path() << ": " << line;
    while (std::getline(in, line)) {
      EXPECT_EQ(line.rfind("{\"index\":", 0), 0u) << e.path() << ": " << line;
      ++records;
    }
  }
  EXPECT_EQ(records, 40u);
  EXPECT_EQ(read(dir / "results.csv"), read(ref / "results.csv"));
  fs::remove_all(ref);
  fs::remove_all(dir);
}

TEST(Batch, SigintFinishesCasesInFlightAndWritesTheSummary) {
  const fs::path dir = scratch("sigint");
  const pid_t pid = spawn({"batch", kData + "slow.batch.yaml", "--out", dir.string(), "-j", "2", "--quiet"});
  wait_for_cases(dir, 4);
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_TRUE(fs::exists(dir / "summary.json"));
  EXPECT_NE(read(dir / "summary.json").find("\"interrupted\": true"), std::string::npos);
  const std::size_t done = case_files(dir).size();
  std::ifstream table(dir / "results.csv");
  std::size_t rows = 0;
  for (std::string line; std::getline(table, line);) ++rows;
  EXPECT_EQ(rows, done + 1);  // header + every finished case
  EXPECT_EQ(run({"batch", kData + "slow.batch.yaml", "--out", dir.string(), "--resume", "--quiet"}), 0);
  EXPECT_EQ(case_files(dir).size(), 40u);
  fs::remove_all(dir);
}

TEST(Batch, TablesAreByteIdenticalWhateverTheJobs) {
  const fs::path a = scratch("j1"), b = scratch("j2");
  EXPECT_EQ(run({"batch", kData + "mixed.batch.yaml", "--out", a.string(), "-j", "1", "--quiet"}), 3);  // one case fails
  EXPECT_EQ(run({"batch", kData + "mixed.batch.yaml", "--out", b.string(), "-j", "2", "--quiet"}), 3);
  const std::string ta = read(a / "results.csv");
  EXPECT_EQ(ta, read(b / "results.csv"));
  EXPECT_NE(ta.find(",error,"), std::string::npos);       // the failing case is recorded ...
  EXPECT_NE(ta.find("the ballast is out of the soil"), std::string::npos);  // ... with its error
  EXPECT_NE(ta.find(",converged,"), std::string::npos);   // and the batch went on
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(Batch, ShardsMergeIntoTheUnshardedRun) {
  const fs::path whole = scratch("whole"), merged = scratch("merged");
  run({"batch", kData + "mixed.batch.yaml", "--out", whole.string(), "--quiet"});
  std::vector<std::string> merge{"merge"};
  for (int k = 1; k <= 3; ++k) {
    const fs::path part = scratch("shard" + std::to_string(k));
    run({"batch", kData + "mixed.batch.yaml", "--out", part.string(), "--shard", std::to_string(k) + "/3", "--quiet"});
    merge.push_back(part.string());
  }
  merge.insert(merge.end(), {"--out", merged.string()});
  ASSERT_EQ(run(merge), 0);
  EXPECT_EQ(read(merged / "results.csv"), read(whole / "results.csv"));
  for (std::size_t k = 1; k + 2 < merge.size(); ++k) fs::remove_all(merge[k]);
  fs::remove_all(whole);
  fs::remove_all(merged);
}

TEST(Batch, BadManifestsExitTwoNamingTheProblem) {
  const fs::path dir = scratch("bad");
  fs::create_directories(dir);
  const std::string problem = std::string(SCREWPROP_SOURCE_DIR) + "/problems/paper_maarco.yaml";
  const std::vector<std::pair<std::string, std::string>> cases{
      {"studies: [{name: a, kind: payloads, problems: [" + problem + "]}]", "unknown study kind 'payloads'"},
      {"studies: [{name: a, kind: payload, problems: [no/such.yaml]}]", "no such file"},
      {"studies: [{name: a, kind: payload, problems: [" + problem + "], parameters: {drive.blade_height: {range: [9 mm, 4 mm, 3]}}}]",
       "bad range"},
      {"studies: [{name: a, kind: payload, problem: [" + problem + "]}]", "did you mean 'problems'"},
      {"studies: [{name: a, kind: optimize, problems: [" + problem + "], solvers: [simplex]}]", "'simplex' is not one of"},
      {"studeis: []", "unknown key"},
  };
  for (const auto& [text, expected] : cases) {
    const fs::path m = dir / "m.yaml";
    std::ofstream(m) << text << "\n";
    const fs::path log = dir / "log";
    EXPECT_EQ(run({"batch", m.string(), "--out", (dir / "out").string(), "--quiet"}, log), 2) << text;
    EXPECT_NE(read(log).find(expected), std::string::npos) << read(log);
  }
  EXPECT_EQ(run({"batch", kData + "mixed.batch.yaml", "--shard", "4/3", "--out", (dir / "o").string()}), 2);
  fs::remove_all(dir);
}

// ---- Integrity: stale results, dropped cases, aborts, merges, manifest mistakes (issue 9) ----

namespace {
void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// A copy of the paper's problem and its substrates in `dir`, with a manifest of eight payload cases on it.
fs::path editable_batch(const fs::path& dir, const std::string& name = "editable") {
  const fs::path src = fs::path(SCREWPROP_SOURCE_DIR) / "problems";
  fs::create_directories(dir / "p" / "substrates");
  fs::copy_file(src / "paper_maarco.yaml", dir / "p" / "paper_maarco.yaml");
  for (const auto& e : fs::directory_iterator(src / "substrates")) fs::copy_file(e.path(), dir / "p" / "substrates" / e.path().filename());
  const fs::path m = dir / (name + ".batch.yaml");
  write(m, "name: " + name + "\nstudies:\n  - name: grid\n    kind: payload\n    problems: [p/paper_maarco.yaml]\n"
           "    parameters: {drive.blade_height: [9 mm, 12 mm]}\n");
  return m;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Replaces the journal record of case `index` with `text` (a line; "" deletes the record). True when found.
bool edit_record(const fs::path& dir, int index, const std::string& text) {
  const std::string key = "{\"index\":" + std::to_string(index) + ",";
  for (const auto& e : fs::directory_iterator(dir / "journal")) {
    std::istringstream in(read(e.path()));
    std::string out;
    bool found = false;
    for (std::string line; std::getline(in, line);) {
      if (line.rfind(key, 0) == 0) {
        found = true;
        if (!text.empty()) out += text + "\n";
      } else {
        out += line + "\n";
      }
    }
    if (found) {
      write(e.path(), out);
      return true;
    }
  }
  return false;
}
std::string record_of(const fs::path& dir, int index) {
  const std::string key = "{\"index\":" + std::to_string(index) + ",";
  for (const auto& [id, line] : case_files(dir))
    if (line.rfind(key, 0) == 0) return line;
  return "";
}
}  // namespace

TEST(Integrity, ResumeRedoesExactlyTheCasesWhoseInputFilesChanged) {
  const fs::path dir = scratch("edited");
  const fs::path m = editable_batch(dir);
  const fs::path out = dir / "out", log = dir / "log";
  ASSERT_EQ(run({"batch", m.string(), "--out", out.string(), "--quiet"}), 0);
  const std::string before = read(out / "results.csv");

  // A substrate's cohesion: the two snow cases are redone, and say why.
  const fs::path snow = dir / "p" / "substrates" / "snow.yaml";
  write(snow, replace(read(snow), "cohesion: 1.03 kPa", "cohesion: 2.5 kPa"));
  ASSERT_EQ(run({"batch", m.string(), "--out", out.string(), "--resume", "--quiet"}, log), 0) << read(log);
  EXPECT_NE(read(log).find("8 cases selected (6 already done), 2 run"), std::string::npos) << read(log);
  EXPECT_NE(read(log).find("2 finished cases redone because their inputs changed (snow.yaml changed: 2)"), std::string::npos) << read(log);
  const fs::path fresh = dir / "fresh";
  ASSERT_EQ(run({"batch", m.string(), "--out", fresh.string(), "--quiet"}), 0);
  EXPECT_EQ(read(out / "results.csv"), read(fresh / "results.csv"));
  EXPECT_NE(read(out / "results.csv"), before);
  EXPECT_EQ(case_files(out).size(), 8u);  // no stale case file left beside its replacement

  // A drive length in the problem file: every case is redone.
  const fs::path problem = dir / "p" / "paper_maarco.yaml";
  write(problem, replace(read(problem), "length: 0.319 m", "length: 0.35 m"));
  ASSERT_EQ(run({"batch", m.string(), "--out", out.string(), "--resume", "--quiet"}, log), 0) << read(log);
  EXPECT_NE(read(log).find("8 cases selected (0 already done), 8 run"), std::string::npos) << read(log);
  fs::remove_all(fresh);
  ASSERT_EQ(run({"batch", m.string(), "--out", fresh.string(), "--quiet"}), 0);
  EXPECT_EQ(read(out / "results.csv"), read(fresh / "results.csv"));
  EXPECT_NE(read(out / "provenance.json").find("\"cases_fnv1a\""), std::string::npos);
  fs::remove_all(dir);
}

TEST(Integrity, ResumeRedoesCasesWhoseUncertaintyBlockChanged) {
  const fs::path dir = scratch("unc_edit");
  const fs::path src = fs::path(SCREWPROP_SOURCE_DIR) / "problems" / "paper_maarco.yaml";
  const std::string head = "name: u\nstudies:\n  - name: r\n    kind: uncertainty\n    problems: [" + src.string() +
                           "]\n    substrates: [snow]\n    uncertainty: {samples: 200, seed: ";
  const fs::path m = dir / "u.yaml", out = dir / "out", log = dir / "log";
  write(m, head + "1, distributions: {cohesion: {dist: lognormal, cv: 0.3}}}\n");
  ASSERT_EQ(run({"batch", m.string(), "--out", out.string(), "--quiet"}), 0);
  write(m, head + "2, distributions: {cohesion: {dist: lognormal, cv: 0.3}}}\n");
  ASSERT_EQ(run({"batch", m.string(), "--out", out.string(), "--resume", "--quiet"}, log), 0);
  EXPECT_NE(read(log).find("1 cases selected (0 already done), 1 run"), std::string::npos) << read(log);
  fs::remove_all(dir);
}

TEST(Integrity, ResumeRefusesTheFolderOfAnotherManifest) {
  const fs::path dir = scratch("other_manifest");
  const fs::path m = editable_batch(dir, "first");
  const fs::path out = dir / "out", log = dir / "log";
  ASSERT_EQ(run({"batch", m.string(), "--out", out.string(), "--quiet"}), 0);
  EXPECT_EQ(run({"batch", kData + "mixed.batch.yaml", "--out", out.string(), "--resume", "--quiet"}, log), 2);
  EXPECT_NE(read(log).find("holds batch 'first'"), std::string::npos) << read(log);
  EXPECT_EQ(case_files(out).size(), 8u);
  EXPECT_EQ(run({"batch", m.string(), "--out", out.string(), "--resume", "--shard", "1/2", "--quiet"}, log), 2);
  EXPECT_NE(read(log).find("holds shard 1/1"), std::string::npos) << read(log);
  fs::remove_all(dir);
}

// A journal starts with an inputs line, the files (and hashes) of the records after it; a compaction and a
// merge carry it along, so that a later resume still says which file changed.
TEST(Journal, InputsLinesSurviveCompactionAndMerge) {
  const fs::path dir = scratch("inputs_lines");
  const fs::path m = editable_batch(dir);
  const fs::path log = dir / "log", merged = dir / "merged";
  const std::string s1 = (dir / "s1").string(), s2 = (dir / "s2").string();
  ASSERT_EQ(run({"batch", m.string(), "--out", s1, "--shard", "1/2", "--quiet"}), 0);
  ASSERT_EQ(run({"batch", m.string(), "--out", s2, "--shard", "2/2", "--quiet"}), 0);
  const std::string first = read(fs::path(s1) / "journal" / "t1.jsonl");
  ASSERT_EQ(first.rfind("{\"inputs\":{", 0), 0u) << first;
  EXPECT_NE(first.substr(0, first.find('\n')).find("snow.yaml\":\""), std::string::npos) << first;
  // Records of this layout list no files, nor the parameter set and substrates a second time.
  for (const auto& [id, line] : case_files(dir / "s1"))
    for (const char* key : {"\"inputs\":", "\"parameters\":", "\"substrate\":"}) EXPECT_EQ(line.find(key), std::string::npos) << key << line;
  // A resume compacts shard 1 into done.jsonl; a merge joins both.
  ASSERT_EQ(run({"batch", m.string(), "--out", s1, "--shard", "1/2", "--resume", "--quiet"}, log), 0) << read(log);
  EXPECT_NE(read(log).find("4 cases selected (4 already done), 0 run"), std::string::npos) << read(log);
  EXPECT_EQ(read(fs::path(s1) / "journal" / "done.jsonl").rfind("{\"inputs\":{", 0), 0u);
  ASSERT_EQ(run({"merge", s1, s2, "--out", merged.string()}, log), 0) << read(log);
  ASSERT_EQ(run({"batch", m.string(), "--out", merged.string(), "--resume", "--quiet"}, log), 0) << read(log);
  EXPECT_NE(read(log).find("8 cases selected (8 already done), 0 run"), std::string::npos) << read(log);
  // The merged, compacted journal still knows the files: the change is named.
  const fs::path snow = dir / "p" / "substrates" / "snow.yaml";
  write(snow, replace(read(snow), "cohesion: 1.03 kPa", "cohesion: 2.5 kPa"));
  ASSERT_EQ(run({"batch", m.string(), "--out", merged.string(), "--resume", "--quiet"}, log), 0) << read(log);
  EXPECT_NE(read(log).find("2 finished cases redone because their inputs changed (snow.yaml changed: 2)"), std::string::npos) << read(log);
  fs::remove_all(dir);
}

// Shards whose cases read different files: the merged journal keeps each shard's records after that shard's
// own inputs line (a merge that wrote one line for all, or put a record under the other's, fails here).
TEST(Journal, AMergeKeepsEachShardsRecordsUnderItsOwnInputsLine) {
  const fs::path dir = scratch("inputs_per_shard");
  const fs::path m = editable_batch(dir);
  // Two cases, substrate first: index 0 reads snow.yaml (shard 1/2), index 1 dry_sand.yaml (shard 2/2).
  write(m, "name: editable\nstudies:\n  - name: grid\n    kind: payload\n    problems: [p/paper_maarco.yaml]\n"
           "    substrates: [snow, dry_sand]\n    parameters: {drive.blade_height: [9 mm]}\n");
  const std::string s1 = (dir / "s1").string(), s2 = (dir / "s2").string();
  const fs::path merged = dir / "merged", log = dir / "log";
  ASSERT_EQ(run({"batch", m.string(), "--out", s1, "--shard", "1/2", "--quiet"}), 0);
  ASSERT_EQ(run({"batch", m.string(), "--out", s2, "--shard", "2/2", "--quiet"}), 0);
  ASSERT_EQ(run({"merge", s1, s2, "--out", merged.string()}, log), 0) << read(log);
  std::istringstream in(read(merged / "journal" / "done.jsonl"));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 4u) << read(merged / "journal" / "done.jsonl");
  EXPECT_EQ(lines[0].rfind("{\"inputs\":", 0), 0u);
  EXPECT_NE(lines[0].find("snow.yaml"), std::string::npos) << lines[0];
  EXPECT_EQ(lines[0].find("dry_sand.yaml"), std::string::npos) << lines[0];
  EXPECT_EQ(lines[1].rfind("{\"index\":0,", 0), 0u) << lines[1];
  EXPECT_EQ(lines[2].rfind("{\"inputs\":", 0), 0u);
  EXPECT_NE(lines[2].find("dry_sand.yaml"), std::string::npos) << lines[2];
  EXPECT_EQ(lines[2].find("snow.yaml"), std::string::npos) << lines[2];
  EXPECT_EQ(lines[3].rfind("{\"index\":1,", 0), 0u) << lines[3];
  // An inputs line that does not parse leaves the records after it without files: they run again, and are
  // not taken as of the line before it.
  std::string text = lines[0] + "\n" + lines[1] + "\n";
  text += replace(lines[2], "dry_sand.yaml\":\"", "dry_sand.yaml\":7,\"x\":\"") + "\n" + lines[3] + "\n";
  write(merged / "journal" / "done.jsonl", text);
  ASSERT_EQ(run({"batch", m.string(), "--out", merged.string(), "--resume", "--quiet"}, log), 0) << read(log);
  EXPECT_NE(read(log).find("2 cases selected (1 already done), 1 run"), std::string::npos) << read(log);
  EXPECT_NE(read(log).find("done.jsonl:3 (an inputs line: input hash of"), std::string::npos) << read(log);
  EXPECT_NE(read(log).find("done.jsonl:4 (missing key 'inputs', and no inputs line before it)"), std::string::npos) << read(log);
  fs::remove_all(dir);
}

// A record of the current layout without an inputs line before it is invalid (its files are unknown).
TEST(Journal, ARecordWithoutItsInputsLineIsRedone) {
  const fs::path dir = scratch("no_inputs_line");
  const fs::path m = editable_batch(dir);
  const fs::path out = dir / "out", log = dir / "log";
  ASSERT_EQ(run({"batch", m.string(), "--out", out.string(), "--quiet"}), 0);
  const fs::path t1 = out / "journal" / "t1.jsonl";
  const std::string text = read(t1);
  write(t1, text.substr(text.find('\n') + 1));
  ASSERT_EQ(run({"batch", m.string(), "--out", out.string(), "--resume", "--quiet"}, log), 0) << read(log);
  EXPECT_NE(read(log).find("8 cases selected (0 already done), 8 run"), std::string::npos) << read(log);
  EXPECT_NE(read(log).find("no inputs line before it"), std::string::npos) << read(log);
  fs::remove_all(dir);
}

// Journals of the earlier layout (each record with its own "inputs", and "parameters" and "substrate" beside
// "overrides" and "substrates") are read by resume and merge: nothing is redone, and a change is named.
TEST(Journal, RecordsOfTheEarlierLayoutAreStillRead) {
  const fs::path dir = scratch("earlier_layout");
  const fs::path m = editable_batch(dir);
  const fs::path out = dir / "out", log = dir / "log";
  ASSERT_EQ(run({"batch", m.string(), "--out", out.string(), "--quiet"}), 0);
  const std::string ref = read(out / "results.csv");
  const fs::path t1 = out / "journal" / "t1.jsonl";
  std::istringstream in(read(t1));
  std::string line, old;
  ASSERT_TRUE(std::getline(in, line));
  const nlohmann::ordered_json inputs = nlohmann::ordered_json::parse(line).at("inputs");
  int records = 0;
  while (std::getline(in, line)) {
    nlohmann::ordered_json j = nlohmann::ordered_json::parse(line);  // "index" stays first
    std::string substrate, parameters;
    for (const auto& s : j.at("substrates")) substrate += (substrate.empty() ? "" : "+") + s.get<std::string>();
    for (const auto& o : j.at("overrides")) parameters += (parameters.empty() ? "" : ";") + o.get<std::string>();
    j["substrate"] = substrate;
    j["parameters"] = parameters;
    j["inputs"] = inputs;
    old += j.dump() + "\n";
    ++records;
  }
  ASSERT_EQ(records, 8);
  write(t1, old);
  const fs::path merged = dir / "merged";
  ASSERT_EQ(run({"merge", out.string(), "--out", merged.string()}, log), 0) << read(log);
  EXPECT_EQ(read(merged / "results.csv"), ref);
  ASSERT_EQ(run({"batch", m.string(), "--out", out.string(), "--resume", "--quiet"}, log), 0) << read(log);
  EXPECT_NE(read(log).find("8 cases selected (8 already done), 0 run"), std::string::npos) << read(log);
  EXPECT_EQ(read(out / "results.csv"), ref);
  const fs::path snow = dir / "p" / "substrates" / "snow.yaml";
  write(snow, replace(read(snow), "cohesion: 1.03 kPa", "cohesion: 2.5 kPa"));
  ASSERT_EQ(run({"batch", m.string(), "--out", out.string(), "--resume", "--quiet"}, log), 0) << read(log);
  EXPECT_NE(read(log).find("2 finished cases redone because their inputs changed (snow.yaml changed: 2)"), std::string::npos) << read(log);
  // A mismatch between the old layout's two forms of the parameter set is still caught.
  const std::string zero = record_of(out, 0);  // not a snow case: still of the earlier layout
  ASSERT_NE(zero.find("\"parameters\":\"drive.blade_height="), std::string::npos) << zero;
  ASSERT_TRUE(edit_record(out, 0, replace(zero, "\"parameters\":\"drive.blade_height=", "\"parameters\":\"drive.blade_hight=")));
  ASSERT_EQ(run({"batch", m.string(), "--out", out.string(), "--resume", "--quiet"}, log), 0) << read(log);
  EXPECT_NE(read(log).find("'parameters' does not match 'overrides'"), std::string::npos) << read(log);
  fs::remove_all(dir);
}

TEST(Integrity, ResumeRedoesTruncatedAndEmptyCaseFiles) {
  const fs::path dir = scratch("corrupt");
  const fs::path m = editable_batch(dir);
  const fs::path out = dir / "out", log = dir / "log";
  ASSERT_EQ(run({"batch", m.string(), "--out", out.string(), "--quiet"}), 0);
  const std::string ref = read(out / "results.csv");
  const std::string text = record_of(out, 2), last = record_of(out, 7);
  ASSERT_FALSE(text.empty());
  ASSERT_TRUE(edit_record(out, 2, text.substr(0, text.size() / 2)));  // a record cut in the middle of the journal
  ASSERT_TRUE(edit_record(out, 5, "{}"));
  ASSERT_TRUE(edit_record(out, 7, ""));
  {
    // A torn last record: the write a SIGKILL cut short.
    std::ofstream f(out / "journal" / "t1.jsonl", std::ios::app | std::ios::binary);
    f << last.substr(0, last.size() - 10);
  }
  write(out / "journal" / "done.jsonl.tmp.AbC123", "{\"ind");  // a temporary a killed compaction left behind
  ASSERT_EQ(run({"batch", m.string(), "--out", out.string(), "--resume", "--quiet"}, log), 0) << read(log);
  EXPECT_NE(read(log).find("8 cases selected (5 already done), 3 run"), std::string::npos) << read(log);
  EXPECT_NE(read(log).find("3 unreadable or incomplete journal records dropped"), std::string::npos) << read(log);
  EXPECT_NE(read(log).find("'index' is not a whole number"), std::string::npos) << read(log);
  EXPECT_NE(read(log).find("torn last record"), std::string::npos) << read(log);
  EXPECT_FALSE(fs::exists(out / "journal" / "done.jsonl.tmp.AbC123"));
  EXPECT_EQ(read(out / "results.csv"), ref);
  EXPECT_EQ(case_files(out).size(), 8u);
  fs::remove_all(dir);
}

TEST(Integrity, MergeRefusesAnInvalidCaseFileInsteadOfReadingPastIt) {
  const fs::path dir = scratch("merge_bad_case");
  const fs::path m = editable_batch(dir);
  const fs::path out = dir / "out", merged = dir / "merged", log = dir / "log";
  ASSERT_EQ(run({"batch", m.string(), "--out", out.string(), "--quiet"}), 0);
  ASSERT_TRUE(edit_record(out, 3, "{}"));
  EXPECT_EQ(run({"merge", out.string(), "--out", merged.string()}, log), 2);
  EXPECT_NE(read(log).find("1 invalid journal record"), std::string::npos) << read(log);
  EXPECT_NE(read(log).find("'index' is not a whole number"), std::string::npos) << read(log);
  EXPECT_EQ(run({"merge", out.string(), "--out", (dir / "partial").string(), "--allow-partial"}, log), 0) << read(log);
  EXPECT_NE(read(log).find("warning"), std::string::npos) << read(log);
  EXPECT_NE(read(log).find("7 cases"), std::string::npos) << read(log);
  fs::remove_all(dir);
}

TEST(Integrity, MergeRefusesMissingForeignAndIncompleteShardsAndANonEmptyTarget) {
  const fs::path dir = scratch("merge_checks"), log = dir / "log";
  fs::create_directories(dir);
  auto shard = [&](const std::string& manifest, const std::string& k_of_n) {
    const fs::path p = dir / ("s" + std::to_string(std::hash<std::string>{}(manifest + k_of_n) % 100000));
    EXPECT_NE(run({"batch", manifest, "--out", p.string(), "--shard", k_of_n, "--quiet"}), 2);
    return p.string();
  };
  const std::string mixed = kData + "mixed.batch.yaml";
  const std::string s1 = shard(mixed, "1/3"), s2 = shard(mixed, "2/3"), s3 = shard(mixed, "3/3");
  const std::string half = shard(mixed, "2/2"), other = shard(editable_batch(dir / "e").string(), "3/3");
  auto merge = [&](std::vector<std::string> args, const std::string& out) {
    args.insert(args.begin(), "merge");
    args.insert(args.end(), {"--out", (dir / out).string()});
    return run(args, log);
  };
  EXPECT_EQ(merge({s1, s2}, "m1"), 2);
  EXPECT_NE(read(log).find("shard 3/3 of manifest"), std::string::npos) << read(log);
  EXPECT_EQ(merge({s1, s2, half}, "m2"), 2);
  EXPECT_NE(read(log).find("is shard 2/2"), std::string::npos) << read(log);
  EXPECT_EQ(merge({s1, s2, other}, "m3"), 2);
  EXPECT_NE(read(log).find("another manifest"), std::string::npos) << read(log);
  EXPECT_EQ(merge({s1, s2, s2}, "m4"), 2);
  EXPECT_NE(read(log).find("given twice"), std::string::npos) << read(log);
  EXPECT_EQ(merge({s1, s2}, "m5") == 2 && merge({s1, s2, "--allow-partial"}, "m5") == 0, true) << read(log);
  EXPECT_NE(read(log).find("warning"), std::string::npos);
  // Leftover temporaries are not copied; a non-empty target is refused.
  write(fs::path(s3) / "journal" / "done.jsonl.tmp.Zx81Qa", "{");
  write(fs::path(s3) / "sweeps" / "000003-b.csv.tmp.Zx81Qa", "x");
  EXPECT_EQ(merge({s1, s2, s3}, "m6"), 0) << read(log);
  for (const auto& e : fs::recursive_directory_iterator(dir / "m6"))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  EXPECT_EQ(merge({s1, s2, s3}, "m6"), 2);
  EXPECT_NE(read(log).find("is not empty"), std::string::npos) << read(log);
  // A shard that lost a case file.
  ASSERT_TRUE(edit_record(s2, 1, ""));
  EXPECT_EQ(merge({s1, s2, s3}, "m7"), 2);
  EXPECT_NE(read(log).find("holds 21 of its 22 cases"), std::string::npos) << read(log);
  fs::remove_all(dir);
}

TEST(Integrity, AFullDiskStopsTheBatchWithAnErrorNotAnAbort) {
  const fs::path dir = scratch("full_disk"), log = scratch("full_disk.log");
  fs::create_directories(dir);
  if (std::system(("mount -t tmpfs -o size=64k tmpfs '" + dir.string() + "' 2>/dev/null").c_str()) != 0) {
    fs::remove_all(dir);
    GTEST_SKIP() << "cannot mount a small tmpfs here (needs root)";
  }
  const int code = run({"batch", kData + "slow.batch.yaml", "--out", dir.string(), "-j", "2", "--quiet"}, log);
  const std::string text = read(log);
  const std::size_t done = case_files(dir).size();
  std::system(("umount '" + dir.string() + "'").c_str());
  EXPECT_EQ(code, 4) << text;
  EXPECT_NE(text.find("No space left on device"), std::string::npos) << text;
  EXPECT_NE(text.find(dir.string()), std::string::npos) << text;  // the message names the path
  EXPECT_NE(text.find("--resume finishes it"), std::string::npos) << text;
  EXPECT_LT(done, 40u);
  fs::remove_all(dir);
  fs::remove(log);
}

TEST(Integrity, JobsBeyondTheLimitAreBadInput) {
  const fs::path dir = scratch("jobs"), log = scratch("jobs.log");
  EXPECT_EQ(run({"batch", kData + "mixed.batch.yaml", "-j", "40000", "--out", dir.string(), "--quiet"}, log), 2);
  EXPECT_NE(read(log).find("give 1 to 1024"), std::string::npos) << read(log);
  fs::remove_all(dir);
  fs::remove(log);
}

TEST(Integrity, ACaseOverItsTimeLimitIsRecordedFailedAndTheBatchGoesOn) {
  const fs::path dir = scratch("timeout");
  const fs::path m = dir / "t.yaml", out = dir / "out", log = dir / "log";
  const std::string problem = std::string(SCREWPROP_SOURCE_DIR) + "/problems/paper_maarco.yaml";
  write(m, "name: t\nstudies:\n  - name: long\n    kind: uncertainty\n    problems: [" + problem +
               "]\n    substrates: [snow]\n    uncertainty: {samples: 5000000, distributions: {cohesion: {dist: lognormal, cv: 0.3}}}\n"
               "  - name: short\n    kind: payload\n    problems: [" + problem + "]\n    substrates: [snow]\n");
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(run({"batch", m.string(), "--out", out.string(), "--case-timeout", "0.5", "--quiet"}, log), 3) << read(log);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
  const std::string table = read(out / "results.csv");
  EXPECT_NE(table.find("exceeded --case-timeout of 0.5 s"), std::string::npos) << table;
  EXPECT_NE(table.find(",short,payload,"), std::string::npos) << table;
  EXPECT_NE(read(log).find("1 past --case-timeout"), std::string::npos) << read(log);
  fs::remove_all(dir);
}

TEST(Integrity, ASecondBatchOnOneFolderIsRefusedWhileTheFirstRuns) {
  const fs::path dir = scratch("locked"), log = scratch("locked.log");
  const pid_t pid = spawn({"batch", kData + "slow.batch.yaml", "--out", dir.string(), "--quiet"});
  wait_for_cases(dir, 2);
  const int code = run({"batch", kData + "slow.batch.yaml", "--out", dir.string(), "--resume", "--quiet"}, log);
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  EXPECT_EQ(code, 2);
  EXPECT_NE(read(log).find("another batch is running in this folder"), std::string::npos) << read(log);
  EXPECT_EQ(run({"batch", kData + "slow.batch.yaml", "--out", dir.string(), "--resume", "--quiet"}), 0);  // the lock died with it
  fs::remove_all(dir);
  fs::remove(log);
}

TEST(Integrity, ManifestMistakesExitTwoBeforeAnyCaseRuns) {
  const fs::path dir = scratch("bad_values");
  fs::create_directories(dir);
  const std::string problem = std::string(SCREWPROP_SOURCE_DIR) + "/problems/paper_maarco.yaml";
  const std::string study = "studies: [{name: a, kind: payload, problems: [" + problem + "], ";
  const std::vector<std::pair<std::string, std::string>> cases{
      {study + "parameters: {drive.blade_hight: [9 mm]}}]", "did you mean 'drive.blade_height'"},
      {study + "parameters: {drive.blade_height: [-5 mm]}}]", "drive.blade_height"},
      {study + "parameters: {model.failure_criterion: [papr]}}]", "'papr' is not one of"},
      {study + "substrates: [sno]}]", "unknown substrate 'sno'"},
      {study + "parameters: {drive.blade_height: []}}]", "expands to no case"},
      {study + "samples: {count: 3, keys: {drive.blade_height: [20 mm, 5 mm]}}}]", "bad bounds"},
      {"studies: [{name: u, kind: uncertainty, problems: [" + problem +
           "], uncertainty: {samples: 100, distributions: {cohesion: {dist: normal, cv: .inf}}}}]",
       "distributions.cohesion.cv"},  // refused by the reader (not a finite number), naming the key
      {"studies: [{name: s, kind: sweep, problems: [" + problem + "], x: drive.blade_height=1x:2x:5000, y: drive.ballast_diameter=1x:2x:5000}]",
       "more than the limit"},
  };
  for (const auto& [text, expected] : cases) {
    const fs::path m = dir / "m.yaml", out = dir / "out", log = dir / "log";
    fs::remove_all(out);
    write(m, text + "\n");
    EXPECT_EQ(run({"batch", m.string(), "--out", out.string(), "--quiet"}, log), 2) << text;
    EXPECT_NE(read(log).find(expected), std::string::npos) << read(log);
    EXPECT_NE(read(log).find("studies."), std::string::npos) << read(log);  // names the study
    EXPECT_TRUE(case_files(out).empty()) << text;
  }
  const fs::path log = dir / "log";
  EXPECT_EQ(run({"batch", kData + "mixed.batch.yaml", "--max-cases", "20", "--out", (dir / "o").string(), "--quiet"}, log), 2);
  EXPECT_NE(read(log).find("more than the limit of 20"), std::string::npos) << read(log);
  fs::remove_all(dir);
}

TEST(Integrity, AnUncertaintyStudyThatRejectsMostDrawsFailsNamingTheRate) {
  const fs::path dir = scratch("rejections");
  const fs::path m = dir / "r.yaml", out = dir / "out", log = dir / "log";
  write(m, "name: r\nstudies:\n  - name: wide\n    kind: uncertainty\n    problems: [" + std::string(SCREWPROP_SOURCE_DIR) +
               "/problems/paper_maarco.yaml]\n    substrates: [dry_sand]\n"
               "    uncertainty: {samples: 500, distributions: {friction_angle: {dist: normal, sd: 40 deg}}}\n");
  EXPECT_EQ(run({"batch", m.string(), "--out", out.string(), "--quiet"}, log), 3) << read(log);
  const std::string table = read(out / "results.csv");
  EXPECT_NE(table.find(",error,"), std::string::npos) << table;
  EXPECT_NE(table.find("of the draws fell outside the model's domain (limit 20%)"), std::string::npos) << table;
  fs::remove_all(dir);
}

TEST(Integrity, ResultFilesRecordTheOverrides) {
  const fs::path dir = scratch("overrides"), log = scratch("overrides.log");
  const std::string problem = std::string(SCREWPROP_SOURCE_DIR) + "/problems/paper_maarco.yaml";
  ASSERT_EQ(run({"payload", problem, "--substrate", "snow", "--set", "drive.blade_height=12mm", "--json"}, log), 0);
  EXPECT_NE(read(log).find("\"overrides\": [\n    \"drive.blade_height=12mm\"\n  ]"), std::string::npos) << read(log);
  const fs::path m = dir / "m.yaml";
  write(m, "studies: [{name: a, kind: payload, problems: [" + problem + "], substrates: [snow], parameters: {drive.blade_height: [12 mm]}}]\n");
  ASSERT_EQ(run({"batch", m.string(), "--out", (dir / "out").string(), "--quiet"}), 0);
  const auto files = case_files(dir / "out");
  ASSERT_EQ(files.size(), 1u);
  EXPECT_NE(files.begin()->second.find("\"overrides\":[\"drive.blade_height=12 mm\"]"), std::string::npos) << files.begin()->second;
  fs::remove_all(dir);
  fs::remove(log);
}

// ---- Typed data between the rooms (issue 8 item 5) ----


TEST(TypedData, TheDesignBlockReadsBackAsItWasWritten) {
  screwprop::Drive d;
  d.ballast_diameter = 0.061;
  d.blade_height = 0.0137;
  d.pitch_angle = 0.2;
  d.pitch_length = 0.05;
  d.length = 0.4;
  d.sinkage = 0.021;
  const nlohmann::json j = screwprop::design_to_json(d, 2.5);
  screwprop::Drive back;
  screwprop::design_from_json(j, back);
  EXPECT_EQ(back.ballast_diameter, d.ballast_diameter);
  EXPECT_EQ(back.blade_height, d.blade_height);
  EXPECT_NEAR(back.pitch_angle, d.pitch_angle, 1e-15);
  EXPECT_EQ(back.pitch_length, d.pitch_length);
  EXPECT_EQ(back.length, d.length);
  EXPECT_EQ(back.sinkage, d.sinkage);
  EXPECT_DOUBLE_EQ(j.at("envelope_m").get<double>(), 0.061 + 2 * 0.0137);
  nlohmann::json missing = j;
  missing.erase("sinkage_m");
  EXPECT_THROW(screwprop::design_from_json(missing, back), nlohmann::json::exception);
}

// ---- Journals, worker processes and tables (issue 12 items 2 and 4, issue 13 item 5) ----

namespace {
// `n` Ipopt cases of some milliseconds each: long enough to be interrupted at -j 2.
fs::path ipopt_batch(const fs::path& dir, int n) {
  const fs::path m = dir / "ipopt.batch.yaml";
  write(m, "name: ipopt\nstudies:\n  - name: opt\n    kind: optimize\n    problems: [" + std::string(SCREWPROP_SOURCE_DIR) +
               "/problems/paper_maarco.yaml]\n    substrates: [snow]\n    solvers: [ipopt]\n    samples: {count: " + std::to_string(n) +
               ", seed: 5, keys: {contact.mu_drive: [0.25, 0.45], contact.mu_substrate: [0.1, 0.3]}}\n");
  return m;
}
}  // namespace

TEST(Journal, IpoptCasesRunInWorkerProcessesThatStopOnSigtermAndResume) {
  const fs::path dir = scratch("ipopt_workers");
  const fs::path m = ipopt_batch(dir, 300), ref = dir / "ref", out = dir / "out", log = dir / "log";
  ASSERT_EQ(run({"batch", m.string(), "--out", ref.string(), "-j", "2", "--quiet"}), 0);
  // Two worker processes, each with its own journal.
  EXPECT_TRUE(fs::exists(ref / "journal" / "p1.jsonl"));
  EXPECT_TRUE(fs::exists(ref / "journal" / "p2.jsonl"));
  EXPECT_EQ(case_files(ref).size(), 300u);
  const pid_t pid = spawn({"batch", m.string(), "--out", out.string(), "-j", "2", "--quiet"});
  wait_for_cases(out, 10);
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_NE(read(out / "summary.json").find("\"interrupted\": true"), std::string::npos);
  const std::size_t done = case_files(out).size();
  ASSERT_GE(done, 10u);
  ASSERT_LT(done, 300u) << "the batch finished before the signal; make it longer";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(case_files(out).size(), done) << "a worker process outlived its parent";
  std::ifstream table(out / "results.csv");
  std::size_t rows = 0;
  for (std::string line; std::getline(table, line);) ++rows;
  EXPECT_EQ(rows, done + 1);
  ASSERT_EQ(run({"batch", m.string(), "--out", out.string(), "-j", "2", "--resume", "--quiet"}, log), 0) << read(log);
  EXPECT_NE(read(log).find("300 cases selected (" + std::to_string(done) + " already done), " + std::to_string(300 - done) + " run"),
            std::string::npos)
      << read(log);
  EXPECT_EQ(read(out / "results.csv"), read(ref / "results.csv"));
  fs::remove_all(dir);
}

TEST(Journal, ASigkilledParentTakesItsWorkersWithItAndResumeRedoesNone) {
  const fs::path dir = scratch("ipopt_kill");
  const fs::path m = ipopt_batch(dir, 300), out = dir / "out", log = dir / "log";
  const pid_t pid = spawn({"batch", m.string(), "--out", out.string(), "-j", "2", "--quiet"});
  wait_for_cases(out, 10);
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto before = case_files(out);
  ASSERT_GE(before.size(), 10u);
  ASSERT_LT(before.size(), 300u);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(case_files(out).size(), before.size()) << "a worker process outlived its parent";
  // The lock went with them: the resume runs at once.
  ASSERT_EQ(run({"batch", m.string(), "--out", out.string(), "--resume", "--quiet"}, log), 0) << read(log);
  EXPECT_NE(read(log).find("(" + std::to_string(before.size()) + " already done)"), std::string::npos) << read(log);
  const auto after = case_files(out);
  EXPECT_EQ(after.size(), 300u);
  for (const auto& [id, line] : before) EXPECT_EQ(after.at(id), line) << id << " was done twice";
  fs::remove_all(dir);
}

TEST(Tables, ResultsCsvReadsIntoPandasWithANumericColumnPerInputAndOutput) {
  const fs::path dir = scratch("pandas");
  const fs::path out = dir / "out", log = dir / "log", script = dir / "check.py";
  ASSERT_EQ(run({"batch", kData + "mixed.batch.yaml", "--out", out.string(), "--quiet"}), 3);
  // pandas with no post-processing: inputs in SI (their unit in the name), outputs as numbers, no JSON cells.
  write(script, R"(import sys, pandas as pd
t = pd.read_csv(sys.argv[1], float_precision="round_trip")
numeric = ["index", "drive.ballast_diameter_m", "drive.blade_height_m", "rover.payload_kg", "max_payload_kg",
           "utilization", "tau_max_pa", "fails", "design.blade_height_m", "iterations", "best_max_payload_kg", "points"]
wrong = [c for c in numeric if c not in t or not pd.api.types.is_numeric_dtype(t[c])]
assert not wrong, ("not numeric columns", wrong, list(t.columns))
assert not any(c in t for c in ("outputs", "parameters", "primary_value")), list(t.columns)
assert not any(isinstance(v, str) and v.startswith("{") for v in t.values.ravel()), "a JSON cell"
g = t[t.study == "grid"]
assert sorted(set(g["drive.blade_height_m"].round(12))) == [0.0045, 0.009, 0.027], sorted(set(g["drive.blade_height_m"]))
assert sorted(set(g["drive.ballast_diameter_m"].round(12))) == [0.024, 0.064, 0.104, 0.144], sorted(set(g["drive.ballast_diameter_m"]))
assert set(t[t.study == "options"]["model.sinkage_reference"]) == {"ballast", "blade_tip"}
assert t[t.kind == "check"]["fails"].isin([0, 1]).all()
r = g.iloc[5]
print(r["substrate"], repr(r["drive.ballast_diameter_m"]), repr(r["drive.blade_height_m"]), repr(r["max_payload_kg"]))
)");
  ASSERT_EQ(std::system(("/usr/bin/python3 '" + script.string() + "' '" + (out / "results.csv").string() + "' >'" + log.string() + "' 2>&1").c_str()), 0)
      << read(log);
  // The same design through `screwprop payload`, an independent path (the parser and the scalar model).
  std::istringstream row(read(log));
  std::string substrate;
  double d = 0, h = 0, payload = 0;
  ASSERT_TRUE(row >> substrate >> d >> h >> payload) << read(log);
  const fs::path json = dir / "payload.json";
  ASSERT_EQ(run({"payload", std::string(SCREWPROP_SOURCE_DIR) + "/problems/paper_maarco.yaml", "--substrate", substrate, "--set",
                 "drive.ballast_diameter=" + fmt_double(d), "--set", "drive.blade_height=" + fmt_double(h), "--json"},
                json),
            0)
      << read(json);
  const std::string text = read(json);
  const auto at = text.find("\"max_payload_kg\": ");
  ASSERT_NE(at, std::string::npos) << text;
  // Batch payload cases go through the batch kernel, which agrees with the scalar search to 1e-12 relative
  // (docs/performance.md).
  EXPECT_NEAR(std::strtod(text.c_str() + at + 18, nullptr), payload, 1e-12 * payload) << text;
  fs::remove_all(dir);
}

// A run computes what its case ids name: the problems as prepare_manifest parsed (and hashed) them, not the
// files as they are by the time a case runs (each file is parsed once for the whole batch).
TEST(Manifest, ARunComputesTheContentItsIdsHash) {
  using namespace screwprop;
  const fs::path dir = scratch("parsed_once");
  const fs::path m = editable_batch(dir);
  const fs::path ref = dir / "ref";
  ASSERT_EQ(run({"batch", m.string(), "--out", ref.string(), "--quiet"}), 0);
  const Manifest prepared = prepare_manifest(m.string());
  const fs::path snow = dir / "p" / "substrates" / "snow.yaml";
  write(snow, replace(read(snow), "cohesion: 1.03 kPa", "cohesion: 2.5 kPa"));  // edited after the ids were made
  BatchOptions o;
  o.quiet = true;
  o.out = (dir / "out").string();
  const BatchSummary s = run_batch(prepared, o);
  EXPECT_EQ(s.ok, 8);
  EXPECT_EQ(read(dir / "out" / "results.csv"), read(ref / "results.csv"));
  // And provenance.json gives the hash of that content, not of the file as it is now.
  EXPECT_EQ(nlohmann::json::parse(read(dir / "out" / "provenance.json")).at("inputs"),
            nlohmann::json::parse(read(ref / "provenance.json")).at("inputs"));
  // The control: the edited file does change the snow cases' results.
  const fs::path edited = dir / "edited";
  ASSERT_EQ(run({"batch", m.string(), "--out", edited.string(), "--quiet"}), 0);
  EXPECT_NE(read(edited / "results.csv"), read(ref / "results.csv"));
  fs::remove_all(dir);
}

// The cases a manifest expands to, and their ids, recomputed here from the recipe docs/batch.md gives
// (expansion order; slot = fnv1a of "study|kind|file name|substrates|solver|all_terrain|k=v;k=v|x|y"; content =
// fnv1a of "screwprop VERSION REVISION|kind|hash|hash...|substrates|solver|all_terrain|k=v;...|x|y"), so that
// a change of how cases are held cannot move a case id (and with it every resume and merge).
TEST(Manifest, CaseIdsAreTheHashesOfTheirDocumentedText) {
  using namespace screwprop;
  const Manifest m = prepare_manifest(kData + "mixed.batch.yaml");
  // "screwprop VERSION (REVISION)", as the program says of itself.
  const fs::path log = scratch("version.log");
  ASSERT_EQ(run({"--version"}, log), 0);
  std::string version = read(log);
  version = version.substr(0, version.find('\n'));
  const auto open = version.find(" ("), blank = version.find(' ');
  ASSERT_NE(open, std::string::npos);
  const std::string kVersion = version.substr(blank + 1, open - blank - 1), kGitRevision = version.substr(open + 2, version.size() - open - 3);
  auto hex = [](std::uint64_t h) {
    char b[17];
    std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
    return std::string(b);
  };
  const std::string problem = (fs::path(kData) / "../../../problems/paper_maarco.yaml").lexically_normal().string();
  const Problem p = load_problem(problem);
  std::map<std::string, std::string> file_of;  // substrate -> its file
  for (std::size_t k = 0; k < p.substrates.size(); ++k) file_of[p.substrates[k].name] = p.sources[k + 1];
  auto expect_case = [&](const BatchCase& c, const std::string& study, const std::string& kind, const std::string& sub,
                         const std::string& sets) {
    SCOPED_TRACE(c.index);
    EXPECT_EQ(c.study(), study);
    EXPECT_EQ(c.label(), sets);
    const std::string slot = fmt_index(c.index) + "-" + hex(fnv1a(study + "|" + kind + "|paper_maarco.yaml|" + sub + "||false|" + sets + "||"));
    const std::string content = "screwprop " + kVersion + " " + kGitRevision + "|" + kind + "|" +
                                hex(fnv1a(read(problem))) + "|" + hex(fnv1a(read(file_of.at(sub)))) + "|" + sub + "||false|" + sets + "||";
    EXPECT_EQ(c.slot(), slot);
    EXPECT_EQ(c.id(), slot + "-" + hex(fnv1a(content)));
  };
  // grid: every substrate of the problem, then ballast x blade with the blade fastest.
  std::size_t i = 0;
  const double lo = 24 * 1e-3, hi = 144 * 1e-3;  // {range: [24 mm, 144 mm, 4]}: lo + (hi - lo) i / 3
  const double ballast[4] = {lo, lo + (hi - lo) * 1 / 3, lo + (hi - lo) * 2 / 3, lo + (hi - lo) * 3 / 3};
  const char* blade[3] = {"4.5 mm", "9 mm", "27 mm"};
  for (const auto& s : p.substrates)
    for (double b : ballast)
      for (const char* h : blade) {
        ASSERT_LT(i, m.cases.size());
        expect_case(m.cases[i], "grid", "payload", s.name, "drive.ballast_diameter=" + fmt_double(b) + ";drive.blade_height=" + h);
        ++i;
      }
  // random: 10 seeded samples, each key drawn in turn from the 53 high bits of mt19937_64(3).
  std::mt19937_64 rng(3);
  for (int k = 0; k < 10; ++k, ++i) {
    const double payload = 20 * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
    const double height = 0.004 + 0.016 * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
    expect_case(m.cases[i], "random", "check", "snow", "rover.payload=" + fmt_double(payload) + ";drive.blade_height=" + fmt_double(height));
  }
  EXPECT_EQ(m.cases[i].study(), "options");
}

// ---- Study kind tradeoff, 1-D sweeps and ranges on any numeric key (issue 14 items 2 and 5) ----

namespace {
// Each (manifest text, expected message) of `bad`, written to `m`: exit 2, the message, and the manifest named.
void expect_bad_manifests(const fs::path& m, const fs::path& out, const fs::path& log,
                          const std::vector<std::pair<std::string, std::string>>& bad) {
  for (const auto& [text, expected] : bad) {
    fs::remove_all(out);
    write(m, text + "\n");
    EXPECT_EQ(run({"batch", m.string(), "--out", out.string(), "--quiet"}, log), 2) << text;
    EXPECT_NE(read(log).find(expected), std::string::npos) << read(log);
    EXPECT_NE(read(log).find(m.string()), std::string::npos) << read(log);  // names the manifest
  }
}
}  // namespace

TEST(Manifest, TradeoffStudiesOneAxisSweepsAndRangesOnAnyNumericKey) {
  const fs::path dir = scratch("tradeoff");
  const std::string design = std::string(SCREWPROP_SOURCE_DIR) + "/problems/maarco_design.yaml";
  const std::string paper = std::string(SCREWPROP_SOURCE_DIR) + "/problems/paper_maarco.yaml";
  const fs::path m = dir / "m.yaml", out = dir / "out", log = dir / "log";
  write(m, "name: t\nstudies:\n"
           "  - {name: pareto, kind: tradeoff, problems: [" + design + "], substrates: [snow], objectives: 'payload,drive_mass',"
           " points: 3, parameters: {optimize.envelope_max: {range: [175 mm, 185 mm, 2]}}}\n"
           "  - {name: torque, kind: tradeoff, problems: [" + design + "], substrates: [snow],"
           " vary: optimize.motor_torque_max=2:6:3}\n"
           "  - {name: line, kind: sweep, problems: [" + paper + "], substrates: [snow], x: drive.blade_height=0.5x:3x:4}\n"
           "  - {name: soils, kind: payload, problems: [" + paper + "], substrates: [snow],"
           " parameters: {snow.cohesion: {range: [0.5 kPa, 1.5 kPa, 3]}}}\n");
  ASSERT_EQ(run({"batch", m.string(), "--out", out.string(), "--quiet"}, log), 0) << read(log);
  const auto records = case_files(out);
  ASSERT_EQ(records.size(), 2u + 1u + 1u + 3u) << read(log);
  int fronts = 0, lines = 0;
  std::vector<std::string> payloads;
  for (const auto& [id, line] : records) {
    const auto csv_at = line.find("\"csv\":\"");
    const std::string csv = csv_at == std::string::npos ? "" : line.substr(csv_at + 7, line.find('"', csv_at + 7) - csv_at - 7);
    if (line.find("\"kind\":\"tradeoff\"") != std::string::npos) {
      ++fronts;
      EXPECT_NE(line.find("\"status\":\"converged\""), std::string::npos) << line;
      ASSERT_EQ(csv.rfind("tradeoffs/", 0), 0u) << line;
      const std::string text = read(out / csv);
      EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 4) << csv;  // header and three points
      const bool pareto = line.find("\"study\":\"pareto\"") != std::string::npos;
      EXPECT_EQ(text.rfind(pareto ? "front,epsilon_kg," : "front,optimize.motor_torque_max_nm,", 0), 0u) << text.substr(0, 60);
      if (pareto) EXPECT_NE(line.find("\"dominated\":0"), std::string::npos) << line;
    }
    if (line.find("\"kind\":\"sweep\"") != std::string::npos) {
      ++lines;
      const std::string text = read(out / csv);
      EXPECT_EQ(text.rfind("drive.blade_height_m,x_factor,max_payload_kg,", 0), 0u) << text.substr(0, 60);
      EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 5);
    }
    if (line.find("\"study\":\"soils\"") != std::string::npos) {
      const auto at = line.find("\"max_payload_kg\":");
      ASSERT_NE(at, std::string::npos) << line;
      payloads.push_back(line.substr(at, line.find_first_of(",}", at) - at));
    }
  }
  EXPECT_EQ(fronts, 3);
  EXPECT_EQ(lines, 1);
  // The cohesion range reached the substrate: three different payloads.
  std::sort(payloads.begin(), payloads.end());
  EXPECT_EQ(std::unique(payloads.begin(), payloads.end()) - payloads.begin(), 3) << payloads.size();

  // Mistakes name the file and the key.
  const std::string head = "studies: [{name: a, kind: ";
  const std::vector<std::pair<std::string, std::string>> bad{
      {head + "payload, problems: [" + paper + "], parameters: {sno.cohesion: {range: [1 kPa, 2 kPa, 2]}}}]", "sno"},
      {head + "optimize, problems: [" + design + "], parameters: {optimize.motor_torqe_max: {range: [2, 3, 2]}}}]",
       "optimize.motor_torqe_max"},
      {head + "tradeoff, problems: [" + design + "], vary: optimize.motor_torque_max=2:6:3, objectives: 'payload,drive_mass'}]",
       "studies.a.objectives"},
      {head + "tradeoff, problems: [" + design + "]}]", "studies.a.vary"},
      {head + "tradeoff, problems: [" + design + "], objectives: 'payload,mass'}]", "studies.a.objectives"},
      {head + "tradeoff, problems: [" + design + "], vary: drive.lenght=0.8x:1.2x:3}]", "drive.lenght"},
      {head + "tradeoff, problems: [" + design + "], vary: drive.length=0.8x:1.2x:3, points: 4}]", "studies.a.points"},
  };
  expect_bad_manifests(m, out, log, bad);
  fs::remove_all(dir);
}

// ---- Every key of the optimize: section as a manifest parameter (docs/batch.md) ----

namespace {
// The value of the first "key": in a journal record or a JSON document, up to the next ',', '}' or line end.
std::string field(const std::string& line, const std::string& key) {
  const auto at = line.find("\"" + key + "\":");
  if (at == std::string::npos) return "";
  const auto from = line.find_first_not_of(' ', at + key.size() + 3);
  return line.substr(from, line.find_first_of(",}\n", from) - from);
}
}  // namespace

TEST(Manifest, NonNumericOptimizeKeysVaryAsLists) {
  const fs::path dir = scratch("optimize_keys");
  const std::string design = std::string(SCREWPROP_SOURCE_DIR) + "/problems/maarco_design.yaml";
  const fs::path m = dir / "m.yaml", out = dir / "out", log = dir / "log";
  write(m, "name: o\nstudies:\n"
           "  - {name: hessian, kind: optimize, problems: [" + design + "], substrates: [snow], solvers: [ipopt],"
           " parameters: {optimize.hessian: [exact, lbfgs]}}\n"
           "  - {name: solver, kind: optimize, problems: [" + design + "], substrates: [snow],"
           " parameters: {optimize.solver: [slsqp, ipopt]}}\n");
  ASSERT_EQ(run({"batch", m.string(), "--out", out.string(), "--quiet"}, log), 0) << read(log);
  std::map<std::string, std::string> by_value;  // the case's parameter set ("KEY=VALUE"): its record
  for (const auto& [id, line] : case_files(out)) {
    const std::string set = field(line, "overrides");  // ["KEY=VALUE"]
    by_value[set.substr(2, set.size() - 4)] = line;
    EXPECT_EQ(field(line, "status"), "\"converged\"") << line;
  }
  ASSERT_EQ(by_value.size(), 4u) << read(log);
  for (const char* k : {"optimize.hessian=exact", "optimize.hessian=lbfgs", "optimize.solver=slsqp", "optimize.solver=ipopt"})
    ASSERT_TRUE(by_value.count(k)) << k;
  // The solver the optimum reports is the parameter's.
  EXPECT_NE(by_value["optimize.solver=slsqp"].find("\"solver\":\"slsqp\""), std::string::npos) << by_value["optimize.solver=slsqp"];
  EXPECT_NE(by_value["optimize.solver=ipopt"].find("\"solver\":\"ipopt\""), std::string::npos) << by_value["optimize.solver=ipopt"];
  // The Hessian reached Ipopt: each case's iterations are those of `screwprop optimize --hessian` with that
  // choice (which differ: Newton steps against a quasi-Newton approximation), at the same optimum.
  std::map<std::string, std::string> iterations;
  for (const std::string h : {"exact", "lbfgs"}) {
    const fs::path json = dir / (h + ".json");
    ASSERT_EQ(run({"optimize", design, "--substrate", "snow", "--solver", "ipopt", "--hessian", h, "--json"}, json), 0) << read(json);
    iterations[h] = field(read(json), "iterations");
    EXPECT_EQ(field(by_value["optimize.hessian=" + h], "iterations"), iterations[h]) << h;
  }
  EXPECT_NE(iterations["exact"], iterations["lbfgs"]);
  const double exact = std::stod(field(by_value["optimize.hessian=exact"], "max_payload_kg"));
  const double lbfgs = std::stod(field(by_value["optimize.hessian=lbfgs"], "max_payload_kg"));
  EXPECT_NEAR(lbfgs, exact, 1e-5 * exact);

  // One variable's bounds as a parameter: each case optimises within its own.
  write(m, "name: v\nstudies:\n  - {name: bounds, kind: optimize, problems: [" + design + "], substrates: [snow],"
           " parameters: {optimize.variables.drive.ballast_diameter: ['[40 mm, 150 mm]', '[40 mm, 250 mm]']}}\n");
  const fs::path bounds = dir / "bounds";
  ASSERT_EQ(run({"batch", m.string(), "--out", bounds.string(), "--quiet"}, log), 0) << read(log);
  std::map<std::string, double> diameter;
  for (const auto& [id, line] : case_files(bounds)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["status"], "converged") << line;
    diameter[j["overrides"][0].get<std::string>()] = j["outputs"]["design"]["ballast_diameter_m"].get<double>();
  }
  ASSERT_EQ(diameter.size(), 2u);
  EXPECT_LE(diameter["optimize.variables.drive.ballast_diameter=[40 mm, 150 mm]"], 0.15 * (1 + 1e-12));
  EXPECT_GT(diameter["optimize.variables.drive.ballast_diameter=[40 mm, 250 mm]"], 0.16);  // the file's bounds: D* = 175 mm

  // Mistakes name the manifest and the key.
  const std::string head = "studies: [{name: a, kind: optimize, problems: [" + design + "], substrates: [snow], ";
  const std::vector<std::pair<std::string, std::string>> bad{
      {head + "parameters: {optimize.hessian: [exact, newton]}}]", "optimize.hessian: 'newton' is not one of exact | lbfgs"},
      {head + "parameters: {optimize.hessian: {range: [1, 2, 2]}}}]", "'optimize.hessian' is none"},
      {head + "parameters: {optimize.solver: [slsqp, simplex]}}]", "'simplex' is not one of"},
      {head + "solvers: [ipopt], parameters: {optimize.solver: [slsqp]}}]", "studies.a.solvers"},
      {head + "parameters: {optimize.starts: [1, 0]}}]", "studies.a.parameters.optimize.starts"},
      {head + "parameters: {optimize.hesian: [exact]}}]", "did you mean 'optimize.hessian'"},
      {head + "parameters: {optimize.variables.drive.ballast_diameter: ['[40 mm, 150 mm]', '[40 mm]']}}]",
       "studies.a.parameters.optimize.variables.drive.ballast_diameter"},
      {head + "parameters: {optimize.variables.drive.ballast_diamter: ['[40 mm, 150 mm]']}}]", "did you mean 'drive.ballast_diameter'"},
  };
  expect_bad_manifests(m, out, log, bad);
  fs::remove_all(dir);
}

TEST(Manifest, TradeoffCaseIdsHashTheirFront) {
  using namespace screwprop;
  const fs::path dir = scratch("tradeoff_ids");
  const std::string problem = std::string(SCREWPROP_SOURCE_DIR) + "/problems/maarco_design.yaml";
  const fs::path m = dir / "m.yaml";
  write(m, "studies: [{name: f, kind: tradeoff, problems: [" + problem + "], substrates: [snow],"
           " objectives: 'payload,cost_of_transport', points: 4}]\n");
  const Manifest a = prepare_manifest(m.string());
  ASSERT_EQ(a.cases.size(), 1u);
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(
      fnv1a("f|tradeoff|maarco_design.yaml|snow||false|||" "|vary=|objectives=payload,cost_of_transport|eps=|points=4")));
  EXPECT_EQ(a.cases[0].slot(), "000000-" + std::string(b));
  // Another front is another case: its slot and its id change.
  write(m, "studies: [{name: f, kind: tradeoff, problems: [" + problem + "], substrates: [snow],"
           " objectives: 'payload,cost_of_transport', points: 5}]\n");
  const Manifest c = prepare_manifest(m.string());
  EXPECT_NE(c.cases[0].slot(), a.cases[0].slot());
  EXPECT_NE(c.cases[0].id(), a.cases[0].id());
  fs::remove_all(dir);
}
