// The atomic writers on real files: what is read back is what was written, whatever the piece sizes around
// the writer's 1 MiB buffer; nothing but the target is left in the folder; an uncommitted writer leaves the
// old file untouched; failures name the path.
#include "screwprop/io/atomic_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace screwprop;

namespace {

fs::path scratch_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("screwprop_atomic_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}

std::string pattern(std::size_t n, unsigned seed) {
  std::mt19937 gen(seed);
  std::string s(n, '\0');
  for (auto& c : s) c = static_cast<char>('a' + gen() % 26);
  return s;
}

}  // namespace

TEST(AtomicFile, WholeFileRoundTripsAndLeavesOnlyTheTarget) {
  const fs::path dir = scratch_dir("whole");
  for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{(1 << 20) - 1}, std::size_t{(1 << 20) + 7}}) {
    const std::string content = pattern(n, static_cast<unsigned>(n));
    write_file_atomic((dir / "sub" / "out.txt").string(), content, n % 2 == 0);
    EXPECT_EQ(read(dir / "sub" / "out.txt"), content) << n;
    EXPECT_EQ(entries(dir / "sub"), std::vector<std::string>{"out.txt"}) << n;
  }
  fs::remove_all(dir);
}

TEST(AtomicFile, StreamedPiecesOfEverySizeRoundTrip) {
  const fs::path dir = scratch_dir("stream");
  std::mt19937 gen(7);
  // Piece sizes from one byte to twice the buffer, so pieces are buffered, flushed and written straight.
  std::uniform_int_distribution<std::size_t> size(1, 2u << 20);
  std::string expected;
  {
    AtomicFileWriter writer((dir / "table.csv").string());
    for (int i = 0; i < 12; ++i) {
      const std::string piece = pattern(i % 3 == 0 ? size(gen) : size(gen) % 5000 + 1, static_cast<unsigned>(i));
      writer.append(piece);
      expected += piece;
    }
    EXPECT_FALSE(fs::exists(dir / "table.csv"));  // nothing at the target before commit
    writer.commit();
  }
  EXPECT_EQ(read(dir / "table.csv"), expected);
  EXPECT_EQ(entries(dir), std::vector<std::string>{"table.csv"});
  fs::remove_all(dir);
}

TEST(AtomicFile, AWriterDroppedBeforeCommitLeavesTheOldFile) {
  const fs::path dir = scratch_dir("drop");
  write_file_atomic((dir / "out.txt").string(), "old\n");
  {
    AtomicFileWriter writer((dir / "out.txt").string());
    writer.append(pattern(3u << 20, 1));  // large enough to have reached the temporary file
  }
  EXPECT_EQ(read(dir / "out.txt"), "old\n");
  EXPECT_EQ(entries(dir), std::vector<std::string>{"out.txt"});
  fs::remove_all(dir);
}

TEST(AtomicFile, FailuresNameThePath) {
  const fs::path dir = scratch_dir("fail");
  // A regular file where a folder should be: the temporary cannot be created beside the target.
  write_file_atomic((dir / "plain").string(), "x");
  const std::string target = (dir / "plain" / "out.txt").string();
  try {
    write_file_atomic(target, "y");
    FAIL() << "expected an error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("plain"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
