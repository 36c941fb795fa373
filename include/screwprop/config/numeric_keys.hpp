#pragma once
// Which keys take a number, and in which dimension: every key a --set, a trade-off axis or a manifest range
// may give a number to.
#include <optional>
#include <string>
#include <vector>

#include "screwprop/model/dimension.hpp"

namespace screwprop {

/// A numeric key's dimension and whether a factor of the file's value ("0.8x") applies to it.
struct NumericKey {
  Dimension dimension;
  bool factor;  ///< problem and substrate keys; not the optimize limits (they may be absent from the file)
};

/// A numeric problem key ("drive.length"), substrate key ("substrate.cohesion", or "NAME.cohesion" for a
/// substrate NAME; with `substrate_names` given, NAME must be one of them, else any section name that is not
/// a problem section), or numeric optimize limit ("optimize.motor_torque_max"); nullopt for any other key.
std::optional<NumericKey> numeric_key(const std::string& key, const std::vector<std::string>* substrate_names = nullptr);

}  // namespace screwprop
