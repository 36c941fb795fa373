// `screwprop batch` and `screwprop merge`.
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "screwprop/batch/batch_runner.hpp"
#include "screwprop/cli/commands.hpp"
#include "screwprop/report/json.hpp"
#include "screwprop/report/table.hpp"
#include "screwprop/config/errors.hpp"

namespace screwprop::cli {
namespace fs = std::filesystem;

namespace {
// The summary table: per study its counts and, for studies of up to 24 cases, every case.
void print_summary(const std::string& dir) {
  std::ifstream f(fs::path(dir) / "results.csv");
  std::string header, line;
  std::getline(f, header);
  struct Study {
    int cases = 0, good = 0;
    std::vector<std::vector<std::string>> rows;
  };
  std::map<std::string, Study> studies;
  std::vector<std::string> order;
  // The table's own CSV: fields may be quoted; split honouring quotes.
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::string cur;
    bool quoted = false;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const char ch = s[i];
      if (quoted) {
        if (ch == '"' && i + 1 < s.size() && s[i + 1] == '"') cur += '"', ++i;
        else if (ch == '"') quoted = false;
        else cur += ch;
      } else if (ch == '"') {
        quoted = true;
      } else if (ch == ',') {
        out.push_back(cur);
        cur.clear();
      } else {
        cur += ch;
      }
    }
    out.push_back(cur);
    return out;
  };
  while (std::getline(f, line)) {
    const auto c = split(line);
    if (c.size() < 11) continue;
    auto& st = studies[c[2]];
    if (st.cases == 0) order.push_back(c[2]);
    ++st.cases;
    const std::string& status = c[8];
    st.good += status == "ok" || status == "converged" || status == "passed";
    std::string params = c[7].size() > 40 ? c[7].substr(0, 37) + "..." : c[7];
    st.rows.push_back({c[2], c[3], fs::path(c[4]).stem().string(), c[5], c[6], params, status, c[9], c[10]});
  }
  Table t({"study", "kind", "file", "substrate", "solver", "parameters", "status", "output", "value"});
  for (const auto& name : order) {
    const auto& st = studies[name];
    if (st.cases <= 24) {
      for (const auto& r : st.rows) t.add(r);
    } else {
      t.add({name, st.rows[0][1], "", "", "", fmt::format("{} cases", st.cases), fmt::format("{} good", st.good), st.rows[0][7], "(see results.csv)"});
    }
  }
  std::cout << t.str();
}
}  // namespace

int run_batch_command(const BatchArgs& a) {
  const Manifest m = load_manifest(a.manifest);
  BatchOptions o;
  o.jobs = a.jobs;
  o.out = a.out;
  o.resume = a.resume;
  o.quiet = a.quiet;
  if (!a.shard.empty()) {
    int k = 0, n = 0;
    char slash = 0;
    std::istringstream in(a.shard);
    if (!(in >> k >> slash >> n) || slash != '/' || !in.eof() || n < 1 || k < 1 || k > n)
      throw ConfigError("--shard", "--shard", 0, fmt::format("'{}' is not K/N with 1 <= K <= N", a.shard));
    o.shard_index = k;
    o.shard_count = n;
  }
  if (a.jobs < 1) throw ConfigError("-j", "-j", 0, "needs at least one job");
  install_batch_signal_handlers();
  const BatchSummary s = run_batch(m, o);
  std::cout << fmt::format("{}: {} cases selected ({} already done), {} run: {} finished, {} failed, in {:.2f} s{}\n", m.name, s.selected,
                           s.skipped, s.run, s.ok, s.failed, s.seconds, s.interrupted ? " (interrupted: --resume finishes it)" : "");
  if (!a.quiet) print_summary(a.out);
  if (s.interrupted) return 130;
  return s.failed ? kExitNotConverged : kExitOk;
}

int run_merge(const MergeArgs& a) {
  const int rows = merge_batches(a.dirs, a.out);
  std::cout << fmt::format("merged {} folders: {} cases in {}\n", a.dirs.size(), rows, a.out);
  return kExitOk;
}

}  // namespace screwprop::cli
