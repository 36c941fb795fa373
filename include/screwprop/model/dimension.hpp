#pragma once
// Physical dimensions of the model's inputs: what unit a key's value must carry.

namespace screwprop {

/// Exponents of length, mass, time and plane angle. Angle is kept as a dimension of its own so that a
/// bare number can never be mistaken for degrees or radians.
struct Dimension {
  int length = 0, mass = 0, time = 0, angle = 0;
  friend bool operator==(const Dimension&, const Dimension&) = default;
};

namespace dim {
inline constexpr Dimension none{};
inline constexpr Dimension length{1, 0, 0, 0};
inline constexpr Dimension mass{0, 1, 0, 0};
inline constexpr Dimension time{0, 0, 1, 0};
inline constexpr Dimension angle{0, 0, 0, 1};
inline constexpr Dimension inertia{2, 1, 0, 0};      // kg m^2
inline constexpr Dimension pressure{-1, 1, -2, 0};   // Pa
inline constexpr Dimension density{-3, 1, 0, 0};     // kg/m^3
inline constexpr Dimension force{1, 1, -2, 0};       // N
inline constexpr Dimension torque{2, 1, -2, 0};      // N m
inline constexpr Dimension power{2, 1, -3, 0};       // W
inline constexpr Dimension speed{1, 0, -1, 0};       // m/s
inline constexpr Dimension angular_speed{0, 0, -1, 1};  // rad/s
}  // namespace dim

}  // namespace screwprop
