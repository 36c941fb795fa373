"""scripts/plot_optimum.py on one problem into a temporary folder, and the plane it draws against the optimiser:
no design of the plane carries more than the optimum (the plane passes through it, the other variables at the
optimum), and the active rows meet at the optimum."""
import json
import math
import sys

import numpy as np
import pytest

import screwprop
from conftest import DESIGN, SOURCE

sys.path.insert(0, str(SOURCE / "scripts"))
import plot_optimum  # noqa: E402


@pytest.fixture(scope="module")
def snow_optimum(tmp_path_factory):
    p = screwprop.load(DESIGN)
    o = screwprop.optimize(p, substrates=["snow"])
    path = tmp_path_factory.mktemp("optimize") / "optimize.json"
    path.write_text(json.dumps(o))
    return p, o, path


def test_plot_optimum_writes_its_figure(snow_optimum, tmp_path):
    _, _, result = snow_optimum
    out = tmp_path / "snow.png"
    plot_optimum.main([str(result), DESIGN, "--out", str(out)])
    assert out.stat().st_size > 10_000
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # Without --out: RESULT.png beside RESULT.json.
    plot_optimum.main([str(result), DESIGN])
    assert result.with_suffix(".png").stat().st_size > 10_000


def test_the_plane_agrees_with_the_optimiser(snow_optimum):
    p, o, _ = snow_optimum
    r = o["results"][0]
    assert r["status"] == "converged"
    d = r["design"]
    design = {"drive.ballast_diameter": d["ballast_diameter_m"], "drive.blade_height": d["blade_height_m"],
              "drive.pitch_angle": math.radians(d["pitch_angle_deg"])}
    m_star = r["max_payload_kg"]
    xs, ys = np.linspace(0.04, 0.25, 31), np.linspace(0.005, 0.04, 31)
    g = screwprop.constraint_grid(p, {"drive.ballast_diameter": xs, "drive.blade_height": ys}, design=design,
                                  payload=m_star, substrates=["snow"])
    best = g["max_payload_kg"]
    assert np.nanmax(best) <= m_star * (1 + 1e-6)  # the optimum is the best design of its plane
    assert np.nanmax(best) >= 0.9 * m_star          # and the grid comes near it
    # The rows at m* and the payload limits tell the same story: where a row fails at m* the design carries at
    # most m*, where every row holds it carries at least m*.
    violated = (g["residual"] > 0).any(axis=0)
    finite = np.isfinite(best)
    assert (best[violated & finite] <= m_star * (1 + 1e-9)).all()
    assert (best[~violated & finite] >= m_star * (1 - 1e-6)).all()
    # Each row active at the optimum changes sign on the plane (its boundary at m* is drawn).
    active = {a["name"] for a in r["active_constraints"]}
    for k, name in enumerate(g["names"]):
        if name in active:
            res = g["residual"][k]
            assert np.nanmin(res) < 0 < np.nanmax(res), name


def test_an_infeasible_panel_has_no_colour_bar(tmp_path):
    # Flotation for 100 times the rover's mass: no payload anywhere, so no colour bar (and no m* lines).
    p = screwprop.load(DESIGN, ["optimize.flotation_reserve=100"])
    o = screwprop.optimize(p, substrates=["snow"])
    r = o["results"][0]
    assert r["status"] == "infeasible" and r["max_payload_kg"] is None
    spec = plot_optimum.bounds_of(o, DESIGN)
    fig, ax = plot_optimum.plt.subplots()
    assert not plot_optimum.panel(ax, fig, p, spec, r, o["safety_factor"], 1)
    assert len(fig.axes) == 1  # no colour bar axes
    # The feasible problem's panel has one.
    q = screwprop.load(DESIGN)
    o = screwprop.optimize(q, substrates=["snow"])
    fig, ax = plot_optimum.plt.subplots()
    assert plot_optimum.panel(ax, fig, q, spec, o["results"][0], o["safety_factor"], 1)
    assert len(fig.axes) == 2
    # The whole figure of the infeasible run is written too.
    path = tmp_path / "infeasible.json"
    path.write_text(json.dumps(screwprop.optimize(p, substrates=["snow"])))
    plot_optimum.main([str(path), DESIGN, "--out", str(tmp_path / "infeasible.png")])
    assert (tmp_path / "infeasible.png").stat().st_size > 10_000


