#pragma once
#include <string>
#include <string_view>

namespace screwprop {

/// Writes `content` to `path` through a temporary file in the same folder and a rename, so that a reader
/// (or a killed process) never sees half a file. Creates missing parent folders. `sync` also flushes the data
/// to disk before the rename (survives a power cut, at a millisecond or so per file). Throws std::runtime_error.
void write_file_atomic(const std::string& path, const std::string& content, bool sync = true);

/// Writes all of `data` to `fd`, retrying short writes and EINTR; std::runtime_error naming `path` otherwise.
void write_all(int fd, std::string_view data, const std::string& path);

/// The same, for a file written a piece at a time (a table of many rows, without all of it in memory): the
/// pieces go to a temporary file beside `path`, and commit() renames it into place. A writer destroyed
/// without commit() removes its temporary. Throws std::runtime_error naming the path.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(const std::string& path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  /// Buffers `text`, writing when a buffer of about a megabyte is full; a piece of 64 KiB or more goes straight
  /// out (after what is buffered), without a copy.
  void append(std::string_view text);
  /// Writes what is buffered, fsyncs when `sync`, and renames the file into place.
  void commit(bool sync = true);

 private:
  void flush();
  std::string path_, tmp_, buffer_;
  int fd_ = -1;
};

}  // namespace screwprop
