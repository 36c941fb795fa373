#pragma once
// Physical quantities in config files: a bare number in SI base units, or "value unit" ("48 mm", "10 deg").
#include <optional>
#include <string>
#include <string_view>

#include "screwprop/model/dimension.hpp"

namespace screwprop {


/// "m", "kg m^2", "Pa", ... the SI spelling of a dimension, for messages.
std::string si_unit_name(const Dimension& d);

/// Parses `text` as a quantity of dimension `expected` and returns its SI value.
/// Throws std::invalid_argument with a message that names the problem (not the key: callers add that).
double parse_quantity(std::string_view text, const Dimension& expected);

/// True when `text` ends in x or X: it asks for a factor of a file's value ("0.7x"), which parse_factor reads.
bool is_factor_text(std::string_view text);
/// F of "Fx" (F a finite number and nothing else before the x), nullopt for any other text.
std::optional<double> parse_factor(std::string_view text);
/// N of an axis's LO:HI:N: the whole number `text` is, or 0 when it is not one.
int parse_axis_count(const std::string& text);

}  // namespace screwprop
