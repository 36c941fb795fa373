#include "screwprop/config/quantity.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <stdexcept>

using namespace screwprop;

TEST(Quantity, UnitsConvertToSI) {
  EXPECT_DOUBLE_EQ(parse_quantity("48 mm", dim::length), 0.048);
  EXPECT_DOUBLE_EQ(parse_quantity("0.048", dim::length), 0.048);
  EXPECT_DOUBLE_EQ(parse_quantity("1.04 kPa", dim::pressure), 1040);
  EXPECT_DOUBLE_EQ(parse_quantity("1638.3 kg/m^3", dim::density), 1638.3);
  EXPECT_DOUBLE_EQ(parse_quantity("10 deg", dim::angle), 10 * std::numbers::pi / 180);
  EXPECT_DOUBLE_EQ(parse_quantity("0.2 rad", dim::angle), 0.2);
  EXPECT_DOUBLE_EQ(parse_quantity("0.0012 kg m^2", dim::inertia), 0.0012);
  EXPECT_DOUBLE_EQ(parse_quantity("0.0012 kg.m^2", dim::inertia), 0.0012);
  EXPECT_DOUBLE_EQ(parse_quantity("12 g cm^2", dim::inertia), 12e-3 * 1e-4);
  EXPECT_DOUBLE_EQ(parse_quantity("3 N m", dim::torque), 3);
  EXPECT_DOUBLE_EQ(parse_quantity("60 rpm", dim::angular_speed), 2 * std::numbers::pi);
  EXPECT_DOUBLE_EQ(parse_quantity("1 kN", dim::force), 1000);
}

TEST(Quantity, BareAngleIsAnError) {
  EXPECT_THROW(parse_quantity("10", dim::angle), std::invalid_argument);
}

TEST(Quantity, WrongDimensionIsAnError) {
  EXPECT_THROW(parse_quantity("48 kg", dim::length), std::invalid_argument);
  EXPECT_THROW(parse_quantity("1 kPa", dim::density), std::invalid_argument);
  EXPECT_THROW(parse_quantity("3 furlong", dim::length), std::invalid_argument);
  EXPECT_THROW(parse_quantity("mm", dim::length), std::invalid_argument);
  EXPECT_THROW(parse_quantity("0.3 mm", dim::none), std::invalid_argument);
}

TEST(Quantity, NonFiniteIsAnError) {
  EXPECT_THROW(parse_quantity("nan", dim::length), std::invalid_argument);
  EXPECT_THROW(parse_quantity("inf mm", dim::length), std::invalid_argument);
}

TEST(Quantity, FiniteAfterTheUnitFactor) {
  // 1e308 is finite, 1e308 GPa is not: the check must follow the multiplication.
  EXPECT_THROW(parse_quantity("1e308 GPa", dim::pressure), std::invalid_argument);
  EXPECT_THROW(parse_quantity("1e300 km^2/um", {3, 0, 0, 0}), std::invalid_argument);
}

TEST(Quantity, UnitExponentsAreBounded) {
  // m^2147483647 m overflowed the dimension's int (undefined behaviour; UBSan in the asan preset).
  EXPECT_THROW(parse_quantity("1 m^2147483647 m", dim::length), std::invalid_argument);
  EXPECT_THROW(parse_quantity("1 m^13", {13, 0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(parse_quantity("1 m^12 m^12", {24, 0, 0, 0}), std::invalid_argument);
  EXPECT_DOUBLE_EQ(parse_quantity("2 m^3/m^2", dim::length), 2);
}

TEST(Quantity, PerSecondIsOneOverSecond) {
  // The docs' own spelling of the Baumgarte rate (docs/replay.md).
  EXPECT_DOUBLE_EQ(parse_quantity("20 1/s", {0, 0, -1, 0}), 20);
  EXPECT_DOUBLE_EQ(parse_quantity("3 1/min", {0, 0, -1, 0}), 0.05);
  EXPECT_THROW(parse_quantity("3 m/1", dim::length), std::invalid_argument);
}
