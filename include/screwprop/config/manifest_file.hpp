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

enum class StudyKind { check, payload, sweep, optimize, replay, uncertainty };
std::string_view study_kind_name(StudyKind k);

/// No default: a study must say its kind.
template <>
struct EnumTable<StudyKind> {
  static constexpr std::string_view key = "kind";
  static constexpr std::array<EnumChoice<StudyKind>, 6> choices{{
      {StudyKind::check, "check", "stresses and U at each case's payload"},
      {StudyKind::payload, "payload", "maximum payload per case"},
      {StudyKind::sweep, "sweep", "a payload map over two keys (x, y)"},
      {StudyKind::optimize, "optimize", "the optimum design per case (solvers, all_terrain)"},
      {StudyKind::replay, "replay", "a transient replay and its verification (replays)"},
      {StudyKind::uncertainty, "uncertainty", "reliability of a design under uncertain properties"},
  }};
};

struct UncertaintySpec {
  int samples = 1000;
  std::uint64_t seed = 1;
  double reliability = 0.95;
  std::map<std::string, Distribution> distributions;  ///< cohesion, friction_angle, density, mu_drive, mu_substrate
};

/// One unit of work: everything needed to run it, nothing that depends on how the batch runs.
struct BatchCase {
  int index = 0;
  /// "000042-<names>": the index and a hash of what the case is (study, kind, file name, substrates, solver,
  /// parameters, sweep axes). Names the case's CSV; a case whose inputs change keeps its slot.
  std::string slot;
  /// "<slot>-<content>": the slot and a hash of everything the result depends on (the content of every file
  /// the case reads, the uncertainty block, the overrides, the screwprop version and revision). Set by the
  /// batch layer's address_cases(); a case file is current exactly when its id equals this.
  std::string id;
  std::string study;
  StudyKind kind = StudyKind::payload;
  std::string file;      ///< problem file (replay file for replay studies), as a path from the working folder
  std::vector<std::string> substrates;  ///< one, or all of them for all-terrain; empty for replays (the file's)
  std::optional<SolverKind> solver;     ///< optimize only
  bool all_terrain = false;
  std::vector<std::pair<std::string, std::string>> sets;  ///< parameter set, as --set key=value pairs
  std::string sweep_x, sweep_y;                           ///< sweep only
  UncertaintySpec uncertainty;                            ///< uncertainty only
  /// Every file the case reads, with its fnv1a (hex); shared by the cases that read the same files (a
  /// batch of 10^5 cases holds one list per problem and substrate, not one per case). Null until addressed.
  std::shared_ptr<const std::vector<std::pair<std::string, std::string>>> input_files;
  std::string label() const;            ///< "key=value;key=value"
  std::string substrate_label() const;  ///< the substrates joined with "+" (tables only; never parsed back)
  std::string solver_name() const;      ///< "" when the kind has no solver
  std::vector<std::string> overrides() const;  ///< the parameter set as "key=value" --set overrides
};

struct Manifest {
  std::string path, name;
  std::vector<std::string> inputs;   ///< every file the cases read, for provenance
  std::vector<std::string> studies;  ///< study names, in manifest order (a study may expand to no case)
  std::vector<BatchCase> cases;
};

/// Limits on what a manifest may expand to, checked while expanding (before anything is allocated for it).
struct ManifestLimits {
  std::size_t max_cases = 10'000'000;  ///< cases in the whole manifest (--max-cases)
};

/// Loads and expands a manifest. Paths inside it are relative to the manifest. Throws ConfigError naming the
/// study and key. The cases have their slot; the batch layer's validate_manifest() and address_cases() come next.
Manifest load_manifest(const std::string& path, const ManifestLimits& limits = {});

/// FNV-1a 64-bit, for case ids and input hashes.
std::uint64_t fnv1a(const std::string& text);

}  // namespace screwprop
