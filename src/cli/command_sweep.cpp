// `screwprop sweep`: a CSV grid of maximum payload per substrate.
#include <fmt/format.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <iostream>

#include "screwprop/cli/commands.hpp"
#include "screwprop/report/json.hpp"
#include "screwprop/report/table.hpp"
#include "screwprop/study/sweep.hpp"
#include "screwprop/io/atomic_file.hpp"

namespace screwprop::cli {

namespace {

// A CSV written as its rows come, through a temporary file beside `path` renamed over it at the end
// (io/atomic_file.hpp's discipline: a failure or a kill leaves no half file under the name).
class StreamingFile {
 public:
  explicit StreamingFile(std::string path) : path_(std::move(path)) {
    const std::filesystem::path target(path_);
    if (target.has_parent_path()) std::filesystem::create_directories(target.parent_path());
    tmp_ = path_ + ".tmp.XXXXXX";
    fd_ = ::mkstemp(tmp_.data());
    if (fd_ < 0) throw std::runtime_error("cannot create a temporary file beside " + path_ + ": " + std::strerror(errno));
    buffer_.reserve(kFlushAt + 4096);
  }
  StreamingFile(const StreamingFile&) = delete;
  StreamingFile& operator=(const StreamingFile&) = delete;
  ~StreamingFile() {
    if (fd_ >= 0) {
      ::close(fd_);
      ::unlink(tmp_.c_str());
    }
  }
  std::string& buffer() { return buffer_; }
  void maybe_flush() {
    if (buffer_.size() >= kFlushAt) flush();
  }
  // Writes the rest, syncs and renames into place.
  void commit() {
    flush();
    ::fchmod(fd_, 0644);
    const int fd = fd_;
    fd_ = -1;
    if (::fsync(fd) != 0 || ::close(fd) != 0) {
      ::unlink(tmp_.c_str());
      throw std::runtime_error("cannot flush " + path_ + ": " + std::strerror(errno));
    }
    if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
      const std::string why = std::strerror(errno);
      ::unlink(tmp_.c_str());
      throw std::runtime_error("cannot rename into " + path_ + ": " + why);
    }
  }

 private:
  static constexpr std::size_t kFlushAt = 1 << 20;
  void flush() {
    const char* data = buffer_.data();
    std::size_t left = buffer_.size();
    while (left > 0) {
      const ssize_t n = ::write(fd_, data, left);
      if (n < 0) {
        if (errno == EINTR) continue;
        throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
      }
      data += n;
      left -= static_cast<std::size_t>(n);
    }
    buffer_.clear();
  }
  std::string path_, tmp_, buffer_;
  int fd_ = -1;
};

}  // namespace

int run_sweep(const CommonArgs& args, const SweepArgs& sweep) {
  const Problem p = load_problem(args.problem, args.sets);
  const auto subs = select_substrates(p, args.substrates);
  const SweepAxis x = parse_axis(sweep.x, p.vehicle, "--x");
  const SweepAxis y = parse_axis(sweep.y, p.vehicle, "--y");
  if (x.key == y.key) throw ConfigError("--y", y.key, 0, "sweeps the same key as --x");

  auto out = envelope("sweep", p, p.vehicle, args.sets);
  out["x"] = {{"key", x.key}, {"values_si", x.values}};
  out["y"] = {{"key", y.key}, {"values_si", y.values}};
  const bool tier = tier_on(p.vehicle);
  std::vector<std::string> header{"substrate", "points", "ok", "infeasible", "unbounded", "invalid"};
  if (tier) header.insert(header.end(), {"buried", "immobile"});
  header.insert(header.end(), {"max payload [kg]", "csv"});
  Table t(header);
  for (const auto& s : subs) {
    const std::string file = (std::filesystem::path(sweep.out) / (s.name + ".csv")).string();
    // Rows go to the file as the chunks come: memory of a few chunks, whatever the grid (issue 12).
    StreamingFile csv(file);
    csv.buffer() = sweep_csv_header(x, y, tier);
    const SweepSummary sum = stream_sweep(
        p.vehicle, s, x, y,
        [&](const SweepPoint& pt) {
          append_sweep_csv_row(csv.buffer(), x, y, pt, tier);
          csv.maybe_flush();
        },
        sweep.threads);
    csv.commit();
    out["results"].push_back({{"substrate", s.name}, {"csv", file}, {"points", sum.points}, {"ok", sum.ok},
                              {"infeasible", sum.infeasible}, {"unbounded", sum.unbounded}, {"invalid", sum.invalid},
                              {"best_max_payload_kg", sum.best_max_payload}});
    if (tier) {
      out["results"].back()["buried"] = sum.buried;
      out["results"].back()["immobile"] = sum.immobile;
    }
    std::vector<std::string> row{s.name, std::to_string(sum.points), std::to_string(sum.ok),
                                 std::to_string(sum.infeasible), std::to_string(sum.unbounded), std::to_string(sum.invalid)};
    if (tier) row.insert(row.end(), {std::to_string(sum.buried), std::to_string(sum.immobile)});
    row.insert(row.end(), {num(sum.best_max_payload), file});
    t.add(row);
  }
  write_file_atomic((std::filesystem::path(sweep.out) / "sweep.json").string(), out.dump(2) + "\n");
  if (args.json)
    std::cout << out.dump(2) << "\n";
  else
    std::cout << fmt::format("{}: sweep of {} x {}\n", p.name, x.key, y.key) << t.str();
  return kExitOk;
}

}  // namespace screwprop::cli
