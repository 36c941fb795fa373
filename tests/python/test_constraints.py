"""constraints() and constraint_grid() (the optimiser's inequality rows at a design, physical units) against
the optimiser's own answer at its optima (active set, verification rows) and against the model's payload search."""
import math

import numpy as np
import pytest

import screwprop
from conftest import DESIGN, TIER

ACTIVE_TOL = 1e-6  # relative; the optimiser's active set takes rows within 1e-6 of their bound (scaled)
SKIP = ("eq50_", "eq51_", "bekker_balance", "janosi_thrust")  # the equalities' names
VARIABLES = {"drive.ballast_diameter": ("ballast_diameter_m", 1.0), "drive.blade_height": ("blade_height_m", 1.0),
             "drive.pitch_angle": ("pitch_angle_deg", math.pi / 180)}


def optimum(p, substrates, all_terrain=False):
    o = screwprop.optimize(p, substrates=substrates, all_terrain=all_terrain)
    r = o["results"][0]
    assert r["status"] == "converged", r["message"]
    design = {k: r["design"][f] * s for k, (f, s) in VARIABLES.items()}
    r["safety_factor"] = o["safety_factor"]
    return r, design


def check_against_optimum(p, substrates, all_terrain=False):
    r, design = optimum(p, substrates, all_terrain)
    rows = screwprop.constraints(p, design, r["max_payload_kg"], substrates=substrates)
    names = [c["name"] for c in rows]
    # The kind the optimiser gives each entry, against what the names say (an independent reading).
    for a in r["active_constraints"]:
        named = "equality" if a["name"].startswith(SKIP) else "bound" if a["name"].endswith("bound)") else "inequality"
        assert a["kind"] == named, a
    active = {a["name"] for a in r["active_constraints"] if a["kind"] == "inequality"}
    assert active <= set(names), (active, names)
    for c in rows:
        gap = (c["limit"] - c["value"]) / abs(c["limit"])
        assert gap >= -1e-8 and c["holds"], c  # every row holds at the optimum
        if c["name"] in active:
            assert abs(gap) <= ACTIVE_TOL, c
        else:
            assert gap > ACTIVE_TOL, c  # an inactive row has a margin
    # The values against the optimiser's verification (recomputed there from model functions, not the rows).
    # U x SF and U_b x SF there, the rows' U and 1/SF here.
    verified = {v["name"]: v for v in r["verification"]}
    sf = r["safety_factor"]
    assert sf > 1  # else U and U x SF could not be told apart
    for c in rows:
        v = verified.get(c["name"])
        if v is None:
            continue
        k = sf if v["unit"] in ("U x SF", "U_b x SF") else 1.0
        assert c["value"] * k == pytest.approx(v["value"], rel=1e-9, abs=1e-12), (c, v)
        assert c["limit"] * k == pytest.approx(v["upper"], rel=1e-9), (c, v)
    return r, design, rows


@pytest.mark.parametrize("sub", ["dry_sand", "snow"])
def test_rows_at_the_optimum_agree_with_the_optimiser(sub):
    p = screwprop.load(DESIGN)
    r, design, rows = check_against_optimum(p, [sub])
    # flotation: k (m* + 2 m_drive) against the water both hollow ballasts displace, 2 rho_w pi (D/2)^2 L
    # (docs/optimize.md), from the design alone.
    flot = next(c for c in rows if c["name"] == "flotation")
    d = r["design"]
    assert flot["value"] == pytest.approx(1.25 * (r["max_payload_kg"] + 2 * d["drive_mass_kg"]), rel=1e-12)
    displaced = 2 * 1000 * math.pi * (d["ballast_diameter_m"] / 2) ** 2 * d["length_m"]
    assert flot["limit"] == pytest.approx(displaced, rel=1e-12)
    env = next(c for c in rows if c["name"] == "envelope_max")
    assert env["value"] == pytest.approx(d["ballast_diameter_m"] + 2 * d["blade_height_m"], rel=1e-12)
    assert env["limit"] == pytest.approx(0.185, rel=1e-12)


def test_all_terrain_rows_agree_with_the_optimiser():
    p = screwprop.load(DESIGN)
    r, _, rows = check_against_optimum(p, None, all_terrain=True)
    assert {c["substrate"] for c in rows if c["name"].startswith("substrate.")} == set(p.substrates)


