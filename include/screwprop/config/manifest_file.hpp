#pragma once
// Batch manifests (YAML, docs/batch.md): studies over problems x substrates x solvers x parameter sets,
// expanded into a deterministic list of cases. Read by the config layer beside the other file readers; the
// batch layer runs the cases.
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "screwprop/config/distribution.hpp"
#include "screwprop/model/options.hpp"
#include "screwprop/optimize/solver.hpp"

namespace screwprop {

enum class StudyKind { check, payload, sweep, optimize, replay, uncertainty, tradeoff };
std::string_view study_kind_name(StudyKind k);

/// No default: a study must say its kind.
template <>
struct EnumTable<StudyKind> {
  static constexpr std::string_view key = "kind";
  static constexpr std::array<EnumChoice<StudyKind>, 7> choices{{
      {StudyKind::check, "check", "stresses and U at each case's payload"},
      {StudyKind::payload, "payload", "maximum payload per case"},
      {StudyKind::sweep, "sweep", "a payload map over two keys (x, y), or a line over one (x)"},
      {StudyKind::optimize, "optimize", "the optimum design per case (solvers, all_terrain)"},
      {StudyKind::replay, "replay", "a transient replay and its verification (replays)"},
      {StudyKind::uncertainty, "uncertainty", "reliability of a design under uncertain properties"},
      {StudyKind::tradeoff, "tradeoff", "a trade-off front (vary) or Pareto front (objectives, eps, points) per case"},
  }};
};

/// A tradeoff study's front: `vary` (KEY=LO:HI:N, as `tradeoff --vary`), or `objectives` (payload,NAME) with
/// `eps` (LO:HI:N, or empty) and `points`, as `tradeoff --objectives --eps --points`.
struct TradeoffStudy {
  std::string vary, objectives, eps;
  int points = 9;
  /// "vary=...|objectives=...|eps=...|points=N": what the case ids hash.
  std::string text() const;
};

struct UncertaintySpec {
  int samples = 1000;
  std::uint64_t seed = 1;
  double reliability = 0.95;
  std::map<std::string, Distribution> distributions;  ///< cohesion, friction_angle, density, mu_drive, mu_substrate
  Sampling sampling = Sampling::monte_carlo;          ///< `sampling: monte_carlo | lhs`
  bool sobol = true;                                  ///< first-order and total Sobol indices of m* per property
};

/// The parameter sets of one study, held once for all its files, substrates and solvers: its keys (every set
/// of a study has the same keys, in the same order) and, per set, one value of each key as --set text. The
/// texts live in one arena, each distinct value of an axis once (a grid repeats its values); a case is a
/// row of this table, not a copy of it (a batch of 10^5 cases holds about 10^5 rows of value numbers).
struct ParameterTable {
  std::vector<std::string> keys;
  std::string arena;                  ///< every value's text, back to back
  std::vector<std::uint32_t> ends;    ///< value v is arena[ends[v - 1], ends[v])  (ends[-1] = 0)
  std::vector<std::uint32_t> cells;   ///< rows x keys.size() value numbers, row by row
  std::size_t rows = 1;               ///< a study without parameters has one, empty, set
  std::uint32_t add_value(std::string_view text);
  std::string_view value(std::size_t v) const {
    const std::size_t b = v ? ends[v - 1] : 0;
    return std::string_view(arena).substr(b, ends[v] - b);
  }
  std::string_view text(std::size_t row, std::size_t k) const { return value(cells[row * keys.size() + k]); }
};

/// What the cases of one study, file, substrate list and solver share.
struct CaseGroup {
  std::string study;
  StudyKind kind = StudyKind::payload;
  std::string file;      ///< problem file (replay file for replay studies), as a path from the working folder
  std::vector<std::string> substrates;  ///< one, or all of them for all-terrain; empty for replays (the file's)
  std::optional<SolverKind> solver;     ///< optimize only
  bool all_terrain = false;
  std::string sweep_x, sweep_y;         ///< sweep only (sweep_y empty: a 1-D sweep)
  TradeoffStudy tradeoff;               ///< tradeoff only
  UncertaintySpec uncertainty;          ///< uncertainty only
  std::shared_ptr<const ParameterTable> parameters;
  /// Every file the cases read, with its fnv1a (hex). Null until the batch layer's address_cases().
  std::shared_ptr<const std::vector<std::pair<std::string, std::string>>> input_files;
};

/// One unit of work, compact: its index, its group, its row of the study's parameter table and the two
/// hashes of its id (32 bytes; the strings are built when asked for).
struct BatchCase {
  int index = 0;
  std::uint32_t row = 0;
  /// fnv1a of what the case is (study, kind, file name, substrates, solver, parameters, sweep axes): the
  /// slot "000042-<hash>" names the case's CSV; a case whose inputs change keeps its slot.
  std::uint64_t slot_hash = 0;
  /// fnv1a of everything the result depends on (the content of every file the case reads, the uncertainty
  /// block, the overrides, the screwprop version and revision): id "<slot>-<hash>". Set by address_cases().
  std::uint64_t content_hash = 0;
  const CaseGroup* group = nullptr;  ///< owned by the Manifest

