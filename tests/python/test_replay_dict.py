"""screwprop.replay with a dict (a replay file's content) gives what the file gives, bit for bit; its paths are
relative to base_dir (default the working directory); bad content raises ConfigError naming the key."""
import os
import pathlib

import numpy as np
import pytest
import yaml

import screwprop
from conftest import SNOW_REPLAY

REPLAY_DIR = os.path.dirname(SNOW_REPLAY)


def content():
    with open(SNOW_REPLAY) as f:
        return yaml.safe_load(f)


def same_run(a, b):
    assert a["verification"] == b["verification"]
    assert a["events"] == b["events"]
    assert a["payload_kg"] == b["payload_kg"] and a["max_payload_kg"] == b["max_payload_kg"]
    assert list(a["series"]) == list(b["series"])
    for k in a["series"]:
        np.testing.assert_array_equal(np.asarray(a["series"][k]), np.asarray(b["series"][k]), err_msg=k)


def test_dict_equals_file():
    from_file = screwprop.replay(SNOW_REPLAY, ["duration=1s"], dataframe=False)
    d = content()
    mine = screwprop.replay(d, ["duration=1s"], dataframe=False, base_dir=REPLAY_DIR)
    same_run(mine, from_file)
    assert mine["replay"] is None and from_file["replay"] == SNOW_REPLAY
    assert mine["name"] == "replay"  # no `name:` in the content: the replay is called "replay"
    assert os.path.samefile(mine["problem"], from_file["problem"])
    assert d == content()  # the caller's dict is not changed (its paths stay relative)


def test_dict_with_values_of_its_own(monkeypatch):
    # The duration in the dict instead of an override, a name, and the paths relative to the working directory.
    d = content()
    d["duration"] = "1 s"
    d["name"] = "snow_from_a_dict"
    monkeypatch.chdir(REPLAY_DIR)
    mine = screwprop.replay(d, dataframe=False)
    same_run(mine, screwprop.replay(SNOW_REPLAY, ["duration=1s"], dataframe=False))
    assert mine["name"] == "snow_from_a_dict"
    assert mine["duration_s"] == 1.0


def test_dict_changes_the_run():
    # Half the optimum payload is a different run (so the dict's values are used, not a file's).
    d = content()
    d["payload"] = {"factor": 0.5}
    half = screwprop.replay(d, ["duration=1s"], dataframe=False, base_dir=REPLAY_DIR)
    full = screwprop.replay(SNOW_REPLAY, ["duration=1s"], dataframe=False)
    assert half["payload_kg"] == pytest.approx(0.5 * full["max_payload_kg"], rel=1e-12)


def test_dict_errors():
    d = content()
    d["duration"] = "-1 s"
    with pytest.raises(screwprop.ConfigError) as e:
        screwprop.replay(d, base_dir=REPLAY_DIR)
    assert e.value.key == "duration" and e.value.file == "<replay dict>"
    assert "screwprop-replay-" not in str(e.value)
    d = content()
    d["motorz"] = d.pop("motors")
    with pytest.raises(screwprop.ConfigError) as e:
        screwprop.replay(d, base_dir=REPLAY_DIR)
    assert "motor" in e.value.key
    # Relative paths resolve against base_dir: from the repository root the problem is not there.
    with pytest.raises(screwprop.ConfigError):
        screwprop.replay(content(), base_dir=str(pathlib.Path(REPLAY_DIR).parents[1]))
    with pytest.raises(TypeError):
        screwprop.replay(42)
