"""ratsim.run() and ratsim.score(): the runner's loop and scorer from Python."""

import os

import numpy as np

from . import _ratsim


def _number(value):
    return float("nan") if value is None else float(value)


class RunResult:
    """What ratsim.run() returns.

    metrics: metrics.json as a dict (precision_recall, error_recall, loop_closure, map when the
    system has a map, fusion with fusion on, config, and coverage: frames_delivered, frames_lost,
    lost_revisit_frames, recall_all_frames, loop_closure_recall_all_frames, the recalls with lost
    revisit frames counted as misses); the shortcuts precision, recall, loop_closure_recall,
    recall_all_frames, loop_closure_recall_all_frames are floats, NaN when undefined (None in the
    dicts).
    coverage: frames (scored frames of the stream), dropped (not taken), undecided, decided,
    with_truth, decided_share. bounds: the scenario's bounds, each dict(metric, value, min, max,
    pass); bounds_pass. phases: per stream (the scenario, and first its `after` if any).
    records: per frame taken, numpy arrays frame, timestamp_s, truth (Nx3 x_m, y_m, yaw_rad),
    place_id, new_place, undecided, pose (Nx3, NaN without an estimate), pass, scored; what
    ratsim.score() takes. out / summary: the run folder and `ratsim run`'s summary (its "text" is
    what the CLI prints), None without out. python_timing: for a Python system, wall seconds
    spent building its frames (frame_s) and inside its process() calls (process_s); else None.
    """

    def __init__(self, fields):
        self.__dict__.update(fields)

    @property
    def precision(self):
        return _number(self.metrics.get("precision_recall", {}).get("precision"))

    @property
    def recall(self):
        return _number(self.metrics.get("precision_recall", {}).get("recall"))

    @property
    def loop_closure(self):
        return self.metrics.get("loop_closure")

    @property
    def loop_closure_recall(self):
        return _number((self.loop_closure or {}).get("recall"))

    @property
    def recall_all_frames(self):
        return _number(self.metrics.get("coverage", {}).get("recall_all_frames"))

    @property
    def loop_closure_recall_all_frames(self):
        return _number(self.metrics.get("coverage", {}).get("loop_closure_recall_all_frames"))

    @property
    def error_recall(self):
        return self.metrics.get("error_recall")

    @property
    def map(self):
        return self.metrics.get("map")

    @property
    def fusion(self):
        return self.metrics.get("fusion")

    def __repr__(self):
        return (f"<ratsim.RunResult {self.system}: {len(self.records['frame'])} frames, precision "
                f"{self.precision:.3f}, recall {self.recall:.3f}, loop-closure recall "
                f"{self.loop_closure_recall:.3f}, bounds {'pass' if self.bounds_pass else 'FAIL'}>")


def run(scenario=None, system=None, out=None, *, max_frames=None, progress=False, asset_dir=None):
    """Runs a scenario through a system under test and scores it; returns a RunResult.

    scenario: a ratsim.Scenario (load_scenario(); with load_scenario(recording=DIR) the
    recording's frames are replayed) or a scenario file's path; None: the built-in default.
    system: None or "ratslam" (built-in RatSLAM with the scenario's slam settings), "seqslam"
    (the sequence-matching baseline; its parameters from load_scenario(params={"seqslam.field":
    value})), or any object with a method process(frame) -> place. Each
    frame it gets is the robot's view (Frame.is_observation: images, depth, ranges, odometry,
    imu, t, index; no truth) and it answers with an int >= 0 (the place recalled), None or -1
    (a new place, numbered by the runner: the n-th new place gets id n - 1), or a tuple
    (place, (x_m, y_m, yaw_rad)) adding a pose estimate. Optional: takes(frame) -> bool (default:
    frames whose SLAM camera image arrived), and a str attribute `name`. A wrong return raises
    TypeError (ValueError for a place id < -1) naming the frame; an exception in process() stops
    the run and propagates with its traceback.
    out: None (nothing written), or a run folder written exactly as `ratsim run --out` writes it
    (moved into place only when complete: after an error or Ctrl-C it does not exist).
    max_frames: stop after this many frames of the stream. progress: the CLI's progress bar on
    stderr (with out only). asset_dir: where live worlds are generated without out (None: a
    temporary folder).

    Bad input raises ratsim.InputError with the CLI's message; Ctrl-C raises KeyboardInterrupt
    after the current frame.
    """
    if scenario is None:
        scenario = load_default()
    if out is not None:
        out = os.fspath(out)
    return RunResult(_ratsim._run(scenario, system, out, max_frames, bool(progress), asset_dir))


