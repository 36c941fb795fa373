// Shared by the CLI test programs: run the screwprop program as a user would, and write problem files.
#pragma once
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>

namespace screwprop::cli_test {

namespace fs = std::filesystem;

inline const std::string kSource = SCREWPROP_SOURCE_DIR;
inline const std::string kPaper = kSource + "/problems/paper_maarco.yaml";

struct CmdResult {
  int code;
  std::string out, err;
};

/// Runs `screwprop ARGS`; `prefix` goes before the program on the shell line (e.g. "cd DIR && ").
inline CmdResult run(const std::string& args, const std::string& prefix = "") {
  const fs::path err_file = fs::temp_directory_path() / ("screwprop_cli_test_" + std::to_string(::getpid()) + ".err");
  const std::string cmd = prefix + std::string(SCREWPROP_BINARY) + " " + args + " 2>" + err_file.string();
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int status = ::pclose(pipe);
  std::ifstream ef(err_file);
  std::stringstream err;
  err << ef.rdbuf();
  fs::remove(err_file);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out, err.str()};
}

// A problem file beside the real substrates, with `text` in place of the paper's.
inline std::string problem_with(const std::string& text) {
  static int counter = 0;
  const fs::path p = fs::path(kSource) / "problems" / ("cli_test_tmp_" + std::to_string(::getpid()) + "_" +
                                                       std::to_string(counter++) + ".yaml");
  std::ofstream(p) << text;
  return p.string();
}

inline std::string paper_text() {
  std::ifstream f(kPaper);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

inline std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

class CliFile : public ::testing::Test {
 protected:
  void TearDown() override {
    for (const auto& f : files_) fs::remove(f);
  }
  std::string file(const std::string& text) {
    files_.push_back(problem_with(text));
    return files_.back();
  }
  std::vector<std::string> files_;
};
}  // namespace screwprop::cli_test
