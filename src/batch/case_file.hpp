#pragma once
// cases/<id>.json, read back: every file is checked against the schema the runner writes (keys and their
// types), since a folder on disk can hold anything (a truncated copy, a hand edit, a file of another tool).
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "screwprop/batch/batch_runner.hpp"

namespace screwprop {

struct CaseRecord {
  ResultRow row;
  std::map<std::string, std::string> input_files;  ///< file -> fnv1a of its content when the case ran
};

struct CaseFileCheck {
  std::optional<CaseRecord> record;  ///< empty when the file is not a valid case file
  std::string problem;               ///< why not: "not JSON", "missing key 'status'", ...
};

/// Reads and validates one case file; its id must equal the file's name. Never throws for bad content.
CaseFileCheck read_case_file(const std::filesystem::path& path);

}  // namespace screwprop