def test_an_optimum_at_the_corner_of_the_bounds_is_drawn_inside_the_axes():
    # paper_maarco's optima sit at the upper bounds of D and h (issue 14: the star was clipped into the corner):
    # the axes reach past the bounds, so the star lies strictly inside them, with room for its marker.
    problem = str(SOURCE / "problems" / "paper_maarco.yaml")
    p = screwprop.load(problem)
    o = screwprop.optimize(p, substrates=["dry_sand"])
    r = o["results"][0]
    spec = plot_optimum.bounds_of(o, problem)
    fig, ax = plot_optimum.plt.subplots()
    plot_optimum.panel(ax, fig, p, spec, r, o["safety_factor"], 1)
    d = r["design"]
    x, y = d["ballast_diameter_m"] * 1e3, d["blade_height_m"] * 1e3
    assert any(n.endswith("(upper bound)") for n in (a["name"] for a in r["active_constraints"]))  # at a corner
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert x0 + 0.02 * (x1 - x0) < x < x1 - 0.02 * (x1 - x0), (x, x0, x1)
    assert y0 + 0.02 * (y1 - y0) < y < y1 - 0.02 * (y1 - y0), (y, y0, y1)
    plot_optimum.plt.close(fig)


def test_the_plot_takes_the_bounds_the_optimiser_took(tmp_path):
    # Bounds in centimetres: the result JSON gives them in SI, so the plot needs no YAML parsing of its own
    # (it once parsed only "mm" and " m").
    import shutil
    shutil.copytree(SOURCE / "problems" / "substrates", tmp_path / "substrates")
    text = (SOURCE / "problems" / "maarco_design.yaml").read_text()
    assert "drive.ballast_diameter: [40 mm, 250 mm]" in text
    problem = tmp_path / "design_cm.yaml"
    problem.write_text(text.replace("drive.ballast_diameter: [40 mm, 250 mm]", "drive.ballast_diameter: [4 cm, 25 cm]"))
    o = screwprop.optimize(screwprop.load(str(problem)), substrates=["snow"])
    bounds = {v["key"]: (v["lower"], v["upper"]) for v in o["variables"]}
    assert bounds["drive.ballast_diameter"] == pytest.approx((0.04, 0.25), rel=1e-12)
    assert bounds["drive.blade_height"] == pytest.approx((0.005, 0.04), rel=1e-12)
    assert bounds["drive.pitch_angle"] == pytest.approx((math.radians(6), math.radians(20)), rel=1e-12)
    result = tmp_path / "optimize.json"
    result.write_text(json.dumps(o))
    out = tmp_path / "snow.png"
    plot_optimum.main([str(result), str(problem), "--out", str(out)])
    assert out.stat().st_size > 10_000


def test_a_result_of_an_older_screwprop_still_plots(snow_optimum, tmp_path):
    # Without `variables` (the bounds then come from the problem file) and without the active set's `kind`
    # (the equalities then go by their names): as optimize.json files written before either existed.
    _, o, _ = snow_optimum
    old = json.loads(json.dumps(o))
    del old["variables"]
    for r in old["results"]:
        for a in r["active_constraints"]:
            del a["kind"]
    assert plot_optimum.bounds_of(old, DESIGN)["drive.ballast_diameter"] == pytest.approx((0.04, 0.25))
    assert plot_optimum.active_names(old["results"][0]) == plot_optimum.active_names(o["results"][0])
    path = tmp_path / "old.json"
    path.write_text(json.dumps(old))
    plot_optimum.main([str(path), DESIGN, "--out", str(tmp_path / "old.png")])
    assert (tmp_path / "old.png").stat().st_size > 10_000
