#pragma once
// Append-only journals: one record a line, each record (or chunk of records) handed to the kernel with one
// write(2) on an O_APPEND descriptor, so a killed process leaves whole lines and at most one torn last line.
// docs/batch.md ("The journal") gives the fsync policy.
#include <string>
#include <string_view>
#include <vector>

namespace screwprop {

class JournalWriter {
 public:
  JournalWriter() = default;
  /// Opens (creating, or appending to) `path`. Throws std::runtime_error naming the path.
  explicit JournalWriter(const std::string& path);
  JournalWriter(JournalWriter&& o) noexcept;
  JournalWriter& operator=(JournalWriter&& o) noexcept;
  JournalWriter(const JournalWriter&) = delete;
  JournalWriter& operator=(const JournalWriter&) = delete;
  ~JournalWriter();

  /// Appends `lines` (whole records, each ending in '\n') with one write(2) (more only if the kernel takes
  /// part of it, e.g. on a full disk). Throws std::runtime_error naming the path.
  void append(std::string_view lines);
  /// fsync: the records so far survive an operating-system crash. Throws std::runtime_error.
  void sync();
  bool is_open() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }

 private:
  int fd_ = -1;
  std::string path_;
};

/// The lines of a journal file. A last line without its '\n' (a write cut short by a kill) is not among
/// `lines`; `torn` says there was one.
struct JournalLines {
  std::vector<std::string> lines;
  bool torn = false;
};
/// Reads a journal; throws std::runtime_error when the file cannot be read.
JournalLines read_journal(const std::string& path);

}  // namespace screwprop
