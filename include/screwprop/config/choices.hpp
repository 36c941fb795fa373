#pragma once
// The EnumTable<E> (model/options.hpp) of every string-to-enum choice of the optimize section and of replay
// files: one table per enum with name, meaning and, where the key may be left out, the default. The readers
// and their messages use these tables; the manifest's choices are in config/manifest_file.hpp.
#include <array>
#include <string_view>

#include "screwprop/model/options.hpp"
#include "screwprop/optimize/design_problem.hpp"
#include "screwprop/simulate/motor_command.hpp"
#include "screwprop/simulate/verification.hpp"

namespace screwprop {

/// Ipopt's Hessian of the Lagrangian (`optimize.hessian`, `--hessian`).
enum class HessianChoice { exact, lbfgs };

template <>
struct EnumTable<Formulation> {
  static constexpr std::string_view key = "optimize.formulation";
  static constexpr Formulation fallback = Formulation::simultaneous;
  static constexpr std::array<EnumChoice<Formulation>, 2> choices{{
      {Formulation::simultaneous, "simultaneous", "N and tau are variables, eq 50-51 equality constraints"},
      {Formulation::reduced, "reduced", "N and tau eliminated by the closed forms (no equality constraints)"},
  }};
};

template <>
struct EnumTable<HessianChoice> {
  static constexpr std::string_view key = "optimize.hessian";
  static constexpr HessianChoice fallback = HessianChoice::exact;
  static constexpr std::array<EnumChoice<HessianChoice>, 2> choices{{
      {HessianChoice::exact, "exact", "AutoDiff Hessian with eigenvalue perturbation"},
      {HessianChoice::lbfgs, "lbfgs", "Ipopt's limited-memory quasi-Newton approximation"},
  }};
};

template <>
struct EnumTable<Expectation> {
  static constexpr std::string_view key = "expect";
  static constexpr Expectation fallback = Expectation::any;
  static constexpr std::array<EnumChoice<Expectation>, 3> choices{{
      {Expectation::stick, "stick", "both drives must stick: the substrate holds"},
      {Expectation::slip, "slip", "a drive must slip: the substrate fails"},
      {Expectation::any, "any", "no expectation on stick or slip"},
  }};
};

/// No default: a motor command must say its mode.
template <>
struct EnumTable<MotorCommand::Mode> {
  static constexpr std::string_view key = "mode";
  static constexpr std::array<EnumChoice<MotorCommand::Mode>, 3> choices{{
      {MotorCommand::Mode::constant, "constant", "a constant torque"},
      {MotorCommand::Mode::table, "table", "torque from a [time, torque] table, linear between rows"},
      {MotorCommand::Mode::speed, "speed", "PI speed control with a torque limit"},
  }};
};

}  // namespace screwprop