def load_default():
    from . import load_scenario
    return load_scenario()


def _ids(values, name):
    arr = np.asarray(values)
    if arr.dtype == object:
        arr = np.array([-1 if v is None else v for v in values])
    if arr.ndim != 1:
        raise ValueError(f"{name}: expected one value per frame")
    if arr.size and not np.issubdtype(arr.dtype, np.integer):
        raise TypeError(f"{name}: expected integers (or None), got {arr.dtype}")
    return arr.astype(np.int64)


def score(place_ids, truth, timestamps=None, passes=None, *, new_place=None, undecided=None,
          config=None, tolerance_m=None, heading_tolerance_deg=None, per_frame=False):
    """Scores per-frame place decisions against ground truth, as ratsim.run() scores them.

    place_ids: one per frame, in processing order: an int >= 0 = the place recalled, -1 or None
    = a new place (numbered like run(): the n-th new place gets id n - 1). new_place: optional
    bool mask of frames that are new places, which then keep their own id (>= 0) from place_ids.
    undecided: optional bool mask of frames with no decision (not classified).
    truth: Nx3 (x_m, y_m, yaw_rad) or Nx2 (x_m, y_m: heading ignored) true positions; rows with
    NaN have no truth (not classified). timestamps: seconds, non-decreasing (None: 0, 1, 2, ...).
    passes: optional traversal (lap) index per frame, non-decreasing.
    config: the tolerances: None (the road preset: 25 m / 30 deg), "road", "aerial", "indoor",
    a dict like metrics.json's "config" ({"pr_distance_m": 1, "pr_heading_deg": 30, ...}), or a
    ratsim.Scenario (its evaluation section). tolerance_m / heading_tolerance_deg: override
    pr_distance_m / pr_heading_deg. per_frame: add the per-frame classes (strings, one
    character per frame: P TP, p FP, N TN, n FN, . skipped).

    Returns metrics.json's dict: config, frames, precision_recall (tp, fp, tn, fn, skipped,
    precision, recall), error_recall, loop_closure (None for undefined values).
    """
    ids = _ids(place_ids, "place_ids")
    n = len(ids)
    fresh = ids == -1 if new_place is None else np.asarray(new_place, dtype=bool)
    skip = np.zeros(n, bool) if undecided is None else np.asarray(undecided, dtype=bool)
    if fresh.shape != (n,) or skip.shape != (n,):
        raise ValueError("new_place / undecided: expected one bool per frame")
    if np.any(ids < -1):
        raise ValueError("place_ids: a place id is >= 0, or -1 (None) for a new place")
    bad = ~fresh & ~skip & (ids < 0)
    if np.any(bad):
        raise ValueError(f"place_ids: frame {int(np.argmax(bad))} recalls no place (-1) but is no new place")
    t = np.asarray(truth, dtype=float)
    if t.ndim != 2 or t.shape[0] != n or t.shape[1] not in (2, 3):
        raise ValueError(f"truth: expected shape ({n}, 3) or ({n}, 2), got {t.shape}")
    if t.shape[1] == 2:
        t = np.column_stack([t, np.zeros(n)])
    ts = np.arange(n, dtype=float) if timestamps is None else np.asarray(timestamps, dtype=float)
    if ts.shape != (n,):
        raise ValueError("timestamps: expected one per frame")
    p = [] if passes is None else _ids(passes, "passes").tolist()
    if tolerance_m is not None or heading_tolerance_deg is not None:
        config = dict(_ratsim._evaluation_config(config))
        if tolerance_m is not None:
            config["pr_distance_m"] = float(tolerance_m)
        if heading_tolerance_deg is not None:
            config["pr_heading_deg"] = float(heading_tolerance_deg)
    return _ratsim._score(ids.tolist(), fresh.tolist(), skip.tolist(), t, ts.tolist(), p, config,
                          bool(per_frame))


__all__ = ["RunResult", "run", "score"]
