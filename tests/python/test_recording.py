"""ratsim.Recording plays a `ratsim record` folder back: the same frames as the live run."""

import json

import numpy as np
import pytest

import ratsim
from conftest import LAB_SHORT, run_cli

DURATION_S = 1.5


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    out = tmp_path_factory.mktemp("rec") / "lab"
    run_cli("record", LAB_SHORT, "--duration", DURATION_S, "--out", out, "--quiet")
    return out


def test_same_frame_count_as_the_recorder(recording):
    written = json.loads((recording / "recording.json").read_text())["frames"]
    rec = ratsim.Recording(recording)
    frames = list(rec)
    assert len(frames) == written == rec.frames == 15
    assert rec.scenario.name == "lab_short" and rec.scenario.duration_s == DURATION_S
    assert rec.path.endswith("frames.rlog")
    assert json.loads(rec.metadata)["phase"] == "main"
    # A bare .rlog reads too, without a scenario.
    bare = ratsim.Recording(recording / "frames.rlog")
    assert bare.scenario is None and sum(1 for _ in bare) == written


def test_pixels_equal_a_simulation_of_the_same_scenario_and_seed(recording):
    recorded = list(ratsim.Recording(recording))
    live = list(ratsim.Simulation(ratsim.load_scenario(LAB_SHORT, duration_s=DURATION_S)))
    assert len(recorded) == len(live)
    for r, s in zip(recorded, live):
        assert (r.index, r.t, r.truth, r.odometry) == (s.index, s.t, s.truth, s.odometry)
        assert np.array_equal(r.image, s.image)
        assert np.array_equal(r.depth["kinect"], s.depth["kinect"])
        assert np.array_equal(r.ranges["laser"], s.ranges["laser"])
        assert np.array_equal(r.ranges["sonar"], s.ranges["sonar"])
        assert np.array_equal(r.imu, s.imu)
    assert recorded[0].info.cameras[0].fx_px == live[0].info.cameras[0].fx_px
    assert not recorded[0].image.flags.writeable


def test_errors_are_input_errors(tmp_path, recording):
    with pytest.raises(ratsim.InputError, match="no such recording folder"):
        ratsim.Recording(tmp_path / "missing")
    with pytest.raises(ratsim.InputError, match="not a recording folder"):
        ratsim.Recording(tmp_path)
    # A truncated log: the frames before the cut, then the reader's error naming the file.
    cut = tmp_path / "cut.rlog"
    data = (recording / "frames.rlog").read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    rec = ratsim.Recording(cut)
    with pytest.raises(ratsim.InputError, match="cut.rlog"):
        for _ in rec:
            pass
    assert 0 < rec.frames < 15
