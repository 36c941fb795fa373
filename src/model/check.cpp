#include "screwprop/model/check.hpp"

#include <fmt/format.h>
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
  // cannot disagree with it.
  out.fails = failure_margin(out.principal, sub, v.options.failure_criterion) >= 0;
  return out;
}

CheckResult check_design(const Vehicle& v, const Substrate& sub) { return check_design(valid_geometry(v), v, sub); }

}  // namespace screwprop
