"""Quantities with units in the DEM campaign file ("3 mm", "5 MPa", "4 rev/s"), read into SI floats.

A value without a unit where one is needed, a unit of the wrong dimension, or an unknown unit is an error that
names the key, as the C++ problem-file reader does (docs/config.md)."""
from __future__ import annotations

import math
import re

# unit -> (dimension, factor to SI)
_UNITS = {
    "m": ("length", 1.0), "cm": ("length", 1e-2), "mm": ("length", 1e-3),
    "Pa": ("pressure", 1.0), "kPa": ("pressure", 1e3), "MPa": ("pressure", 1e6), "GPa": ("pressure", 1e9),
    "N": ("force", 1.0), "kN": ("force", 1e3),
    "kg/m^3": ("density", 1.0), "g/cm^3": ("density", 1e3),
    "s": ("time", 1.0), "ms": ("time", 1e-3),
    "m/s": ("speed", 1.0), "mm/s": ("speed", 1e-3),
    "rev/s": ("rate", 2.0 * math.pi), "rad/s": ("rate", 1.0), "rpm": ("rate", 2.0 * math.pi / 60.0),
    "J/m^3": ("energy density", 1.0), "kJ/m^3": ("energy density", 1e3),
    "m/s/N": ("speed per force", 1.0), "mm/s/N": ("speed per force", 1e-3),
    "deg": ("angle", math.pi / 180.0), "rad": ("angle", 1.0),
}
_PATTERN = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(\S*)\s*$")


class QuantityError(ValueError):
    pass


def parse(value, dimension: str) -> float:
    """`value` ("3 mm") as an SI float of `dimension`; a bare number only for dimension 'number'."""
    if isinstance(value, bool):
        raise QuantityError(f"expected a {dimension}, got {value!r}")
    if isinstance(value, (int, float)):
        if dimension == "number":
            return float(value)
        raise QuantityError(f"needs a unit ({_example(dimension)}), got the bare number {value!r}")
    match = _PATTERN.match(str(value))
    if not match:
        raise QuantityError(f"expected a {dimension} such as {_example(dimension)}, got {value!r}")
    number, unit = float(match.group(1)), match.group(2)
    if dimension == "number":
        if unit:
            raise QuantityError(f"expected a plain number, got {value!r}")
        return number
    if unit not in _UNITS:
        raise QuantityError(f"unknown unit {unit!r} in {value!r} (a {dimension}: {_example(dimension)})")
    dim, factor = _UNITS[unit]
    if dim != dimension:
        raise QuantityError(f"{value!r} is a {dim}, expected a {dimension} ({_example(dimension)})")
    if not math.isfinite(number):
        raise QuantityError(f"{value!r} is not finite")
    return number * factor


def _example(dimension: str) -> str:
    units = [u for u, (d, _) in _UNITS.items() if d == dimension]
    return ", ".join(f"'1 {u}'" for u in units[:3]) if units else "a plain number"
