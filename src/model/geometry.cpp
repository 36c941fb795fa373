#include "screwprop/model/geometry.hpp"

#include <fmt/format.h>

#include <cmath>
#include "screwprop/model/units.hpp"

namespace screwprop {

std::optional<DomainProblem> geometry_problem(const Drive& d, const ModelOptions& opt) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  auto not_positive = [](std::string key, double v) {
    return DomainProblem{key, fmt::format("must be positive and finite (got {})", v)};
  };
  if (!positive(d.ballast_diameter)) return not_positive("drive.ballast_diameter", d.ballast_diameter);
  if (!positive(d.blade_height)) return not_positive("drive.blade_height", d.blade_height);
  if (!positive(d.length)) return not_positive("drive.length", d.length);
  if (!positive(d.sinkage)) return not_positive("drive.sinkage", d.sinkage);
  if (opt.pitch_mode == PitchMode::fixed_angle) {
    if (!std::isfinite(d.pitch_angle) || d.pitch_angle <= 0 || d.pitch_angle >= std::numbers::pi / 2)
      return DomainProblem{"drive.pitch_angle", fmt::format("must lie in (0 deg, 90 deg) (got {} deg)",
                                                            d.pitch_angle * kDegreesPerRadian)};
  } else if (!positive(d.pitch_length)) {
    return not_positive("drive.pitch_length", d.pitch_length);
  }
  const double Rb = d.ballast_diameter / 2, r = Rb + d.blade_height;
  if (opt.sinkage_reference == SinkageReference::blade_tip && d.blade_height >= d.sinkage)
    return DomainProblem{"drive.sinkage",
                         fmt::format("with model.sinkage_reference = blade_tip the blade tip is {} m deep, not more "
                                     "than the blade height {} m: the ballast is out of the soil",
                                     d.sinkage, d.blade_height)};
  const double depth = (opt.sinkage_reference == SinkageReference::ballast ? Rb : r) - d.sinkage;
  if (depth <= -Rb)
    return DomainProblem{"drive.sinkage",
                         fmt::format("{} m buries the drive: the surface is at or above the ballast top", d.sinkage)};
  return std::nullopt;
}

}  // namespace screwprop
