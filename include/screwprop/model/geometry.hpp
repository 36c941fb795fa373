#pragma once
// Geometry of one helical drive and of the substrate element between two blade turns (docs/model.md §2).
#include <cmath>
#include <numbers>
#include <optional>
#include <string>

#include "screwprop/model/options.hpp"
#include "screwprop/model/parameters.hpp"
#include "screwprop/model/scalar.hpp"

namespace screwprop {

/// The drive's shape variables as one scalar type, so the same formulas give values and derivatives.
template <class T>
struct ShapeT {
  T ballast_diameter;  ///< D [m]
  T blade_height;      ///< h [m]
  T pitch;             ///< phi [rad] with fixed_angle, P [m] with fixed_length
  T length;            ///< L [m]
  T sinkage;           ///< s [m]
};

/// The members of ShapeT, to name one at run time (a design variable, a sensitivity parameter).
enum class ShapeField { ballast_diameter, blade_height, pitch, length, sinkage };

template <class T>
T& shape_field(ShapeT<T>& x, ShapeField f) {
  switch (f) {
    case ShapeField::ballast_diameter: return x.ballast_diameter;
    case ShapeField::blade_height: return x.blade_height;
    case ShapeField::pitch: return x.pitch;
    case ShapeField::length: return x.length;
    case ShapeField::sinkage: return x.sinkage;
  }
  return x.sinkage;
}

template <class T>
struct GeometryT {
  T ballast_radius;    ///< R_b = D/2 [m]
  T effective_radius;  ///< r = R_b + h: the blade tip, where the forces act (eq 22-23) [m]
  T pitch_length;      ///< P [m]
  T pitch_angle;       ///< phi, helix angle at r: tan(phi) = P / (2 pi r) [rad]
  T surface_depth;     ///< d: depth of the surface line below the axis; < 0 above it [m]
  T alpha_ballast;     ///< wetted half-angle of the ballast, acos(d/R_b) [rad]
  T alpha_tip;         ///< wetted half-angle at the blade tip, acos(d/r) [rad]
  T area_blade;        ///< A_blade = seg(r) - seg(R_b): blade face of one element (eq 54) [m^2]
  T area_ballast;      ///< A_ballast = 2 alpha(R_b) R_b P: ballast contact face of one element [m^2]
  T area_wall;         ///< A_wall = 2 alpha(r) r P: face on the stationary substrate [m^2]
  T volume;            ///< V = A_blade P [m^3]
  T elements;          ///< n_e: elements sharing one drive's load, L/P or 1 [-]
};
using Geometry = GeometryT<double>;

/// r = D/2 + h: the blade tip of a drive of ballast diameter D [m] and blade height h [m], in [m] (eq 22-23).
template <class T>
T tip_radius(const T& ballast_diameter, const T& blade_height) {
  return ballast_diameter / 2.0 + blade_height;
}

/// D + 2h: the outer diameter of a drive, blade tips included [m] (the optimiser's envelope).
template <class T>
T outer_diameter(const T& ballast_diameter, const T& blade_height) {
  return ballast_diameter + 2.0 * blade_height;
}

/// P = 2 pi r tan(phi): the pitch [m] of a helix of angle phi [rad] at radius r [m].
template <class T>
T pitch_length_of(const T& radius, const T& pitch_angle) {
  using std::tan;
  return 2.0 * std::numbers::pi * radius * tan(pitch_angle);
}

/// phi = atan(P / (2 pi r)): the helix angle [rad] of a pitch P [m] at radius r [m].
template <class T>
T pitch_angle_of(const T& radius, const T& pitch_length) {
  using std::atan2;
  const T circumference = 2.0 * std::numbers::pi * radius;
  return atan2(pitch_length, circumference);  // atan2: AutoDiffScalar has no atan
}

/// Circular segment of radius R below a chord at distance d from the centre: R^2 a - d sqrt(R^2 - d^2).
template <class T>
T segment_area(const T& R, const T& d, T* half_angle = nullptr) {
  using std::acos;
  using std::sqrt;
  T alpha;
  const double ratio = value_of(d) / value_of(R);
  if (ratio >= 1.0)
    alpha = T(0.0) * R;  // keeps the derivative vector's size for AutoDiff
  else if (ratio <= -1.0)
    alpha = T(std::numbers::pi) + T(0.0) * R;
  else
    alpha = acos(d / R);
  if (half_angle) *half_angle = alpha;
  const T chord2 = R * R - d * d;
  const T half_chord = value_of(chord2) > 0 ? T(sqrt(chord2)) : T(0.0 * R);
  return R * R * alpha - d * half_chord;
}

template <class T>
GeometryT<T> compute_geometry(const ShapeT<T>& x, const ModelOptions& opt) {
  GeometryT<T> g;
  g.ballast_radius = x.ballast_diameter / 2.0;
  g.effective_radius = tip_radius(x.ballast_diameter, x.blade_height);
  if (opt.pitch_mode == PitchMode::fixed_angle) {
    g.pitch_angle = x.pitch;
    g.pitch_length = pitch_length_of(g.effective_radius, x.pitch);
  } else {
    g.pitch_length = x.pitch;
    g.pitch_angle = pitch_angle_of(g.effective_radius, x.pitch);
  }
  g.surface_depth = (opt.sinkage_reference == SinkageReference::ballast ? g.ballast_radius : g.effective_radius) -
                    x.sinkage;
  const T seg_tip = segment_area(g.effective_radius, g.surface_depth, &g.alpha_tip);
  const T seg_ballast = segment_area(g.ballast_radius, g.surface_depth, &g.alpha_ballast);
  g.area_blade = seg_tip - seg_ballast;
  g.area_ballast = 2.0 * g.alpha_ballast * g.ballast_radius * g.pitch_length;
  g.area_wall = 2.0 * g.alpha_tip * g.effective_radius * g.pitch_length;
  g.volume = g.area_blade * g.pitch_length;
  g.elements = opt.load_sharing == LoadSharing::distributed ? T(x.length / g.pitch_length) : T(1.0 + 0.0 * x.length);
  return g;
}

/// Area of one turn of a helicoid between radii a and b with pitch P:
/// integral of 2 pi sqrt(rho^2 + c^2) d rho, c = P / 2 pi, = pi [rho sqrt(rho^2 + c^2) + c^2 ln(rho + sqrt(rho^2 + c^2))].
template <class T>
T helicoid_turn_area(const T& a, const T& b, const T& pitch) {
  using std::log;
  using std::sqrt;
  const T c = pitch / (2.0 * std::numbers::pi);
  auto F = [&](const T& rho) -> T {
    const T q = sqrt(rho * rho + c * c);
    return rho * q + c * c * log(rho + q);
  };
  return std::numbers::pi * (F(b) - F(a));
}

/// Mass of one drive [kg]: drive.mass with the fixed model; with the shell model the fittings plus a ballast
/// shell (side and two end caps) and a blade of L/P turns, all of one material (docs/optimize.md).
template <class T>
T drive_mass(const GeometryT<T>& g, const T& length, const Drive& d) {
  if (d.mass_model == DriveMassModel::fixed) return T(d.mass) + 0.0 * length;
  const T Rb = g.ballast_radius;
  const T shell = (2.0 * std::numbers::pi * Rb * length + 2.0 * std::numbers::pi * Rb * Rb) * d.shell_thickness;
  const T blade = length / g.pitch_length * helicoid_turn_area(Rb, g.effective_radius, g.pitch_length) * d.blade_thickness;
  return d.fittings_mass + d.material_density * (shell + blade);
}

/// The mass of water both ballasts displace when submerged, 2 rho_w pi R_b^2 L [kg], for a water density
/// rho_w [kg/m^3]: the hollow ballasts float the rover when it is at least the rover's mass (docs/optimize.md).
template <class T>
T displaced_water_mass(const GeometryT<T>& g, const T& length, double water_density) {
  return 2.0 * water_density * std::numbers::pi * g.ballast_radius * g.ballast_radius * length;
}

/// The drive's shape as the options read it.
inline ShapeT<double> shape_of(const Drive& d, const ModelOptions& opt) {
  return {d.ballast_diameter, d.blade_height,
          opt.pitch_mode == PitchMode::fixed_angle ? d.pitch_angle : d.pitch_length, d.length, d.sinkage};
}

inline Geometry compute_geometry(const Drive& d, const ModelOptions& opt) {
  return compute_geometry(shape_of(d, opt), opt);
}

/// Why a drive cannot be evaluated: the config key at fault and the reason.
struct DomainProblem {
  std::string key;
  std::string message;
};

/// The first way the drive leaves the model's domain, or nullopt when it can be evaluated.
std::optional<DomainProblem> geometry_problem(const Drive& d, const ModelOptions& opt);

}  // namespace screwprop
