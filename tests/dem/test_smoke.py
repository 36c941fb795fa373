"""The DEM rig end to end on a tiny bed (tests/dem/smoke_campaign.yaml, a few hundred grains, a few thousand
steps): STL generation, beds, two plate tests, three shear and interface tests, one screw run, the reduction to
fit-substrate's CSV formats, fit-substrate reading them, and a rerun that runs nothing (finished runs are
kept). Needs Debian's liggghts and the screwprop binary (SCREWPROP_CLI)."""
import csv
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
RIG = ROOT / "scripts" / "dem"
SMOKE = ROOT / "tests" / "dem" / "smoke_campaign.yaml"
ONLY = ["--only", "plate-*", "--only", "shear-*", "--only", "interface-*", "--only", "screw-*"]

pytestmark = pytest.mark.skipif(shutil.which("liggghts") is None, reason="liggghts is not installed")


def _run(tmp_path, *extra):
    cli = os.environ.get("SCREWPROP_CLI", str(ROOT / "build/release/bin/screwprop"))
    cmd = [sys.executable, str(RIG / "run_campaign.py"), str(SMOKE), "--results", str(tmp_path / "results"),
           "--work", str(tmp_path / "work"), "--screwprop", cli, *ONLY, *extra]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("dem_smoke")
    first = _run(tmp)
    return tmp, first


def test_every_selected_run_finishes_with_its_provenance(smoke):
    tmp, first = smoke
    assert first.returncode == 0, first.stderr
    runs = tmp / "results" / "runs"
    metas = {p.parent.name: json.loads(p.read_text()) for p in runs.glob("*/meta.json")}
    kinds = sorted(m["kind"] for m in metas.values())
    assert kinds.count("plate") == 2 and kinds.count("shear") == 3 and kinds.count("interface") == 3
    assert kinds.count("screw") == 1 and kinds.count("bed") == 3
    for m in metas.values():
        assert m["engine"].startswith("LIGGGHTS") and len(m["campaign_sha256"]) == 64 and m["seed"] == 1
        assert 0 < m["rayleigh_fraction_max"] <= 0.3                # the timestep check ran and held
        assert m["grains"] > 20
    screw = next(m for m in metas.values() if m["kind"] == "screw")
    assert screw["stop"] in ("floor", "end of bed", "steps")
    series = (runs / screw["id"] / "series.csv").read_text().splitlines()
    assert series[1].split(",") == ["t", "x", "y", "z", "fx", "fy", "fz", "tx", "ty", "tz"]
    assert len(series) > 20
    assert not list(runs.glob("*/bed.restart")) and not list(runs.glob("*/*.dump"))   # nothing heavy published


def test_the_bevameter_csvs_are_what_fit_substrate_reads(smoke):
    tmp, _ = smoke
    folder = tmp / "results" / "smoke_loam"
    with open(folder / "sinkage.csv") as f:
        rows = list(csv.reader(line for line in f if not line.startswith("#")))
    assert rows[0] == ["test", "plate_width [mm]", "sinkage [mm]", "pressure [kPa]"]
    assert {r[1] for r in rows[1:]} == {"8", "16"}
    with open(folder / "shear.csv") as f:
        rows = list(csv.reader(line for line in f if not line.startswith("#")))
    assert rows[0] == ["test", "normal_pressure [kPa]", "displacement [mm]", "shear_stress [kPa]"]
    assert {r[1] for r in rows[1:]} == {"2", "5", "10"}
    fit = (folder / "fit.txt").read_text()
    # fit-substrate read both files: it either fitted them or said why the (meaningless) smoke data fail a fit
    assert "sinkage.csv:" not in fit or "column" not in fit, fit
    assert (folder / "interface.csv").exists()
    steady = (tmp / "results" / "steady.csv").read_text()
    assert "screw-smoke_loam-g1-W1N-i0.2" in steady


def test_a_second_run_runs_nothing(smoke):
    tmp, _ = smoke
    again = _run(tmp, "--no-report")
    assert again.returncode == 0, again.stderr
    assert "0 runs to do" in again.stdout


def test_a_killed_run_restarts_cleanly(smoke, tmp_path):
    tmp, _ = smoke
    shutil.copytree(tmp / "results", tmp_path / "results")
    shutil.copytree(tmp / "work", tmp_path / "work")
    victim = tmp_path / "results" / "runs" / "plate-smoke_loam-b8mm"
    shutil.rmtree(victim)
    (tmp_path / "work" / "plate-smoke_loam-b8mm" / "partial-junk").write_text("left by a kill")
    again = _run(tmp_path, "--no-report")
    assert again.returncode == 0, again.stderr
    assert "1 runs to do" in again.stdout
    assert (victim / "meta.json").exists()
    assert not (tmp_path / "work" / "plate-smoke_loam-b8mm" / "partial-junk").exists()


def test_a_bed_poured_again_from_its_seed_is_the_same_bed(smoke, tmp_path):
    """A fresh clone has the finished runs but no restart files: the bed is poured again when an unfinished
    run needs it, and must come out grain for grain the same (one MPI rank, the same seeds)."""
    tmp, _ = smoke
    shutil.copytree(tmp / "results", tmp_path / "results")
    bed = "bed-smoke_loam-screw-s1"
    before = json.loads((tmp_path / "results" / "runs" / bed / "meta.json").read_text())
    shutil.rmtree(tmp_path / "results" / "runs" / "screw-smoke_loam-g1-W1N-i0.2")
    again = _run(tmp_path, "--no-report")                      # no work folder at all
    assert again.returncode == 0, again.stderr
    after = json.loads((tmp_path / "results" / "runs" / bed / "meta.json").read_text())
    assert after["repoured_same_state"] is True
    assert after["state"] == before["state"]
    assert "2 runs to do" not in again.stdout or bed in again.stdout
