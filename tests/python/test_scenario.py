"""ratsim.load_scenario: the effective fields, the CLI's overrides, and its error messages."""

import math

import pytest

import ratsim
from conftest import LAB_SHORT, run_cli


def test_default_scenario_is_the_built_in_park_flight():
    s = ratsim.load_scenario()
    assert s.name == "default"
    assert s.source is None
    assert s.world == "park"
    assert s.vehicle == "quadrotor"
    assert s.duration_s == 180
    assert len(s.cameras) == 2
    assert s.camera == s.cameras[0]
    assert s.odometry == "visual"
    assert s.bounds == []


def test_file_fields(lab_short):
    s = ratsim.load_scenario(lab_short)  # a pathlib.Path works as a path
    assert s.name == "lab_short"
    assert s.description.startswith("CI: two laps of the lab")
    assert s.source == str(lab_short)
    assert (s.world, s.world_variant, s.world_seed, s.random_seed) == ("lab", "", 0, 1)
    assert (s.laps, s.duration_s) == (2, 0)
    assert s.cameras == ["kinect"] and s.camera == "kinect"
    assert s.has_laser and s.has_sonar and s.has_wheel_odometry
    assert s.params["templates"]["default_threshold"] == 0.04
    assert s.bounds[0] == {"metric": "precision_recall.precision", "min": 0.93, "max": None}
    # The bounds from three seeds (docs/reproduction.md): recall and map RMS, not precision alone.
    assert {"metric": "precision_recall.recall", "min": 0.96, "max": None} in s.bounds
    assert {"metric": "map.rms_error_m", "min": None, "max": 1.4} in s.bounds
    assert math.isclose(s.evaluation["pr_distance_m"], 1.0)  # the lab's indoor tolerance


def test_overrides_match_the_command_line_options(lab_short):
    s = ratsim.load_scenario(lab_short, seed=7, duration_s=2.5, wheel_odometry=True,
                             params={"templates.default_threshold": 0.05,
                                     "pose_cells": {"dim_xy": 31}})
    assert s.random_seed == 7
    assert s.duration_s == 2.5 and s.laps == 0  # --duration clears the lap count
    assert s.odometry == "wheel"
    assert s.params["templates"]["default_threshold"] == 0.05
    assert s.params["pose_cells"]["dim_xy"] == 31
    assert "random_seed: 7" in s.effective_yaml()


def test_world_defaults_without_a_file():
    s = ratsim.load_scenario(world="lab")
    assert s.world == "lab" and s.name == "lab" and s.duration_s == 180


def test_effective_yaml_reloads_to_the_same_scenario(lab_short, tmp_path):
    s = ratsim.load_scenario(lab_short, seed=3, duration_s=4)
    f = tmp_path / "effective.yaml"
    f.write_text(s.effective_yaml())
    again = ratsim.load_scenario(f)
    assert again.effective_yaml().replace(str(f), "") == s.effective_yaml().replace(str(lab_short), "")
    assert again.params == s.params


def test_bad_path_raises_input_error_with_the_cli_message(tmp_path):
    missing = tmp_path / "nope.yaml"
    with pytest.raises(ratsim.InputError) as e:
        ratsim.load_scenario(missing)
    assert isinstance(e.value, ValueError)
    assert str(e.value) == f"{missing}: cannot read the scenario file"
    cli = run_cli("run", missing, "--out", tmp_path / "out", check=False)
    assert cli.returncode == 2
    assert cli.stderr.strip() == f"ratsim run: error: {e.value}"


@pytest.mark.parametrize("kwargs, message", [
    ({"camera": "front"}, "scenario lab_short has no camera 'front'"),
    ({"duration_s": -1}, "--duration: must be a positive number of seconds"),
    ({"params": {"templates.nope": 1}}, "templates.nope is not a known parameter"),
    ({"world": "lab"}, "give a scenario file or --world, not both"),
])
def test_bad_overrides(lab_short, kwargs, message):
    with pytest.raises(ratsim.InputError, match=message):
        ratsim.load_scenario(lab_short, **kwargs)


def test_malformed_file_names_line_and_field(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text("world: {name: lab}\nrun: {lapz: 2}\n")
    with pytest.raises(ratsim.InputError, match=r"bad\.yaml:2:\d+: run\.lapz: unknown key"):
        ratsim.load_scenario(f)


def test_unknown_keyword_is_a_type_error():
    with pytest.raises(TypeError):
        ratsim.load_scenario(sead=1)