def test_tier_rows_agree_with_the_optimiser():
    p = screwprop.load(TIER)
    r, _, rows = check_against_optimum(p, ["snow"])
    assert {"bearing.snow", "max_slip.snow", "buried.snow", "motor_torque_max.snow"} <= {c["name"] for c in rows}


def test_the_largest_payload_at_the_optimum_is_the_optimum():
    p = screwprop.load(DESIGN)
    r, design = optimum(p, ["snow"])
    g = screwprop.constraint_grid(p, {"drive.ballast_diameter": [design["drive.ballast_diameter"]],
                                      "drive.blade_height": [design["drive.blade_height"]]},
                                  design=design, payload=r["max_payload_kg"], substrates=["snow"])
    assert g["max_payload_kg"].shape == (1, 1)
    assert g["max_payload_kg"][0, 0] == pytest.approx(r["max_payload_kg"], rel=1e-6)
    active = {a["name"] for a in r["active_constraints"]}
    assert g["names"][g["binding"][0, 0]] in active
    # residual at m* on the grid is that of constraints()
    rows = screwprop.constraints(p, design, r["max_payload_kg"], substrates=["snow"])
    assert [c["residual"] for c in rows] == pytest.approx(list(g["residual"][:, 0, 0]), rel=1e-12, abs=1e-12)


def test_with_only_the_soil_the_largest_payload_is_the_model_payload_search(paper):
    # paper_maarco: SF = 1 and no other limit, so the rows' payload limit is the model's own max payload.
    xs, ys = np.linspace(0.03, 0.14, 5), np.linspace(0.005, 0.027, 4)
    axes = {"drive.ballast_diameter": xs, "drive.blade_height": ys}
    for sub in paper.substrates:
        g = screwprop.constraint_grid(paper, axes, substrates=[sub])
        ref = screwprop.payload_grid(paper, sub, axes)
        ok = ref["status"] == 0
        assert ok.any()
        np.testing.assert_allclose(g["max_payload_kg"][ok], ref["max_payload_kg"][ok], rtol=1e-6)
        assert np.isnan(g["max_payload_kg"][ref["status"] == 1]).all()  # infeasible: none at 0 kg


def test_a_key_that_is_no_variable_is_refused():
    p = screwprop.load(DESIGN)
    with pytest.raises(screwprop.DesignError) as e:
        screwprop.constraints(p, {"drive.length": 0.5}, 1.0, substrates=["snow"])
    assert e.value.key == "drive.length"
    with pytest.raises(screwprop.DesignError):
        screwprop.constraint_grid(p, {"drive.ballast_diameter": [0.1], "drive.length": [0.5]}, substrates=["snow"])


def test_pareto_and_reliability_rows_are_reported_in_their_units():
    # The epsilon rows of a Pareto front and the chance row of a reliability-based design: values and limits in
    # physical units (kg, the cost of transport, U against 1/SF), holding at their optima, active where they bind.
    p = screwprop.load(DESIGN).set("optimize.drive_mass_max", "2.3 kg").set("optimize.cost_of_transport_max", "5")
    r, design = optimum(p, ["snow"])
    rows = {c["name"]: c for c in screwprop.constraints(p, design, r["max_payload_kg"], substrates=["snow"])}
    mass, cot = rows["drive_mass_max"], rows["cost_of_transport_max"]
    assert mass["unit"] == "kg" and mass["limit"] == pytest.approx(2.3, rel=1e-12)
    assert mass["value"] == pytest.approx(r["design"]["drive_mass_kg"], rel=1e-9)
    assert mass["holds"] and abs(mass["value"] - 2.3) <= 1e-6 * 2.3  # the 2.3 kg drive binds (18 kg wants 2.5)
    assert cot["limit"] == pytest.approx(5.0, rel=1e-12) and cot["holds"] and cot["value"] < 5.0
    rel = screwprop.load(str(DESIGN).replace("maarco_design.yaml", "maarco_design_reliability.yaml"))
    r, design = optimum(rel, ["snow"])
    row = next(c for c in screwprop.constraints(rel, design, r["max_payload_kg"], substrates=["snow"])
               if c["name"] == "reliability.snow")
    check = r["reliability"]["snow"]
    assert row["holds"] and row["limit"] == pytest.approx(1 / r["safety_factor"], rel=1e-12)
    assert row["value"] == pytest.approx(check["quantile_utilization"] / r["safety_factor"], rel=1e-6)

