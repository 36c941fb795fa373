"""payload_gradient (exact: implicit function theorem on the binding element margin, AutoDiff) against central
differences of payload()."""
import math

import pytest

import screwprop
from conftest import PAPER

KEYS = ["drive.ballast_diameter", "drive.blade_height", "drive.pitch_angle", "drive.length", "drive.sinkage",
        "contact.mu_drive", "contact.mu_substrate", "substrate.cohesion", "substrate.friction_angle",
        "substrate.density"]


def central(p, sub, key, x, rel=1e-5):
    h = rel * abs(x)
    up = screwprop.payload(p.set(key, x + h), sub)["max_payload_kg"]
    dn = screwprop.payload(p.set(key, x - h), sub)["max_payload_kg"]
    return (up - dn) / (2 * h)


@pytest.mark.parametrize("sub", ["dry_sand", "sandy_loam", "clayey_soil", "snow"])
def test_gradient_matches_central_differences(paper, sub, record_property):
    base = screwprop.payload(paper, sub)
    if base["status"] != "ok":
        pytest.skip(f"{sub}: {base['status']}")
    exact = screwprop.payload_gradient(paper, sub, KEYS)
    worst = 0.0
    for key in KEYS:
        xsi = paper.substrate(sub)[key] if key.startswith("substrate.") else paper.get(key)
        fd = central(paper, sub, key, xsi)
        g = exact[key]
        err = abs(g - fd) / max(abs(fd), 1e-8 * abs(base["max_payload_kg"]) / abs(xsi))
        worst = max(worst, err)
        assert err < 1e-6, (key, g, fd)
    record_property("worst_relative_error", worst)
    print(f"{sub}: worst relative gradient error vs central differences {worst:.3g}")


def test_gradient_refuses_what_it_cannot_differentiate(paper):
    with pytest.raises(screwprop.ConfigError) as e:
        screwprop.payload_gradient(paper, "snow", ["rover.half_track"])
    assert e.value.key == "rover.half_track"
    tier = screwprop.load(PAPER, {"model.bearing_check": "on"})
    with pytest.raises(screwprop.DesignError):
        screwprop.payload_gradient(tier, "snow", ["drive.blade_height"])


def test_gradient_at_the_optimum_is_the_optimisers_envelope_sensitivity(paper):
    # At the optimum on snow both geometry variables sit on their upper bounds, so the payload's derivative at
    # that fixed design is the envelope theorem's d m*/d p of the optimiser.
    r = screwprop.optimize(paper, solver="ipopt", substrates=["snow"])["results"][0]
    d = r["design"]
    at = paper.with_(**{"drive.ballast_diameter": d["ballast_diameter_m"], "drive.blade_height": d["blade_height_m"]})
    assert screwprop.payload(at, "snow")["max_payload_kg"] == pytest.approx(r["max_payload_kg"], rel=1e-6)
    names = {"snow.cohesion": "substrate.cohesion", "snow.friction_angle": "substrate.friction_angle",
             "snow.density": "substrate.density", "contact.mu_drive": "contact.mu_drive",
             "contact.mu_substrate": "contact.mu_substrate", "drive.sinkage": "drive.sinkage"}
    exact = screwprop.payload_gradient(at, "snow", list(names.values()))  # SI: per m, per rad
    per_unit = {"mm": 1e-3, "deg": math.pi / 180}  # the optimiser's sensitivities are per mm and per degree
    for s in r["sensitivities"]:
        if s["parameter"] in names:
            assert exact[names[s["parameter"]]] * per_unit.get(s["unit"], 1.0) == pytest.approx(
                s["derivative_kg_per_unit"], rel=1e-5), s["parameter"]