  std::string slot() const;
  std::string id() const;
  void append_id(std::string& out) const;  ///< id() appended, without a temporary
  const std::string& study() const { return group->study; }
  StudyKind kind() const { return group->kind; }
  const std::string& file() const { return group->file; }
  const std::vector<std::string>& substrates() const { return group->substrates; }
  const std::optional<SolverKind>& solver() const { return group->solver; }
  bool all_terrain() const { return group->all_terrain; }
  const std::string& sweep_x() const { return group->sweep_x; }
  const std::string& sweep_y() const { return group->sweep_y; }
  const UncertaintySpec& uncertainty() const { return group->uncertainty; }
  const TradeoffStudy& tradeoff() const { return group->tradeoff; }
  const std::shared_ptr<const std::vector<std::pair<std::string, std::string>>>& input_files() const { return group->input_files; }
  /// The parameter set: set_count() pairs of key(k) = value(k), as --set text.
  std::size_t set_count() const { return group->parameters->keys.size(); }
  const std::string& key(std::size_t k) const { return group->parameters->keys[k]; }
  std::string_view value(std::size_t k) const { return group->parameters->text(row, k); }
  /// The number of value(k) in the study's table: equal numbers, equal texts (a grid repeats its values).
  std::uint32_t value_number(std::size_t k) const { return group->parameters->cells[row * set_count() + k]; }
  std::string label() const;            ///< "key=value;key=value"
  std::string substrate_label() const;  ///< the substrates joined with "+" (tables only; never parsed back)
  std::string solver_name() const;      ///< "" when the kind has no solver
  std::vector<std::string> overrides() const;  ///< the parameter set as "key=value" --set overrides
};

struct Problem;
/// Problem files parsed without overrides, by path.
using ParsedProblems = std::map<std::string, std::shared_ptr<const Problem>>;

struct Manifest {
  std::string path, name;
  /// Each problem file of the cases, as the batch layer parsed it while checking and addressing them: the
  /// input hashes of the case ids are those of the text of this parse, so a run takes its problems from here
  /// instead of parsing the files again.
  ParsedProblems problems;
  std::vector<std::string> inputs;   ///< every file the cases read, for provenance
  std::vector<std::string> studies;  ///< study names, in manifest order (a study may expand to no case)
  std::vector<std::shared_ptr<CaseGroup>> groups;  ///< what the cases point at
  std::vector<BatchCase> cases;
};

/// Limits on what a manifest may expand to, checked while expanding (before anything is allocated for it).
struct ManifestLimits {
  std::size_t max_cases = 10'000'000;  ///< cases in the whole manifest (--max-cases)
};

/// Loads and expands a manifest. Paths inside it are relative to the manifest. Throws ConfigError naming the
/// study and key. The cases have their slot; the batch layer's validate_manifest() and address_cases() come next.
Manifest load_manifest(const std::string& path, const ManifestLimits& limits = {});

/// FNV-1a 64-bit, for case ids and input hashes; fnv1a_extend continues a hash with more text, so that a
/// text built of pieces hashes without being built.
inline constexpr std::uint64_t kFnv1aOffset = 1469598103934665603ull;
inline std::uint64_t fnv1a_extend(std::uint64_t h, std::string_view text) {
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}
std::uint64_t fnv1a(const std::string& text);

}  // namespace screwprop
