"""Every call of the module's API, on the paper's problem and the terramechanics problem."""
import math

import numpy as np
import pytest

import screwprop
from conftest import DESIGN, PAPER, SNOW_REPLAY, TIER


def test_load_and_problem_object(paper):
    assert paper.name == "paper_maarco"
    assert paper.substrates == ["dry_sand", "sandy_loam", "clayey_soil", "snow"]
    assert paper.path == PAPER
    assert paper.overrides == []
    assert paper.get("drive.blade_height") == pytest.approx(0.009, rel=1e-15)  # 9 * 1e-3
    assert paper.get("drive.pitch_angle") == pytest.approx(math.radians(10))
    assert paper.options["failure_criterion"] == "paper"
    assert any(s.endswith("dry_sand.yaml") for s in paper.sources)
    assert "paper_maarco" in repr(paper)


def test_with_and_set_return_new_problems(paper):
    q = paper.with_(**{"drive.blade_height": "12 mm"})
    assert q.get("drive.blade_height") == pytest.approx(0.012, rel=1e-15)
    assert paper.get("drive.blade_height") == pytest.approx(0.009, rel=1e-15)  # unchanged
    r = paper.set("drive.blade_height", 0.012)
    assert r.get("drive.blade_height") == 0.012
    assert r.overrides == ["drive.blade_height=0.012"]
    # angles: numbers are SI (rad), strings carry their unit
    a = paper.set("drive.pitch_angle", 0.2)
    assert a.get("drive.pitch_angle") == 0.2
    assert paper.set("drive.pitch_angle", "12 deg").get("drive.pitch_angle") == pytest.approx(math.radians(12))
    # option keys and substrate keys as --set takes them
    m = paper.set("model.failure_criterion", "mohr_coulomb")
    assert m.options["failure_criterion"] == "mohr_coulomb"
    c = paper.set("substrate.cohesion", "2 kPa")
    assert screwprop.check(c, "snow")["substrate"] == "snow"
    # load with overrides as a dict or as --set strings
    assert screwprop.load(PAPER, {"drive.blade_height": 0.012}).get("drive.blade_height") == 0.012
    assert screwprop.load(PAPER, ["drive.blade_height=12mm"]).get("drive.blade_height") == pytest.approx(0.012, rel=1e-15)


def test_check_and_payload(paper):
    c = screwprop.check(paper, "snow")
    assert c["substrate"] == "snow"
    assert 0 < c["utilization"]
    p = screwprop.payload(paper, "snow")
    assert p["status"] == "ok" and p["max_payload_kg"] > 0
    assert [d["substrate"] for d in screwprop.payload(paper)] == paper.substrates
    assert [d["substrate"] for d in screwprop.check(paper, ["snow", "dry_sand"])] == ["snow", "dry_sand"]


def test_payload_grid_and_points(paper):
    d = np.linspace(0.03, 0.1, 5)
    h = np.linspace(0.005, 0.02, 3)
    g = screwprop.payload_grid(paper, "snow", {"drive.ballast_diameter": d, "drive.blade_height": h}, threads=2,
                               fields=["evaluations", "message"])
    assert g["max_payload_kg"].shape == (3, 5)
    assert g["status"].dtype == np.int8
    assert g["evaluations"].shape == (3, 5)
    np.testing.assert_array_equal(g["drive.ballast_diameter"], d)
    pts = screwprop.payload_points(paper, "snow", {"drive.ballast_diameter": np.tile(d, 3),
                                                   "drive.blade_height": np.repeat(h, 5)}, threads=1)
    np.testing.assert_array_equal(pts["max_payload_kg"], g["max_payload_kg"].ravel())
    np.testing.assert_array_equal(pts["status"], g["status"].ravel())
    # each point equals payload() of the problem with those values
    one = screwprop.payload(paper.with_(**{"drive.ballast_diameter": d[2], "drive.blade_height": h[1]}), "snow")
    # (the grid goes through the batch kernel: equal to the scalar search to 1e-12, docs/performance.md)
    assert math.isclose(one["max_payload_kg"], g["max_payload_kg"][1, 2], rel_tol=1e-12, abs_tol=2e-12)
    # substrate keys, and a design outside the domain is an invalid point, not an exception
    s = screwprop.payload_points(paper, "snow", {"substrate.cohesion": [500.0, 1000.0, 2000.0]})
    assert list(s["status"]) == [0, 0, 0]
    assert np.all(np.diff(s["max_payload_kg"]) > 0)
    bad = screwprop.payload_points(paper, "snow", {"drive.blade_height": [0.009, -1.0]}, fields=["message"])
    assert screwprop.STATUS_NAMES[bad["status"][1]] == "invalid"
    assert "drive.blade_height" in bad["message"][1]
    assert math.isnan(bad["max_payload_kg"][1])
    # values outside a key's range are invalid points, as the file readers would refuse them
    out = screwprop.payload_points(paper, "snow", {"substrate.friction_angle": [0.3, 3.0, float("nan")],
                                                   "contact.mu_drive": [0.35, 0.35, 0.35]}, fields=["message"])
    assert [screwprop.STATUS_NAMES[c] for c in out["status"]] == ["ok", "invalid", "invalid"]
    assert "substrate.friction_angle" in out["message"][1]
    neg = screwprop.payload_points(paper, "snow", {"contact.mu_drive": [-0.1]}, fields=["message"])
    assert neg["status"][0] == 3 and "contact.mu_drive" in neg["message"][0]


