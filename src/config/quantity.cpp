#include "screwprop/config/quantity.hpp"

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include "screwprop/model/units.hpp"

namespace screwprop {
namespace {

struct Unit {
  std::string_view symbol;
  double factor;  // to SI (radian for angles)
  Dimension dim;
};

constexpr std::array<Unit, 31> kUnits{{
    {"m", 1, dim::length},         {"mm", 1e-3, dim::length},     {"cm", 1e-2, dim::length},
    {"km", 1e3, dim::length},      {"um", 1e-6, dim::length},     {"kg", 1, dim::mass},
    {"g", 1e-3, dim::mass},        {"t", 1e3, dim::mass},         {"s", 1, dim::time},
    {"ms", 1e-3, dim::time},       {"min", 60, dim::time},        {"h", 3600, dim::time},
    {"N", 1, dim::force},          {"kN", 1e3, dim::force},       {"Pa", 1, dim::pressure},
    {"kPa", 1e3, dim::pressure},   {"MPa", 1e6, dim::pressure},   {"GPa", 1e9, dim::pressure},
    {"J", 1, {2, 1, -2, 0}},       {"kJ", 1e3, {2, 1, -2, 0}},    {"W", 1, dim::power},
    {"kW", 1e3, dim::power},       {"rad", 1, dim::angle},        {"deg", kRadiansPerDegree, dim::angle},
    {"rpm", 2 * std::numbers::pi / 60, dim::angular_speed},       {"mN", 1e-3, dim::force},
    {"Nm", 1, dim::torque},        {"mNm", 1e-3, dim::torque},    {"mrad", 1e-3, dim::angle},
    {"Wh", 3600, {2, 1, -2, 0}},   {"percent", 0.01, dim::none},
}};

Dimension scaled(Dimension d, int k) { return {d.length * k, d.mass * k, d.time * k, d.angle * k}; }
Dimension add(Dimension a, Dimension b) {
  return {a.length + b.length, a.mass + b.mass, a.time + b.time, a.angle + b.angle};
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// Powers of a unit beyond this are typing errors (and would overflow the dimension's integers).
constexpr int kMaxExponent = 12;

// One factor such as "m^3", "kg", "s^-2", or the "1" of "1/s".
void apply_factor(std::string_view token, int sign, double& factor, Dimension& d) {
  int power = 1;
  if (auto caret = token.find('^'); caret != std::string_view::npos) {
    const auto exponent = token.substr(caret + 1);
    auto [ptr, ec] = std::from_chars(exponent.data(), exponent.data() + exponent.size(), power);
    if (ec != std::errc() || ptr != exponent.data() + exponent.size())
      throw std::invalid_argument(fmt::format("bad exponent in unit factor '{}'", token));
    if (power < -kMaxExponent || power > kMaxExponent)
      throw std::invalid_argument(fmt::format("exponent in unit factor '{}' is not within +-{}", token, kMaxExponent));
    token = token.substr(0, caret);
  }
  if (token == "1" && sign > 0 && power == 1) return;  // the numerator of "1/s"
  for (const auto& u : kUnits) {
    if (u.symbol == token) {
      factor *= std::pow(u.factor, sign * power);
      d = add(d, scaled(u.dim, sign * power));
      for (int e : {d.length, d.mass, d.time, d.angle})
        if (e < -kMaxExponent || e > kMaxExponent)
          throw std::invalid_argument(fmt::format("the unit's powers exceed +-{}", kMaxExponent));
      return;
    }
  }
  throw std::invalid_argument(fmt::format("unknown unit '{}'", token));
}

// "kg m^2", "kg.m^2", "kg*m^2", "kg/m^3", "N m", "1/s": factors joined by space, '*' or '.', one optional '/'.
void parse_unit(std::string_view unit, double& factor, Dimension& d) {
  int sign = 1;
  std::size_t i = 0;
  while (i < unit.size()) {
    const char c = unit[i];
    if (c == ' ' || c == '*' || c == '.') {
      ++i;
      continue;
    }
    if (c == '/') {
      if (sign < 0) throw std::invalid_argument("a unit may have one '/' at most");
      sign = -1;
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < unit.size() && unit[j] != ' ' && unit[j] != '*' && unit[j] != '.' && unit[j] != '/') ++j;
    apply_factor(unit.substr(i, j - i), sign, factor, d);
    i = j;
  }
}

}  // namespace

std::string si_unit_name(const Dimension& d) {
  if (d == dim::none) return "dimensionless";
  if (d == dim::angle) return "angle (deg or rad)";
  if (d == dim::pressure) return "Pa";
  if (d == dim::force) return "N";
  if (d == dim::torque) return "N m";
  if (d == dim::power) return "W";
  if (d == dim::density) return "kg/m^3";
  std::string out;
  auto part = [&](std::string_view sym, int e) {
    if (e == 0) return;
    if (!out.empty()) out += " ";
    out += sym;
    if (e != 1) out += fmt::format("^{}", e);
  };
  part("kg", d.mass);
  part("m", d.length);
  part("s", d.time);
  part("rad", d.angle);
  return out;
}

double parse_quantity(std::string_view text, const Dimension& expected) {
  text = trim(text);
  double value = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc()) throw std::invalid_argument(fmt::format("'{}' is not a number with an optional unit", text));
  if (!std::isfinite(value)) throw std::invalid_argument(fmt::format("'{}' is not a finite number", text));
  const std::string_view unit = trim(std::string_view(ptr, text.data() + text.size() - ptr));
  if (unit.empty()) {
    if (expected.angle != 0)
      throw std::invalid_argument(fmt::format(
          "an angle needs its unit ('{} deg' or '{} rad'): a bare number could be either", text, text));
    return value;
  }
  double factor = 1;
  Dimension d;
  parse_unit(unit, factor, d);
  if (!(d == expected))
    throw std::invalid_argument(fmt::format("unit '{}' is {}, expected {}", unit, si_unit_name(d), si_unit_name(expected)));
  const double si = value * factor;  // finite before the unit does not mean finite after it (1e308 GPa)
  if (!std::isfinite(si)) throw std::invalid_argument(fmt::format("'{}' is not a finite number in SI units", text));
  return si;
}

bool is_factor_text(std::string_view text) { return !text.empty() && (text.back() == 'x' || text.back() == 'X'); }

std::optional<double> parse_factor(std::string_view text) {
  if (!is_factor_text(text)) return std::nullopt;
  const std::string number(text.substr(0, text.size() - 1));
  try {
    std::size_t used = 0;
    const double f = std::stod(number, &used);
    if (used != number.size() || !std::isfinite(f)) return std::nullopt;
    return f;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

int parse_axis_count(const std::string& text) {
  try {
    std::size_t used = 0;
    const int n = std::stoi(text, &used);
    return used == text.size() ? n : 0;
  } catch (const std::exception&) {
    return 0;
  }
}

}  // namespace screwprop
