#pragma once
// The distribution of one uncertain property (a manifest's uncertainty study, a substrate file's
// `distributions:` block, an optimize section's `reliability:` block; docs/batch.md, docs/config.md): the names
// the files use. The types and the sampler are the optimiser's (optimize/property_sample.hpp).
#include <array>
#include <string_view>

#include "screwprop/model/options.hpp"
#include "screwprop/optimize/property_sample.hpp"

namespace screwprop {

template <>
struct EnumTable<Distribution::Shape> {
  static constexpr std::string_view key = "dist";
  static constexpr Distribution::Shape fallback = Distribution::Shape::normal;
  static constexpr std::array<EnumChoice<Distribution::Shape>, 3> choices{{
      {Distribution::Shape::normal, "normal", "normal around the nominal value, sd = cv x nominal (or sd)"},
      {Distribution::Shape::lognormal, "lognormal", "lognormal with mean the nominal value and cv"},
      {Distribution::Shape::uniform, "uniform", "uniform on nominal +- cv x nominal"},
  }};
};

template <>
struct EnumTable<Sampling> {
  static constexpr std::string_view key = "sampling";
  static constexpr Sampling fallback = Sampling::monte_carlo;
  static constexpr std::array<EnumChoice<Sampling>, 2> choices{{
      {Sampling::monte_carlo, "monte_carlo", "independent seeded draws"},
      {Sampling::latin_hypercube, "lhs", "Latin hypercube: one draw per equal-probability stratum of each property"},
  }};
};

}  // namespace screwprop