def test_payload_points_columns_equal_points(paper):
    """Without the tier and with no field but 'message', the arrays come straight from the batch's column
    answers; asking for a payload field too goes through a PayloadPoint per point: the same arrays."""
    rng = np.random.default_rng(5)
    n = 9000  # more than two of the library's chunks
    d, h = rng.uniform(0.02, 0.15, n), rng.uniform(0.002, 0.04, n)
    h[::997] = -1.0  # invalid points, with messages
    blade_tip = paper.with_(**{"model.sinkage_reference": "blade_tip"})  # h past the sinkage: invalid too
    for p in (paper, blade_tip):
        inputs = {"drive.ballast_diameter": d, "drive.blade_height": h}
        for threads in (1, 2):
            cols = screwprop.payload_points(p, "dry_sand", inputs, threads=threads, fields=["message"])
            pts = screwprop.payload_points(p, "dry_sand", inputs, threads=threads, fields=["message", "evaluations"])
            for k in ("max_payload_kg", "status", "utilization_at_max", "message"):
                np.testing.assert_array_equal(cols[k], pts[k], err_msg=k)
            assert cols["status"].dtype == np.int8
            invalid = cols["status"] == screwprop.STATUS_NAMES.index("invalid")
            assert invalid.sum() >= 9 and all(m for m in cols["message"][invalid])
            assert not any(m for m in cols["message"][~invalid])
            plain = screwprop.payload_points(p, "dry_sand", inputs, threads=threads)
            assert sorted(plain) == ["max_payload_kg", "status", "utilization_at_max"]
            np.testing.assert_array_equal(plain["max_payload_kg"], pts["max_payload_kg"])
    grid = screwprop.payload_grid(paper, "dry_sand", {"drive.ballast_diameter": d[:40], "drive.blade_height": h[:30]})
    slow = screwprop.payload_grid(paper, "dry_sand", {"drive.ballast_diameter": d[:40], "drive.blade_height": h[:30]},
                                  fields=["evaluations"])
    for k in ("max_payload_kg", "status", "utilization_at_max"):
        np.testing.assert_array_equal(grid[k], slow[k], err_msg=k)


def test_tier_fields_in_points():
    t = screwprop.load(TIER)
    sub = t.substrates[0]
    r = screwprop.payload_points(t, sub, {"drive.blade_height": [0.01, 0.02]}, fields=["limit", "sinkage_m"])
    assert r["limit"].shape == (2,)
    one = screwprop.payload(t.set("drive.blade_height", 0.01), sub)
    assert r["limit"][0] == one["limit"]
    if one.get("sinkage_m") is not None:
        assert r["sinkage_m"][0] == one["sinkage_m"]


def test_axis(paper):
    key, values = screwprop.axis(paper, "drive.ballast_diameter=0.5x:3x:6")
    assert key == "drive.ballast_diameter"
    assert values[0] == 0.5 * 0.048 and len(values) == 6


def test_keys():
    keys = [k["key"] for k in screwprop.keys()]
    assert "drive.blade_height" in keys


def test_payload_gradient_keys(paper):
    g = screwprop.payload_gradient(paper, "snow", ["drive.ballast_diameter", "substrate.cohesion"])
    assert set(g) == {"drive.ballast_diameter", "substrate.cohesion"}
    assert g["substrate.cohesion"] > 0  # more cohesion, more payload


def test_optimize(paper):
    o = screwprop.optimize(paper, solver="slsqp", substrates=["snow"])
    assert o["command"] == "optimize"
    (r,) = o["results"]
    assert r["status"] == "converged"
    assert r["max_payload_kg"] > screwprop.payload(paper, "snow")["max_payload_kg"]
    assert r["sensitivities"] and r["active_constraints"]
    both = screwprop.optimize(paper, substrates=["snow", "dry_sand"], all_terrain=True)
    assert len(both["results"]) == 1 and both["all_terrain"] is True


def test_traction():
    t = screwprop.load(TIER)
    curves = screwprop.traction(t, points=11)
    assert len(curves) == len(t.substrates)
    c = screwprop.traction(t, t.substrates[0], points=11)
    if c["status"] == "ok":
        assert isinstance(c["curve"]["slip"], np.ndarray) and c["curve"]["slip"].shape == (11,)
        assert c["curve"]["slip"][-1] == 1.0


def test_replay():
    r = screwprop.replay(SNOW_REPLAY, ["duration=2s"])
    assert r["command"] == "replay"
    assert "passed" in r["verification"]
    s = r["series"]
    try:
        import pandas
        assert isinstance(s, pandas.DataFrame)
        t = s["t_s"].to_numpy()
    except ImportError:
        t = s["t_s"]
    assert t[0] == 0 and t[-1] == pytest.approx(2.0)
    raw = screwprop.replay(SNOW_REPLAY, {"duration": "1 s"}, dataframe=False)
    assert isinstance(raw["series"]["x_m"], np.ndarray)
    assert isinstance(raw["events"], list)


def test_design_problem_loads():
    d = screwprop.load(DESIGN)
    assert d.substrates
