"""ratsim.run: built-in and Python systems in the runner's loop, with and without a run folder."""

import json
import os

import numpy as np
import pytest

import ratsim
from conftest import LAB_SHORT, run_cli


@pytest.fixture(scope="module")
def short():
    return ratsim.load_scenario(LAB_SHORT, duration_s=1)  # 10 frames


class EveryTenth:
    """A new place every tenth frame, else the place before, with a made-up pose estimate."""

    name = "every_tenth"

    def __init__(self):
        self.frames = []

    def process(self, frame):
        self.frames.append(frame)
        place = None if frame.index % 10 == 0 else frame.index // 10
        return place, (frame.index * 0.1, 0.0, 0.0)


def test_python_system_sees_the_robots_view_and_is_scored(short):
    system = EveryTenth()
    r = ratsim.run(ratsim.load_scenario(LAB_SHORT, duration_s=2), system)
    assert r.system == "every_tenth" and r.out is None and r.summary is None
    assert r.python_timing["frame_s"] > 0 and r.python_timing["process_s"] > 0
    f = system.frames[0]
    assert f.is_observation
    assert f.truth is None and f.faults is None and f.lap is None and f.imu_true is None
    assert f.image.shape == (480, 640, 3) and not f.image.flags.writeable
    assert f.depth["kinect"].dtype == np.float32 and f.ranges["laser"].shape == (181,)
    assert isinstance(system.frames[1].odometry, ratsim.Odometry)
    assert [fr.index for fr in system.frames] == list(range(20))
    rec = r.records
    assert list(rec["place_id"]) == [0] * 10 + [1] * 10  # new places numbered by the runner
    assert list(np.flatnonzero(rec["new_place"])) == [0, 10]
    assert np.allclose(rec["pose"][:, 0], np.arange(20) * 0.1)
    assert not np.isnan(rec["truth"]).any()
    # Recalls of a place learnt at most 0.2 m back: every recall is a true positive.
    pr = r.metrics["precision_recall"]
    assert (pr["tp"], pr["fp"]) == (18, 0) and r.precision == 1.0
    assert r.coverage == {"frames": 20, "dropped": 0, "undecided": 0, "decided": 20, "with_truth": 20,
                          "decided_share": 1.0}
    # The same records through ratsim.score give the run's metrics.
    again = ratsim.score(rec["place_id"], rec["truth"], rec["timestamp_s"], rec["pass"],
                         new_place=rec["new_place"], undecided=rec["undecided"], config=short)
    assert again["precision_recall"] == pr
    bounds = {b["metric"]: b for b in r.bounds}
    assert bounds["precision_recall.precision"]["pass"] and not r.bounds_pass  # no map, no loop


def test_takes_chooses_the_frames():
    class Even:
        def takes(self, frame):
            return frame.stream_index % 2 == 0

        def process(self, frame):
            return -1

    r = ratsim.run(ratsim.load_scenario(LAB_SHORT, duration_s=1), Even())
    assert r.coverage["dropped"] == 5 and r.coverage["decided"] == 5 and r.frames_dropped == 5
    # The frames not taken are metrics.json's lost frames (one second: no place is revisited).
    cov = r.metrics["coverage"]
    assert (cov["frames_delivered"], cov["frames_lost"], cov["lost_revisit_frames"]) == (5, 5, 0)


@pytest.mark.parametrize("answer, error, message", [
    ("place 3", TypeError, "returned str"),
    (2.0, TypeError, "returned float"),
    (True, TypeError, "returned bool"),
    ((1, 2, 3), TypeError, "returned a tuple of 3"),
    ((1, "pose"), TypeError, "returned pose str"),
    (-5, ValueError, "returned place -5"),
])
def test_bad_return_names_the_frame(short, answer, error, message):
    class Bad:
        def process(self, frame):
            return answer if frame.index == 2 else None

    with pytest.raises(error, match=r"Bad\.process\(frame\) at frame 2: " + message):
        ratsim.run(short, Bad())


def test_exception_in_process_propagates_and_writes_nothing(short, tmp_path):
    class Boom:
        def process(self, frame):
            if frame.index == 3:
                raise ZeroDivisionError("no places left")
            return None

    out = tmp_path / "run"
    with pytest.raises(ZeroDivisionError, match="no places left") as e:
        ratsim.run(short, Boom(), out=out)
    assert any(entry.name == "process" for entry in e.traceback)  # the user's frame is in it
    assert not out.exists()
    assert os.listdir(tmp_path) == []  # no temporary folder left beside it either


