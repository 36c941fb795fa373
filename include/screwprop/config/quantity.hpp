#pragma once
// Physical quantities in config files: a bare number in SI base units, or "value unit" ("48 mm", "10 deg").
#include <string>
#include <string_view>

#include "screwprop/model/dimension.hpp"

namespace screwprop {


/// "m", "kg m^2", "Pa", ... the SI spelling of a dimension, for messages.
std::string si_unit_name(const Dimension& d);

/// Parses `text` as a quantity of dimension `expected` and returns its SI value.
/// Throws std::invalid_argument with a message that names the problem (not the key: callers add that).
double parse_quantity(std::string_view text, const Dimension& expected);

}  // namespace screwprop
