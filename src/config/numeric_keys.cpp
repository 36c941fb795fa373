#include "screwprop/config/numeric_keys.hpp"

#include <algorithm>

#include "screwprop/config/optimize_section.hpp"
#include "screwprop/model/keys.hpp"

namespace screwprop {

std::optional<NumericKey> numeric_key(const std::string& key, const std::vector<std::string>* substrate_names) {
  if (const KeySpec* k = find_problem_key(key)) return NumericKey{k->dimension, true};
  if (const auto d = optimize_limit_dimension(key)) return NumericKey{*d, false};
  const auto dot = key.find('.');
  if (dot == std::string::npos) return std::nullopt;
  const std::string section = key.substr(0, dot), leaf = key.substr(dot + 1);
  bool substrate = section == "substrate";
  if (substrate_names) {
    substrate = substrate || std::find(substrate_names->begin(), substrate_names->end(), section) != substrate_names->end();
  } else {
    // Without the problem: any section that is not one of the problem's own (rover, drive, ...).
    const auto& keys = problem_keys();
    substrate = substrate || std::none_of(keys.begin(), keys.end(), [&](const KeySpec& k) {
                  return k.key.compare(0, dot + 1, section + ".") == 0;
                });
    substrate = substrate && section != "optimize";
  }
  if (!substrate) return std::nullopt;
  for (const auto& k : substrate_keys())
    if (k.key == leaf) return NumericKey{k.dimension, true};
  return std::nullopt;
}

}  // namespace screwprop