def test_system_errors(short):
    with pytest.raises(TypeError, match="has no callable process"):
        ratsim.run(short, object())
    with pytest.raises(ratsim.InputError, match="'orbslam' is not a built-in system"):
        ratsim.run(short, "orbslam")


def test_run_folder_matches_the_command_line(short, tmp_path):
    r = ratsim.run(short, out=tmp_path / "py")
    run_cli("run", LAB_SHORT, "--duration", 1, "--out", tmp_path / "cli", "--quiet")
    assert r.out == str(tmp_path / "py") and "frames/s" in r.summary["text"]
    for name in ["metrics.json", "frames.csv", "scenario.yaml", "bounds.json", "experience_map.json"]:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert (tmp_path / "py" / "report.html").exists()
    assert json.loads((tmp_path / "py" / "metrics.json").read_text()) == r.metrics


def test_built_in_ratslam_is_deterministic_and_matches_ratslam_process(short):
    a, b = ratsim.run(short), ratsim.run(short, "ratslam")
    assert a.metrics == b.metrics and a.python_timing is None
    assert np.array_equal(a.records["place_id"], b.records["place_id"])
    slam = ratsim.RatSlam(short)
    ids = [slam.process(f).template_id for f in ratsim.Simulation(short)]
    assert ids == list(a.records["place_id"])
    assert a.map is not None and a.map["experiences"] == slam.experiences


def test_seed_changes_the_run():
    class Poses:
        def process(self, frame):
            return None

    a = ratsim.run(ratsim.load_scenario(LAB_SHORT, duration_s=1, seed=1), Poses())
    b = ratsim.run(ratsim.load_scenario(LAB_SHORT, duration_s=1, seed=1), Poses())
    c = ratsim.run(ratsim.load_scenario(LAB_SHORT, duration_s=1, seed=2), Poses())
    assert np.array_equal(a.records["truth"], b.records["truth"])
    assert not np.array_equal(a.records["truth"], c.records["truth"])
    assert a.metrics == b.metrics


def test_replaying_a_recording_gives_the_live_metrics(short, tmp_path):
    run_cli("record", LAB_SHORT, "--duration", 1, "--out", tmp_path / "rec", "--quiet")
    replayed = ratsim.run(ratsim.load_scenario(recording=tmp_path / "rec"))
    assert replayed.metrics == ratsim.run(short).metrics
    with pytest.raises(ratsim.InputError, match="a recording's frames are fixed"):
        ratsim.load_scenario(recording=tmp_path / "rec", seed=3)


def test_max_frames(short):
    r = ratsim.run(short, lambda_system(), max_frames=4)
    assert r.frames_simulated == 4 and len(r.records["frame"]) == 4


def lambda_system():
    class P:
        process = staticmethod(lambda frame: None)
    return P()


def test_fusion_metrics_without_a_run_folder_match_the_run_folders(tmp_path):
    # ratsim run adds fusion.json's summary to the metrics (bounds check fusion.*): so does run().
    text = (LAB_SHORT.parent / "lab_lights_out_short.yaml").read_text()
    f = tmp_path / "lights_out_1s.yaml"
    f.write_text(text.replace("run: {laps: 3}", "run: {duration_s: 1}"))
    s = ratsim.load_scenario(f)
    direct, folder = ratsim.run(s), ratsim.run(s, out=tmp_path / "run")
    assert "fusion" in direct.metrics and direct.fusion["dark"]["frames"] == 0
    assert direct.metrics == folder.metrics and direct.bounds == folder.bounds
    assert sorted(os.listdir(tmp_path)) == ["lights_out_1s.yaml", "run"]


def test_seqslam_and_its_overrides(tmp_path):
    s = ratsim.load_scenario(LAB_SHORT, duration_s=1, params={"seqslam.sequence_length": 5})
    direct = ratsim.run(s, "seqslam")
    folder = ratsim.run(s, "seqslam", out=tmp_path / "seq")
    assert direct.system == folder.system == "seqslam" and direct.metrics == folder.metrics
    assert json.loads((tmp_path / "seq" / "seqslam.json").read_text())["sequence_length"] == 5
    with pytest.raises(ratsim.InputError, match="only with"):
        ratsim.run(s, "ratslam")
    with pytest.raises(ratsim.InputError, match="seqslam.nope"):
        ratsim.run(ratsim.load_scenario(LAB_SHORT, duration_s=1, params={"seqslam.nope": 1}), "seqslam")
