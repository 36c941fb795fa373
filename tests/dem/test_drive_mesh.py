"""The DEM rig's drive mesh against closed forms: the ballast's and blade's enclosed volumes (polygon
cylinder; annulus x thickness x turns), one blade face's area (the helicoid integral), the pitch measured
on the mesh, and a closed, consistently oriented surface (every edge shared by two triangles in opposite
directions)."""
import math
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts" / "dem"))
import drive_mesh as dm  # noqa: E402

G1 = dm.DriveGeometry(ballast_diameter=0.024, blade_height=0.012, pitch=0.036, length=0.054, blade_thickness=0.003)
G2 = dm.DriveGeometry(ballast_diameter=0.048, blade_height=0.009, pitch=0.0366, length=0.319, blade_thickness=0.002)


@pytest.mark.parametrize("g", [G1, G2])
def test_ballast_volume_is_the_polygon_cylinders(g):
    tris = dm.drive_triangles(g, segments_per_turn=64)["ballast"]
    assert dm.enclosed_volume(tris) == pytest.approx(dm.polygon_cylinder_volume(g.ballast_radius, g.length, 64),
                                                     rel=1e-12)


@pytest.mark.parametrize("g", [G1, G2])
def test_blade_volume_and_face_area_converge_to_the_closed_forms(g):
    errors_v, errors_a = [], []
    for n, radial in ((48, 2), (192, 8), (768, 32)):
        tris = dm.drive_triangles(g, segments_per_turn=n, radial=radial)["blade"]
        errors_v.append(abs(dm.enclosed_volume(tris) / dm.blade_volume(g) - 1))
        errors_a.append(abs(_face_area(tris, g) / dm.helicoid_face_area(g) - 1))
    assert errors_v[-1] < 1e-4 and errors_a[-1] < 1e-4
    assert errors_v[0] > errors_v[1] > errors_v[2]          # second-order convergence, not a coincidence
    assert errors_v[0] / errors_v[1] > 8


def _face_area(tris, g):
    """Area of the blade's -x face: the triangles whose normal has a negative x part and points mostly along
    the axis (tip and root strips point radially)."""
    n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    unit = n / np.linalg.norm(n, axis=1, keepdims=True)
    face = tris[(unit[:, 0] < -0.05)]
    centre = face.mean(axis=1)
    rho = np.hypot(centre[:, 1], centre[:, 2])
    face = face[(rho > g.ballast_radius) & (rho < g.tip_radius)]
    return dm.surface_area(face)


def test_the_blade_advances_one_pitch_per_turn_right_handed():
    tris = dm.drive_triangles(G1, segments_per_turn=48, radial=1)["blade"]
    pts = tris.reshape(-1, 3)
    tip = pts[np.isclose(np.hypot(pts[:, 1], pts[:, 2]), G1.tip_radius, rtol=1e-9)]
    theta = np.unwrap(np.arctan2(tip[:, 2], tip[:, 1]))
    # on the tip edge of the -x face, x grows by P per 2 pi of positive rotation about +x
    lo = tip[:, 0] < tip[:, 0].min() + 1e-9 + 0.0
    angle = np.arctan2(tip[:, 2], tip[:, 1])
    order = np.argsort(tip[:, 0])
    x, a = tip[order, 0], angle[order]
    # pick the -x face's tip points: x - P*theta/2pi is constant (= x offset) for them
    offsets = (x - G1.pitch * np.mod(a, 2 * math.pi) / (2 * math.pi))
    counts = Counter(np.round(np.mod(offsets, G1.pitch), 9))
    assert max(counts.values()) >= 0.4 * len(x)              # a right-handed helix of pitch P
    assert lo.any()


@pytest.mark.parametrize("part", ["ballast", "blade"])
def test_each_part_is_closed_and_consistently_oriented(part):
    tris = dm.drive_triangles(G1, segments_per_turn=24, radial=2)[part]
    key = lambda p: tuple(np.round(p, 12))
    edges = Counter()
    for t in tris:
        for a, b in ((0, 1), (1, 2), (2, 0)):
            edges[(key(t[a]), key(t[b]))] += 1
    for (a, b), k in edges.items():
        assert k == 1, "an edge used twice in one direction: a flipped triangle"
        assert edges.get((b, a), 0) == 1, "an edge without its opposite: the surface is open"
    assert dm.enclosed_volume(tris) > 0                      # outward normals


def test_stl_round_trip(tmp_path):
    tris = dm.drive_triangles(G1, segments_per_turn=12, radial=1)["ballast"]
    path = tmp_path / "d.stl"
    dm.write_stl(path, tris)
    text = path.read_text().split()
    verts = np.array([float(w) for i, w in enumerate(text) if text[i - 1] == "vertex" or
                      (i >= 2 and text[i - 2] == "vertex") or (i >= 3 and text[i - 3] == "vertex")])
    assert verts.size == tris.size
    assert np.allclose(verts.reshape(tris.shape), tris, rtol=1e-8, atol=1e-12)
    assert text[0] == "solid" and text[-2] == "endsolid"


def test_bad_dimensions_are_refused():
    with pytest.raises(ValueError, match="positive"):
        dm.drive_triangles(dm.DriveGeometry(0.02, 0.0, 0.03, 0.05, 0.002))
    with pytest.raises(ValueError, match="below the pitch"):
        dm.drive_triangles(dm.DriveGeometry(0.02, 0.01, 0.003, 0.05, 0.004))
