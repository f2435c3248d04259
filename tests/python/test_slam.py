"""ratsim.RatSlam: the pipeline one frame at a time, on Frames and on plain images."""

import numpy as np
import pytest

import ratsim
from conftest import LAB_SHORT


def same(a, b):
    """Every field equal, bit for bit (repr: NaN equals NaN, floats print exactly)."""
    return repr(a.to_dict()) == repr(b.to_dict())


@pytest.fixture(scope="module")
def scenario():
    return ratsim.load_scenario(LAB_SHORT, duration_s=2)


@pytest.fixture(scope="module")
def frames(scenario):
    return list(ratsim.Simulation(scenario))


def test_process_frames(scenario, frames):
    slam = ratsim.RatSlam(scenario)
    assert slam.params["templates"]["default_threshold"] == 0.04  # the scenario's params
    results = [slam.process(f) for f in frames]
    first = results[0]
    assert isinstance(first, ratsim.FrameResult)
    assert (first.frame, first.template_id, first.learnt, first.experience_id, first.experience_created) == (0, 0, True, 0, True)
    assert first.timestamp_s == frames[0].t
    assert [r.frame for r in results] == list(range(len(frames)))
    assert all(r.templates >= 1 and r.template_id >= 0 for r in results)
    # Templates only grow, and most frames recall one rather than learn.
    assert sum(r.learnt for r in results) == results[-1].templates < len(frames) / 2
    d = results[-1].to_dict()
    assert d["experiences"] == slam.experiences and d["map_x_m"] == results[-1].map_x_m
    assert isinstance(d["vo"], ratsim.Odometry) and d["fusion"] is None
    m = slam.map()
    assert m["experiences"].shape == (slam.experiences, 3)
    assert m["links"].shape == (slam.links, 2)
    assert m["created_frames"][0] == 0


def test_same_frames_same_results(scenario, frames):
    a, b = ratsim.RatSlam(scenario), ratsim.RatSlam(scenario)
    for f in frames:
        assert same(a.process(f), b.process(f))


def test_save_and_load_continue_identically(scenario, frames, tmp_path):
    slam = ratsim.RatSlam(scenario)
    for f in frames[:10]:
        slam.process(f)
    slam.save(tmp_path / "state.bin")
    again = ratsim.RatSlam.load(tmp_path / "state.bin")
    for f in frames[10:]:
        assert same(slam.process(f), again.process(f))


def test_plain_images_and_external_odometry(frames):
    slam = ratsim.RatSlam("aerial")
    gray = frames[0].image.mean(axis=2).astype(np.uint8)  # any size, gray or BGR
    r = slam.process(gray, odometry=(0.1, 0.0), timestamp_s=5.0)
    assert r.learnt and r.timestamp_s == 5.0 and r.external_odometry
    assert r.odometry == ratsim.Odometry(0.1, 0.0)
    r = slam.process(np.ascontiguousarray(frames[1].image[:, ::-1]))  # a mirrored BGR copy
    assert r.frame == 1 and not r.external_odometry
    with pytest.raises(TypeError):
        slam.process("not an image")
    with pytest.raises(ValueError):
        slam.process(np.zeros((4, 4, 2), np.uint8))


def test_wheel_odometry_from_frames(scenario, frames):
    slam = ratsim.RatSlam(scenario, wheel_odometry=True)
    r = [slam.process(f) for f in frames[:5]][-1]
    assert r.external_odometry and r.odometry == frames[4].odometry


def test_dropped_image_is_not_processed(tmp_path):
    f = tmp_path / "dropped.yaml"
    f.write_text(LAB_SHORT.read_text() + "events:\n  - {kind: frame_fault, target: dropped, value: 1}\n")
    frame = next(iter(ratsim.Simulation(ratsim.load_scenario(f, duration_s=0.3))))
    slam = ratsim.RatSlam()
    assert slam.process(frame) is None and slam.frames == 0


def test_params(scenario):
    assert ratsim.RatSlam().params["preset"] == "aerial"
    p = ratsim.RatSlam({"preset": "road", "templates.default_threshold": 0.05}).params
    assert p["preset"] == "road" and p["templates"]["default_threshold"] == 0.05
    nested = ratsim.RatSlam({"templates": {"default_threshold": 0.05}}).params
    assert nested["templates"]["default_threshold"] == 0.05
    # A complete parameter dict (a Scenario's) is taken as a whole.
    assert ratsim.RatSlam(scenario.params).params == scenario.params
    with pytest.raises(ratsim.InputError, match="unknown preset 'bogus'"):
        ratsim.RatSlam("bogus")
    with pytest.raises(ratsim.InputError, match="templates.nope is not a known parameter"):
        ratsim.RatSlam({"templates.nope": 1})
    with pytest.raises(TypeError):
        ratsim.RatSlam(42)
