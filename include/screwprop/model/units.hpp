#pragma once
// Angle conversions: the code works in radians, files and reports speak degrees. One constant each way.
#include <numbers>

namespace screwprop {

inline constexpr double kDegreesPerRadian = 180 / std::numbers::pi;  ///< [deg/rad]
inline constexpr double kRadiansPerDegree = std::numbers::pi / 180;  ///< [rad/deg]

}  // namespace screwprop
