"""screwprop.optimize on a reliability-based design (an optimize.reliability: block, docs/optimize.md
"Reliability-based design"): each result has `reliability`, per substrate, whose fresh independent Monte Carlo
finds the target reached within its binomial sampling error; and the CLI's --json says the same."""
import math

from conftest import DESIGN, SOURCE, run_cli

import screwprop

RELIABILITY = str(SOURCE / "problems" / "maarco_design_reliability.yaml")


def test_the_fresh_monte_carlo_reaches_the_target():
    p = screwprop.load(RELIABILITY)
    o = screwprop.optimize(p)
    assert [r["substrate"] for r in o["results"]] == p.substrates
    for r in o["results"]:
        assert r["status"] == "converged", (r["substrate"], r["message"])
        checks = r["reliability"]
        assert list(checks) == [r["substrate"]]
        c = checks[r["substrate"]]
        assert c["target"] == 0.95 and c["samples"] == 200 and c["sampling"] == "lhs"
        assert c["fresh_samples"] == 10000
        # The binomial standard error of the fresh sample, from its own count, as the result states it.
        n, fresh = c["fresh_samples"], c["fresh_reliability"]
        assert math.isclose(c["fresh_standard_error"], math.sqrt(fresh * (1 - fresh) / n), rel_tol=1e-9)
        # At the target the fresh sample's binomial error is sqrt(R(1 - R)/n): the fresh reliability lies within
        # 4 of them (for the active chance row; an inactive one may hold with more). This is tight for a
        # sample-average design, whose true reliability scatters about the target with the fixed sample's error
        # (sqrt(R(1 - R)/200), 7x larger: docs/optimize.md): it holds for this file's seeded Latin hypercube, on
        # which the four fresh values lie above the target (conservative) by less than 4 of these errors; a new
        # seed may need the band of both errors, which the second assertion checks for any seed.
        se = math.sqrt(c["target"] * (1 - c["target"]) / n)
        both = math.hypot(c["sample_standard_error"], c["fresh_standard_error"])
        assert fresh >= c["target"] - 4 * se, (r["substrate"], fresh)
        if c["active"]:
            assert abs(fresh - c["target"]) <= 4 * se, (r["substrate"], fresh)
            assert abs(fresh - c["target"]) <= 3 * both and c["within_sampling_error"], (r["substrate"], fresh)
            assert math.isclose(c["quantile_utilization"], 1, rel_tol=1e-6), c
        assert "reliability." + r["substrate"] in [a["name"] for a in r["active_constraints"]] or not c["active"]


def test_the_field_is_the_clis_and_absent_without_a_block():
    snow = screwprop.optimize(screwprop.load(RELIABILITY), substrates=["snow"])["results"][0]
    cli = run_cli("optimize", RELIABILITY, "--substrate", "snow", "--json")["results"][0]
    assert snow["reliability"] == cli["reliability"]
    plain = screwprop.optimize(screwprop.load(DESIGN), substrates=["snow"])["results"][0]
    assert "reliability" not in plain
