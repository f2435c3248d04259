"""ratsim.Simulation and ratsim.Frame: shapes, dtypes, zero-copy views, truth, faults."""

import gc
import os

import numpy as np
import pytest

import ratsim
from conftest import LAB_SHORT

DURATION_S = 2
EVENTS = ["frame_fault:dropped", "silent:laser"]


@pytest.fixture(scope="module")
def run():
    scenario = ratsim.load_scenario(LAB_SHORT, duration_s=DURATION_S)
    sim = ratsim.Simulation(scenario)
    frames = list(sim)
    return sim, frames


def test_frame_count_and_time(run):
    sim, frames = run
    assert len(frames) == sim.frames == sim.expected_frames == 20  # 10 Hz for 2 s
    t = np.array([f.t for f in frames])
    assert np.all(np.diff(t) > 0)
    assert [f.index for f in frames] == list(range(len(frames)))
    assert next(iter(sim), None) is None  # one stream: exhausted


def test_images_are_read_only_views_without_copies(run):
    sim, frames = run
    f = frames[0]
    cam = sim.info.camera("kinect")
    img = f.images["kinect"]
    assert img.shape == (cam.height_px, cam.width_px, 3) == (480, 640, 3)
    assert img.dtype == np.uint8
    assert img.base is not None and not img.flags.owndata  # the frame's pixels, not a copy
    assert not img.flags.writeable
    with pytest.raises(ValueError):
        img[0, 0, 0] = 1
    assert f.image is img  # the SLAM camera's; dicts are built once per frame
    assert np.shares_memory(f.image, f.images["kinect"])
    assert img.std() > 1  # rendered, not blank


def test_depth_ranges_imu_odometry(run):
    sim, frames = run
    f = frames[5]
    d = f.depth["kinect"]
    assert d.shape == (480, 640) and d.dtype == np.float32 and not d.flags.writeable
    cam = sim.info.camera("kinect")
    valid = d[d > 0]
    assert valid.size > 0 and valid.min() >= cam.depth_min_m * 0.9 and valid.max() <= cam.depth_max_m * 1.1  # noise after the range check
    laser = f.ranges["laser"]
    info = {r.name: r for r in sim.info.ranges}
    assert laser.dtype == np.float64 and laser.shape == info["laser"].angles_rad.shape
    assert np.all((laser > 0) & (laser <= info["laser"].max_range_m))
    scan = f.scans["laser"]
    assert np.array_equal(scan["angles_rad"], info["laser"].angles_rad)
    assert scan["ranges_m"] is laser and f.scans is f.scans
    assert scan["no_return"].dtype == np.bool_
    assert np.all(laser[scan["no_return"]] == scan["max_range_m"])
    assert f.imu.shape[1] == 7 and f.imu.dtype == np.float64  # (N, 7); N = 0 without an IMU
    assert isinstance(f.odometry, ratsim.Odometry)
    assert sum(fr.odometry.translation_m for fr in frames) > 0.1  # it moves


def test_truth_and_state(run):
    _, frames = run
    f = frames[-1]
    assert isinstance(f.truth, ratsim.Pose)
    x, y = f.truth.x_m, f.truth.y_m
    start = frames[0].truth
    assert np.hypot(x - start.x_m, y - start.y_m) > 0.1
    assert f.faults == {"kinect": "none"}
    assert f.lights_on is True and f.events == [] and f.lap == 0
    assert not f.is_observation
    assert set(f.camera_truth) == {"kinect"}


def test_info_intrinsics(run):
    sim, _ = run
    cam = sim.info.cameras[0]
    assert cam.name == "kinect" and cam.model == "pinhole" and cam.depth
    K = cam.K
    assert K[0, 0] == cam.fx_px and K[1, 2] == cam.cy_px and K[2, 2] == 1
    assert sim.info.world == "lab" and sim.info.vehicle == "diff_drive"
    assert [r.name for r in sim.info.ranges] == ["laser", "sonar"]


def test_arrays_outlive_frame_and_simulation():
    scenario = ratsim.load_scenario(LAB_SHORT, duration_s=0.3)
    sim = ratsim.Simulation(scenario)
    asset_dir = sim.asset_dir
    assert os.path.isdir(asset_dir)
    frame = next(sim)
    img, laser = frame.image, frame.ranges["laser"]
    copy = img.copy()
    del frame, sim
    gc.collect()
    assert not os.path.exists(asset_dir)  # the temporary asset folder goes with the Simulation
    assert np.array_equal(img, copy) and laser.shape == (181,)


def test_dropped_frames_and_silent_sensors(tmp_path):
    f = tmp_path / "faulty.yaml"
    f.write_text(LAB_SHORT.read_text() + "events:\n"
                 "  - {kind: frame_fault, target: dropped, value: 1}\n"
                 "  - {kind: silent, target: laser}\n")
    with ratsim.Simulation(ratsim.load_scenario(f, duration_s=0.3), asset_dir=tmp_path / "assets") as sim:
        frame = next(sim)
    assert (tmp_path / "assets").is_dir()  # a given asset_dir is kept
    assert frame.faults == {"kinect": "dropped"}
    assert frame.images == {"kinect": None} and frame.image is None
    assert frame.depth == {"kinect": None}
    assert frame.ranges["laser"] is None and frame.scans["laser"]["silent"]
    assert frame.ranges["sonar"] is not None
    assert frame.events == EVENTS


def test_bad_scenario_argument():
    with pytest.raises(TypeError):
        ratsim.Simulation(None)
    with pytest.raises(ratsim.InputError, match="cannot read the scenario file"):
        ratsim.Simulation("does/not/exist.yaml")
