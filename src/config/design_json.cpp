#include "screwprop/config/design_json.hpp"

#include "screwprop/model/geometry.hpp"
#include "screwprop/model/units.hpp"

namespace screwprop {

nlohmann::json design_to_json(const Drive& d, double drive_mass) {
  return {{"ballast_diameter_m", d.ballast_diameter},
          {"blade_height_m", d.blade_height},
          {"pitch_angle_deg", d.pitch_angle * kDegreesPerRadian},
          {"pitch_length_m", d.pitch_length},
          {"length_m", d.length},
          {"sinkage_m", d.sinkage},
          {"drive_mass_kg", drive_mass},
          {"envelope_m", outer_diameter(d.ballast_diameter, d.blade_height)}};
}

void design_from_json(const nlohmann::json& j, Drive& d) {
  d.ballast_diameter = j.at("ballast_diameter_m").get<double>();
  d.blade_height = j.at("blade_height_m").get<double>();
  d.pitch_angle = j.at("pitch_angle_deg").get<double>() * kRadiansPerDegree;
  d.pitch_length = j.at("pitch_length_m").get<double>();
  d.length = j.at("length_m").get<double>();
  d.sinkage = j.at("sinkage_m").get<double>();
}

}  // namespace screwprop
