"""Triangle meshes of the DEM rig's rigid bodies, written as ASCII STL for LIGGGHTS.

The drive is a closed ballast cylinder along +x with a right-handed helical blade of thickness t wound from
the ballast surface (radius R_b = D/2) to the tip radius r = R_b + h (docs/model.md §2's geometry; the rig's
page is docs/dem.md). Every part is a closed, outward-oriented surface, so its enclosed volume follows from
the divergence theorem and the tests compare it, the blade's face area and the pitch with closed forms.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class DriveGeometry:
    """A helical drive in SI units: the axis runs along +x from x = 0 to x = length, centred on y = z = 0."""
    ballast_diameter: float
    blade_height: float
    pitch: float
    length: float
    blade_thickness: float

    @property
    def ballast_radius(self) -> float:
        return 0.5 * self.ballast_diameter

    @property
    def tip_radius(self) -> float:
        return self.ballast_radius + self.blade_height

    @property
    def turns(self) -> float:
        """Turns of blade on the drive: the blade's mid-surface spans the length less one blade thickness."""
        return (self.length - self.blade_thickness) / self.pitch


def _closed_cylinder(radius: float, x0: float, x1: float, segments: int) -> np.ndarray:
    """Triangles (k, 3, 3) of a closed polygonal cylinder along x, normals outward."""
    theta = np.linspace(0.0, 2.0 * math.pi, segments + 1)[:-1]
    ring = np.stack([np.cos(theta), np.sin(theta)], axis=1) * radius
    tris = []
    for k in range(segments):
        a, b = ring[k], ring[(k + 1) % segments]
        p00, p01 = (x0, *a), (x0, *b)
        p10, p11 = (x1, *a), (x1, *b)
        tris += [(p00, p01, p11), (p00, p11, p10)]         # mantle
        tris += [((x0, 0.0, 0.0), p01, p00)]              # cap at x0, normal -x
        tris += [((x1, 0.0, 0.0), p10, p11)]              # cap at x1, normal +x
    return np.asarray(tris, dtype=float)


def _helical_blade(g: DriveGeometry, segments_per_turn: int, radial: int) -> np.ndarray:
    """Triangles of the closed blade solid: two helicoid faces offset by ±t/2 along x, the tip and root
    strips and the two end faces. theta runs from 0 to 2π·turns; a point of the mid-surface at angle theta
    lies at x = t/2 + P·theta/(2π): right-handed, so a rotation about +x screws the drive towards +x."""
    n_theta = max(2, int(math.ceil(g.turns * segments_per_turn)))
    theta = np.linspace(0.0, 2.0 * math.pi * g.turns, n_theta + 1)
    rho = np.linspace(g.ballast_radius, g.tip_radius, radial + 1)
    half = 0.5 * g.blade_thickness

    def point(i: int, j: int, side: float) -> tuple:
        th, rr = theta[i], rho[j]
        return (half + g.pitch * th / (2.0 * math.pi) + side * half, rr * math.cos(th), rr * math.sin(th))

    tris = []
    for i in range(n_theta):
        for j in range(radial):
            for side in (-1.0, 1.0):
                a, b = point(i, j, side), point(i + 1, j, side)
                c, d = point(i + 1, j + 1, side), point(i, j + 1, side)
                if side > 0:   # the +x face; orientation chosen so the solid's normals point outward
                    tris += [(a, c, b), (a, d, c)]
                else:
                    tris += [(a, b, c), (a, c, d)]
        for j, outward in ((radial, 1.0), (0, -1.0)):   # tip strip (outward) and root strip (inward)
            a, b = point(i, j, -1.0), point(i + 1, j, -1.0)
            c, d = point(i + 1, j, 1.0), point(i, j, 1.0)
            tris += [(a, b, c), (a, c, d)] if outward > 0 else [(a, c, b), (a, d, c)]
    for i, sign in ((0, -1.0), (n_theta, 1.0)):          # end faces of the ribbon
        for j in range(radial):
            a, b = point(i, j, -1.0), point(i, j + 1, -1.0)
            c, d = point(i, j + 1, 1.0), point(i, j, 1.0)
            tris += [(a, c, b), (a, d, c)] if sign > 0 else [(a, b, c), (a, c, d)]
    return np.asarray(tris, dtype=float)


def drive_triangles(g: DriveGeometry, segments_per_turn: int = 48, radial: int = 2) -> dict[str, np.ndarray]:
    """The drive's parts: 'ballast' (closed cylinder) and 'blade' (closed helical solid)."""
    if min(g.ballast_diameter, g.blade_height, g.pitch, g.length, g.blade_thickness) <= 0.0:
        raise ValueError("drive dimensions must be positive")
    if g.blade_thickness >= g.pitch:
        raise ValueError("blade thickness must be below the pitch")
    return {"ballast": _closed_cylinder(g.ballast_radius, 0.0, g.length, segments_per_turn),
            "blade": _helical_blade(g, segments_per_turn, radial)}


def grouser_plate_triangles(width: float, length: float) -> np.ndarray:
    """A flat rectangular plate in the plane z = 0, x in [-width/2, width/2], y in [0, length], two triangles
    (LIGGGHTS contacts both sides of a surface mesh, so one face is enough)."""
    w = 0.5 * width
    a, b, c, d = (-w, 0.0, 0.0), (w, 0.0, 0.0), (w, length, 0.0), (-w, length, 0.0)
    return np.asarray([(a, b, c), (a, c, d)], dtype=float)


def enclosed_volume(tris: np.ndarray) -> float:
    """Volume enclosed by a closed, outward-oriented triangle surface (divergence theorem)."""
    return float(np.einsum("ij,ij->i", tris[:, 0], np.cross(tris[:, 1], tris[:, 2])).sum() / 6.0)


def surface_area(tris: np.ndarray) -> float:
    return float(0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1).sum())


def write_stl(path, tris: np.ndarray, name: str = "screwprop") -> None:
    """ASCII STL, the format LIGGGHTS' fix mesh/surface reads."""
    normals = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    norm = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.divide(normals, norm, out=np.zeros_like(normals), where=norm > 0)
    lines = [f"solid {name}"]
    for n, t in zip(normals, tris):
        lines.append(f" facet normal {n[0]:.9e} {n[1]:.9e} {n[2]:.9e}")
        lines.append("  outer loop")
        lines += [f"   vertex {v[0]:.9e} {v[1]:.9e} {v[2]:.9e}" for v in t]
        lines.append("  endloop")
        lines.append(" endfacet")
    lines.append(f"endsolid {name}")
    with open(path, "w", encoding="ascii") as f:
        f.write("\n".join(lines) + "\n")


# Closed forms the tests compare the meshes with.
def polygon_cylinder_volume(radius: float, length: float, segments: int) -> float:
    return 0.5 * segments * radius ** 2 * math.sin(2.0 * math.pi / segments) * length


def helicoid_face_area(g: DriveGeometry) -> float:
    """Area of one face of the blade: ∫∫ sqrt(ρ² + c²) dρ dθ over [R_b, r] × [0, 2π turns], c = P/(2π)."""
    c = g.pitch / (2.0 * math.pi)

    def primitive(rho: float) -> float:
        return 0.5 * (rho * math.hypot(rho, c) + c * c * math.asinh(rho / c))

    return 2.0 * math.pi * g.turns * (primitive(g.tip_radius) - primitive(g.ballast_radius))


def blade_volume(g: DriveGeometry) -> float:
    """The blade solid: an annulus swept through 2π·turns with axial thickness t."""
    return math.pi * (g.tip_radius ** 2 - g.ballast_radius ** 2) * g.blade_thickness * g.turns
