#pragma once
// The `design` block of an optimisation result (`optimize --json`, optimize.json, batch case files), written
// by the optimiser's report and read back by replay files (`design.from_optimize`): one pair, so the writer
// and the reader cannot drift apart.
#include <nlohmann/json.hpp>

#include "screwprop/model/parameters.hpp"

namespace screwprop {

/// ballast_diameter_m, blade_height_m, pitch_angle_deg, pitch_length_m, length_m, sinkage_m, and for the
/// reader's information drive_mass_kg [kg] and envelope_m (D + 2h) [m].
nlohmann::json design_to_json(const Drive& d, double drive_mass);

/// The six geometry keys of design_to_json onto `d` (SI inside). Throws nlohmann::json::exception for a
/// missing key or a value that is not a number.
void design_from_json(const nlohmann::json& j, Drive& d);

}  // namespace screwprop
