#include "screwprop/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace screwprop {

// One code path for whole-file and streamed writes: the writer's temporary file, flush, fsync and rename.
void write_file_atomic(const std::string& path, const std::string& content, bool sync) {
  AtomicFileWriter writer(path);
  writer.append(content);
  writer.commit(sync);
}

AtomicFileWriter::AtomicFileWriter(const std::string& path) : path_(path), tmp_(path + ".tmp.XXXXXX") {
  namespace fs = std::filesystem;
  const fs::path target(path);
  if (target.has_parent_path()) fs::create_directories(target.parent_path());
  fd_ = ::mkstemp(tmp_.data());
  if (fd_ < 0) throw std::runtime_error("cannot create a temporary file beside " + path + ": " + std::strerror(errno));
}

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(tmp_.c_str());
  }
}

void AtomicFileWriter::append(std::string_view text) {
  constexpr std::size_t kBuffer = 1 << 20, kDirect = 1 << 16;
  if (text.size() >= kDirect) {
    flush();
    write_all(fd_, text, path_);  // large pieces go straight to the file, not through a copy
    return;
  }
  if (buffer_.size() + text.size() >= kBuffer) flush();
  buffer_ += text;
}

void write_all(int fd, std::string_view data, const std::string& path) {
  const char* at = data.data();
  std::size_t left = data.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, at, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
    }
    at += n;
    left -= static_cast<std::size_t>(n);
  }
}

void AtomicFileWriter::flush() {
  write_all(fd_, buffer_, path_);
  buffer_.clear();
}

void AtomicFileWriter::commit(bool sync) {
  flush();
  ::fchmod(fd_, 0644);
  const int fd = fd_;
  fd_ = -1;
  // The descriptor is closed whether or not fsync succeeded (a failed fsync used to leak it).
  const bool synced = !sync || ::fsync(fd) == 0;
  const int sync_errno = errno;
  const bool closed = ::close(fd) == 0;
  if (!synced || !closed) {
    const std::string why = std::strerror(synced ? errno : sync_errno);
    ::unlink(tmp_.c_str());
    throw std::runtime_error("cannot flush " + path_ + ": " + why);
  }
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp_.c_str());
    throw std::runtime_error("cannot rename into " + path_ + ": " + why);
  }
}

}  // namespace screwprop
