#include "screwprop/model/check.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>

#include "screwprop/model/keys.hpp"
#include "screwprop/model/units.hpp"

namespace screwprop {

Geometry valid_geometry(const Vehicle& v) {
  if (auto why = geometry_problem(v.drive, v.options)) throw DesignError(why->key, why->message);
  const Geometry g = compute_geometry(v.drive, v.options);
  if (!(g.pitch_angle > 0 && g.pitch_angle < std::numbers::pi / 2))
    throw DesignError("drive.pitch_length",
                      fmt::format("gives a helix angle of {} deg, outside (0, 90) deg", g.pitch_angle * kDegreesPerRadian));
  if (self_locking(g.pitch_angle, v.contact.mu_drive))
    throw DesignError("contact.mu_drive", fmt::format(
        "the drive self-locks: mu1 tan(phi) = {:.4g} >= 1 (contact.mu_drive = {}, helix angle {:.4g} deg); "
        "eq 51 has no steady state",
        v.contact.mu_drive * std::tan(g.pitch_angle), v.contact.mu_drive, g.pitch_angle * kDegreesPerRadian));
  if (!(g.area_blade > 0 && g.area_ballast > 0 && g.area_wall > 0 && g.elements > 0))
    throw DesignError("drive.sinkage", "leaves the drive no substrate element: check it against the drive size");
  return g;
}

void require_valid(const Vehicle& v) { (void)valid_geometry(v); }

std::vector<std::string> extreme_inputs(const Vehicle& v, const Substrate& sub) {
  auto extreme = [](double x) { return std::abs(x) > 1e100 || (x != 0 && std::abs(x) < 1e-100); };
  std::vector<std::string> keys;
  for (const auto& f : vehicle_fields())
    if (extreme(get_value(v, std::string(f.spec.key)))) keys.emplace_back(f.spec.key);
  const std::pair<const char*, double> soil[] = {
      {"substrate.cohesion", sub.cohesion}, {"substrate.friction_angle", sub.friction_angle}, {"substrate.density", sub.density}};
  for (const auto& [key, value] : soil)
    if (extreme(value)) keys.emplace_back(key);
  return keys;
}

void throw_non_finite(const std::string& what, const Vehicle& v, const Substrate& sub) {
  const auto keys = extreme_inputs(v, sub);
  if (keys.empty())
    throw DesignError("", fmt::format("{} is not finite on substrate {}: the inputs overflow the model", what, sub.name));
  throw DesignError(keys.front(), fmt::format("{} is not finite on substrate {}: the product of the inputs overflows or "
                                              "underflows (extreme values: {})",
                                              what, sub.name, fmt::join(keys, ", ")));
}

CheckResult check_design(const Geometry& g, const Vehicle& v, const Substrate& sub) {
  CheckResult out;
  out.geometry = g;
  out.drive_mass = drive_mass(g, v.drive.length, v.drive);
  out.steady = steady_state(rover_mass(v.rover.payload, out.drive_mass), g.pitch_angle, g.effective_radius,
                            g.pitch_length, v.contact.mu_drive);
  out.element = element_stresses(g, out.steady.drive_load, out.steady.normal_force, v.contact, sub.density);
  out.principal = principal_values(out.element.tensor);
  out.tau_max = out.principal.tau_max();
  out.sigma_at_max_shear = out.principal.sigma_at_max_shear();
  out.strength = shear_strength(out.sigma_at_max_shear, sub, v.options.failure_criterion);
  out.utilization = utilization(out.principal, sub, v.options.failure_criterion);
  // Decided on the margin tau_max - strength, as the payload search does, so that U rounding to 1.0 at m*
  // cannot disagree with it. A non-finite margin is no verdict at all.
  const double margin = failure_margin(out.principal, sub, v.options.failure_criterion);
  if (!std::isfinite(margin) || !std::isfinite(out.steady.motor_torque) || !std::isfinite(out.steady.drive_load))
    throw_non_finite("the failure margin", v, sub);
  out.fails = margin >= 0;
  return out;
}

CheckResult check_design(const Vehicle& v, const Substrate& sub) { return check_design(valid_geometry(v), v, sub); }

}  // namespace screwprop
