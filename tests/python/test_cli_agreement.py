"""The module gives the CLI's --json to the last bit: on the paper's grid (drive.ballast_diameter = 0.5x:3x:6 by
drive.blade_height = 0.5x:3x:6, every substrate), `payload` and `check` per point, and payload_grid."""
import math

import numpy as np
import pytest

import screwprop
from conftest import PAPER, run_cli

X = "drive.ballast_diameter=0.5x:3x:6"
Y = "drive.blade_height=0.5x:3x:6"


def grid(p):
    kx, xs = screwprop.axis(p, X)
    ky, ys = screwprop.axis(p, Y)
    return kx, xs, ky, ys


def points(p):
    kx, xs, ky, ys = grid(p)
    for j, y in enumerate(ys):
        for i, x in enumerate(xs):
            yield i, j, [f"{kx}={float(x)!r}", f"{ky}={float(y)!r}"]


def test_axis_is_the_sweeps(paper):
    # The same values as the CLI's sweep axis (its sweep.json lists them in SI).
    kx, xs, ky, ys = grid(paper)
    base_d, base_h = paper.get(kx), paper.get(ky)
    assert list(xs) == [0.5 * base_d + (3 * base_d - 0.5 * base_d) * i / 5 for i in range(6)]
    assert list(ys) == [0.5 * base_h + (3 * base_h - 0.5 * base_h) * i / 5 for i in range(6)]


@pytest.mark.parametrize("command", ["payload", "check"])
def test_per_point_json_is_the_clis(paper, command):
    fn = screwprop.payload if command == "payload" else screwprop.check
    compared = 0
    for _, _, sets in points(paper):
        cli = run_cli(command, PAPER, *sum((["--set", s] for s in sets), []), "--json")
        mine = fn(screwprop.load(PAPER, sets))
        assert len(mine) == 4
        assert mine == cli["results"], sets  # dict equality: every name, every float bit for bit
        compared += len(mine)
    assert compared == 144


def test_payload_grid_is_the_clis(paper):
    kx, xs, ky, ys = grid(paper)
    grids = {s: screwprop.payload_grid(paper, s, {kx: xs, ky: ys}, threads=2) for s in paper.substrates}
    ok = 0
    for i, j, sets in points(paper):
        cli = run_cli("payload", PAPER, *sum((["--set", s] for s in sets), []), "--json")
        for r in cli["results"]:
            g = grids[r["substrate"]]
            assert screwprop.STATUS_NAMES[g["status"][j, i]] == r["status"]
            if r["status"] == "ok":
                # the grid goes through the batch kernel, the CLI's payload through the scalar search: equal to
                # 1e-12 relative (docs/performance.md)
                assert math.isclose(g["max_payload_kg"][j, i], r["max_payload_kg"], rel_tol=1e-12, abs_tol=2e-12)
                assert math.isclose(g["utilization_at_max"][j, i], r["utilization_at_max"], rel_tol=1e-12)
                ok += 1
            else:
                assert math.isnan(g["max_payload_kg"][j, i])
    assert ok > 0


def drop_seconds(d):
    """The answer without its wall-clock times."""
    if isinstance(d, dict):
        return {k: drop_seconds(v) for k, v in d.items() if k != "seconds"}
    if isinstance(d, list):
        return [drop_seconds(v) for v in d]
    return d


def test_optimize_is_the_clis(paper):
    cli = run_cli("optimize", PAPER, "--substrate", "snow", "--substrate", "dry_sand", "--solver", "slsqp", "--json")
    mine = screwprop.optimize(paper, solver="slsqp", substrates=["snow", "dry_sand"])
    assert drop_seconds(mine) == drop_seconds(cli)


def test_traction_and_replay_are_the_clis():
    from conftest import SNOW_REPLAY, TIER
    t = screwprop.load(TIER)
    cli = run_cli("traction", TIER, "--points", "21", "--json")
    mine = screwprop.traction(t, points=21)
    for a, b in zip(mine, cli["results"]):
        if "curve" in a:
            a = dict(a, curve={k: [None if math.isnan(x) else float(x) for x in v] for k, v in a["curve"].items()})
        assert a == b
    cli = run_cli("replay", SNOW_REPLAY, "--set", "duration=1s", "--json")
    mine = screwprop.replay(SNOW_REPLAY, ["duration=1s"])
    assert {k: v for k, v in mine.items() if k not in ("series", "events", "warning")} == cli
