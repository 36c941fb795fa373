"""A settled bed read back from its LIGGGHTS dump: the mean surface height, the bulk density and the porosity.

The surface is the mean, over square bins two mean diameters wide, of the highest grain top in each bin;
density and porosity count the grains below that surface over the bed's plan area. Bins within one diameter
of a wall are left out (grains pack looser there)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BedState:
    grains: int
    surface: float          # m, above the floor
    bulk_density: float     # kg/m^3
    porosity: float
    surface_sd: float       # m, the spread of the bins' tops


def read_dump(path) -> dict[str, np.ndarray]:
    """The columns of a LIGGGHTS `write_dump ... custom` file by name."""
    with open(path) as f:
        lines = f.read().splitlines()
    at = next(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
    names = lines[at].split()[2:]
    data = np.loadtxt(lines[at + 1:], ndmin=2) if len(lines) > at + 1 else np.zeros((0, len(names)))
    return {n: data[:, k] for k, n in enumerate(names)}


def bed_state(dump: dict[str, np.ndarray], box: tuple, periodic: str, d_mean: float) -> BedState:
    (x0, x1), (y0, y1), (z0, _) = box
    x, y, z, r, mass = dump["x"], dump["y"], dump["z"], dump["radius"], dump["mass"]
    bin_size = 2.0 * d_mean

    def edges(lo, hi, axis):
        margin = 0.0 if axis in periodic else d_mean
        n = max(1, int((hi - lo - 2 * margin) // bin_size))
        return np.linspace(lo + margin, hi - margin, n + 1)

    ex, ey = edges(x0, x1, "x"), edges(y0, y1, "y")
    ix, iy = np.digitize(x, ex) - 1, np.digitize(y, ey) - 1
    inside = (ix >= 0) & (ix < len(ex) - 1) & (iy >= 0) & (iy < len(ey) - 1)
    tops = np.full((len(ex) - 1, len(ey) - 1), np.nan)
    np.fmax.at(tops, (ix[inside], iy[inside]), (z + r)[inside])
    surface = float(np.nanmean(tops)) - z0
    area = (x1 - x0) * (y1 - y0)
    below = z <= z0 + surface
    solid = float(np.sum(4.0 / 3.0 * math.pi * r[below] ** 3))
    volume = area * surface
    return BedState(grains=int(len(x)), surface=surface, bulk_density=float(mass[below].sum() / volume),
                    porosity=1.0 - solid / volume, surface_sd=float(np.nanstd(tops)))
