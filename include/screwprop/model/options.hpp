#pragma once
// The model's enumerated choices (docs/model.md §2–4), each in one table: name, meaning, default.
// The config parser, the CLI help and docs/model.md all read these tables.
#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace screwprop {

/// Which of pitch angle and pitch length holds fixed when D or h change (docs/model.md §2).
enum class PitchMode { fixed_angle, fixed_length };
/// What the sinkage s is measured to (docs/model.md §2).
enum class SinkageReference { ballast, blade_tip };
/// How a drive's load is shared by the substrate elements along it (docs/model.md §2).
enum class LoadSharing { distributed, single };
/// The shear strength of the substrate (docs/model.md §4, paper eq 65).
enum class FailureCriterion { paper, mohr_coulomb };
/// How the mass of a drive follows its size (docs/optimize.md).
enum class DriveMassModel { fixed, shell };

template <class E>
struct OptionChoice {
  E value;
  std::string_view name;
  std::string_view meaning;
};

template <class E>
struct OptionTable;

template <>
struct OptionTable<PitchMode> {
  static constexpr std::string_view key = "model.pitch_mode";
  static constexpr PitchMode fallback = PitchMode::fixed_angle;
  static constexpr std::array<OptionChoice<PitchMode>, 2> choices{{
      {PitchMode::fixed_angle, "fixed_angle", "helix angle at the blade tip holds; P = 2 pi r tan(phi)"},
      {PitchMode::fixed_length, "fixed_length", "pitch length holds; phi = atan(P / (2 pi r))"},
  }};
};
template <>
struct OptionTable<SinkageReference> {
  static constexpr std::string_view key = "model.sinkage_reference";
  static constexpr SinkageReference fallback = SinkageReference::ballast;
  static constexpr std::array<OptionChoice<SinkageReference>, 2> choices{{
      {SinkageReference::ballast, "ballast", "the ballast's lowest point is s below the surface"},
      {SinkageReference::blade_tip, "blade_tip", "the blade tip is s below the surface (needs h < s)"},
  }};
};
template <>
struct OptionTable<LoadSharing> {
  static constexpr std::string_view key = "model.load_sharing";
  static constexpr LoadSharing fallback = LoadSharing::distributed;
  static constexpr std::array<OptionChoice<LoadSharing>, 2> choices{{
      {LoadSharing::distributed, "distributed", "the L/P elements of a drive share its load evenly"},
      {LoadSharing::single, "single", "one element carries the whole drive load (eq 53 literally)"},
  }};
};
template <>
struct OptionTable<FailureCriterion> {
  static constexpr std::string_view key = "model.failure_criterion";
  static constexpr FailureCriterion fallback = FailureCriterion::paper;
  static constexpr std::array<OptionChoice<FailureCriterion>, 2> choices{{
      {FailureCriterion::paper, "paper", "tau_sub = c - sigma_ms tan(phi_F) (eq 65, sign corrected: compression strengthens)"},
      {FailureCriterion::mohr_coulomb, "mohr_coulomb", "tangent to Mohr's circle: c cos(phi_F) - sigma_ms sin(phi_F)"},
  }};
};

template <>
struct OptionTable<DriveMassModel> {
  static constexpr std::string_view key = "drive.mass_model";
  static constexpr DriveMassModel fallback = DriveMassModel::fixed;
  static constexpr std::array<OptionChoice<DriveMassModel>, 2> choices{{
      {DriveMassModel::fixed, "fixed", "drive.mass whatever the geometry (the paper's 2.25 kg)"},
      {DriveMassModel::shell, "shell", "fittings + shell, end caps and blade of the given thicknesses and material"},
  }};
};

template <class E>
std::string_view option_name(E value) {
  for (const auto& c : OptionTable<E>::choices)
    if (c.value == value) return c.name;
  return "?";
}

template <class E>
std::optional<E> parse_option(std::string_view name) {
  for (const auto& c : OptionTable<E>::choices)
    if (c.name == name) return c.value;
  return std::nullopt;
}

/// "a | b | c": the allowed names, for error messages and help.
template <class E>
std::string option_names() {
  std::string out;
  for (const auto& c : OptionTable<E>::choices) {
    if (!out.empty()) out += " | ";
    out += c.name;
  }
  return out;
}

/// The model choices of one evaluation (defaults are the spec's).
struct ModelOptions {
  PitchMode pitch_mode = OptionTable<PitchMode>::fallback;
  SinkageReference sinkage_reference = OptionTable<SinkageReference>::fallback;
  LoadSharing load_sharing = OptionTable<LoadSharing>::fallback;
  FailureCriterion failure_criterion = OptionTable<FailureCriterion>::fallback;
};

}  // namespace screwprop
