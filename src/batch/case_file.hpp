#pragma once
// The records of a batch's journal (journal/*.jsonl, one JSON object a line), and what a finished case keeps
// in memory for the tables: its status, error and outputs flattened into named cells.
#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "screwprop/batch/manifest.hpp"

namespace screwprop {

/// The output columns of results.csv, by name, numbered once per process (shared by all workers).
std::uint32_t output_column(std::string_view name);
const std::string& output_column_name(std::uint32_t id);

/// One output of a case in results.csv: a number or a text (no cell for a null).
struct Cell {
  std::uint32_t column = 0;
  bool is_text = false;
  double number = 0;
  std::string text;
};

/// What results.csv and timings.csv need of a finished case.
struct Outcome {
  int index = 0;
  std::string status, error;
  std::vector<Cell> cells;
  double seconds = 0;
  bool good() const { return status == "ok" || status == "converged" || status == "passed"; }
};

/// The outputs object of a case as cells: objects by dotted names ("design.blade_height_m"), arrays of
/// objects by their "name" or "parameter" ("active_constraints.bearing.multiplier"), other arrays as text
/// joined with ';', booleans as 0 / 1, nulls as no cell.
void flatten_outputs(const nlohmann::json& outputs, std::vector<Cell>& cells, const std::string& prefix = "");

/// What a journal record says a case was: the fields of a BatchCase, owned (a record need not be a case of
/// the current manifest), with the same accessors, so that the tables are built from either.
struct CaseDescription {
  int index = 0;
  std::string id_text, slot_text, study_name;
  StudyKind kind_value = StudyKind::payload;
  std::string file_name;
  std::vector<std::string> substrate_names;
  std::optional<SolverKind> solver_value;
  std::vector<std::pair<std::string, std::string>> sets;

  const std::string& id() const { return id_text; }
  const std::string& study() const { return study_name; }
  StudyKind kind() const { return kind_value; }
  const std::string& file() const { return file_name; }
  const std::vector<std::string>& substrates() const { return substrate_names; }
  const std::optional<SolverKind>& solver() const { return solver_value; }
  std::size_t set_count() const { return sets.size(); }
  const std::string& key(std::size_t k) const { return sets[k].first; }
  std::string_view value(std::size_t k) const { return sets[k].second; }
  std::string label() const;
  std::string substrate_label() const;
  std::string solver_name() const;
};

/// Numbers of the journal and the tables, appended without fmt's runtime format parsing (a few of them a
/// case): the characters of fmt's "{}" (shortest round trip; "inf"/"-inf", nothing for a NaN), of "{}" for
/// an integer, and of "{:.6f}".
void put_number(std::string& out, double x);
void put_index(std::string& out, long long i);
void put_fixed6(std::string& out, double x);

/// Appends a case's id: built from its hashes, or the text of a record.
void put_id(std::string& out, const BatchCase& c);
inline void put_id(std::string& out, const CaseDescription& c) { out += c.id_text; }

/// Input files and the fnv1a of their content, by path.
using InputFiles = std::map<std::string, std::string>;

/// A journal record read back.
struct CaseRecord {
  CaseDescription description;
  Outcome outcome;
  /// The files behind the case (or more), with their hashes when it ran: its inputs line's, shared by the
  /// records after that line (null: none known).
  std::shared_ptr<const InputFiles> input_files;
};

struct CaseRecordCheck {
  std::optional<CaseRecord> record;  ///< a case's record
  std::shared_ptr<const InputFiles> inputs;  ///< or an inputs line; both empty when the line is invalid
  bool inputs_line = false;                  ///< the line is (or was meant to be) an inputs line
  bool own_inputs = false;                   ///< the record lists its files itself (the earlier layout)
  std::string problem;               ///< why invalid: "not JSON", "missing key 'status'", ...
};

/// The journal line {"inputs":{"<file>":"<fnv1a>",...}} ending in '\n': the input files of the records that
/// follow it in its file, up to the next such line (docs/batch.md#the-journal). A journal starts with one.
std::string inputs_line(const InputFiles& files);

/// Reads and validates one journal line against the schema the runner writes: a record, or an inputs line.
/// A record of the current layout takes its input files from `inputs_before` (the last inputs line before it
/// in its file); one of the earlier layout carries its own. Never throws for bad content.
CaseRecordCheck read_case_record(const std::string& line, const std::shared_ptr<const InputFiles>& inputs_before = nullptr);

/// The record of a finished case, one line ending in '\n'. `outputs` is a JSON object's text.
std::string case_record_line(const BatchCase& c, std::string_view status, std::string_view outputs, std::string_view error,
                             double seconds);

/// The parts of a record that every case of a group repeats, formatted once per group.
struct RecordParts {
  const CaseGroup* group = nullptr;
  std::string middle;
  double seconds = -1;  ///< and the last "seconds" written, with its text (the cases of a chunk share it)
  std::string seconds_text;
};

/// case_record_line, appended to `out`, with the group's parts taken from (or put into) `parts`.
void append_case_record(std::string& out, const BatchCase& c, RecordParts& parts, std::string_view status, std::string_view outputs,
                        std::string_view error, double seconds);

/// The output results.csv's summary shows for each kind of study.
const char* primary_output(std::string_view kind);

}  // namespace screwprop
