"""Bad campaign input exits 2 naming the key, before any run starts: an unknown key (with a did-you-mean), a
blade under the minimum of grain diameters, a timestep above the stability limit, walls or floor closer than
the geometry rules allow, a bed too short for the steady window, a missing engine; and the real campaign file
reads and plans its held-out runs (geometry 2 and the pull-controlled runs)."""
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
RIG = ROOT / "scripts" / "dem"
sys.path.insert(0, str(RIG))
import campaign  # noqa: E402

REAL = ROOT / "problems" / "dem" / "campaign.yaml"


def _edited(tmp_path, edit):
    data = yaml.safe_load(REAL.read_text())
    edit(data)
    path = tmp_path / "campaign.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _exit(path):
    cmd = [sys.executable, str(RIG / "run_campaign.py"), str(path), "--list"]
    return subprocess.run(cmd, capture_output=True, text=True)


def _set(path_keys, value):
    def edit(d):
        node = d
        for k in path_keys[:-1]:
            node = node[k]
        node[path_keys[-1]] = value
    return edit


@pytest.mark.parametrize("edit, key, words", [
    (_set(["screw_runs", "rotation_rat"], "4 rev/s"), "screw_runs.rotation_rat", "did you mean 'rotation_rate'"),
    (_set(["drives", "g1", "blade_height"], "8 mm"), "drives.g1.blade_height", "grain diameters"),
    (_set(["timestep", "rayleigh_fraction"], 0.4), "timestep.rayleigh_fraction", "stability limit"),
    (_set(["beds", "screw", "width"], "80 mm"), "beds.screw.width", "side walls"),
    (_set(["beds", "screw", "depth"], "30 mm"), "beds.screw.depth", "floor"),
    (_set(["beds", "screw", "length"], "200 mm"), "beds.screw.length", "too short"),
    (_set(["engine", "executable"], "no_such_liggghts"), "engine.executable", "not on PATH"),
    (_set(["materials", "glass_beads", "density"], 2600), "materials.glass_beads.density", "needs a unit"),
    (_set(["materials", "glass_beads", "density"], "2600 kPa"), "materials.glass_beads.density", "expected a density"),
    (_set(["bevameter", "plate_widths"], ["30 mm", "45 mm"]), "bevameter.plate_widths", "2x"),
    (_set(["bevameter", "shear_pressures"], ["2 kPa", "5 kPa"]), "bevameter.shear_pressures", "three"),
    (_set(["seeds", "case", "slip"], 0.3), "seeds.case", "one of the campaign's screw runs"),
])
def test_bad_input_exits_2_naming_the_key(tmp_path, edit, key, words):
    res = _exit(_edited(tmp_path, edit))
    assert res.returncode == 2, res.stdout + res.stderr
    assert f"key '{key}'" in res.stderr and words in res.stderr, res.stderr
    assert str(tmp_path / "campaign.yaml") in res.stderr       # the file is named
    assert not (tmp_path / "results").exists()


def test_a_missing_key_is_named(tmp_path):
    res = _exit(_edited(tmp_path, lambda d: d["pour"].pop("seed")))
    assert res.returncode == 2 and "key 'pour.seed': missing" in res.stderr


def test_the_campaign_plans_both_materials_and_fixes_its_held_out_runs():
    c = campaign.load(str(REAL), check_engine=False)
    screws = [r for r in c.runs if r.kind == "screw" and r.group == "main"]
    pulls = [r for r in c.runs if r.kind == "pull"]
    assert len(screws) == 2 * 2 * 2 * 4 and len(pulls) == 2 * 2
    assert all(r.held_out == (r.spec["geometry"] == "g2") for r in screws)
    assert all(r.held_out for r in pulls)
    assert len([r for r in c.runs if r.group == "seed" and r.kind == "screw"]) >= 3
    assert {r.id.split("-")[1] for r in c.runs if r.group == "convergence" and r.kind == "screw"} == \
        {"rate", "diameter", "bed", "modulus"}
    # every run but a bed restarts from a bed the plan pours first
    order = [r.id for r in c.runs]
    for r in c.runs:
        for n in r.needs:
            assert order.index(n) < order.index(r.id)
