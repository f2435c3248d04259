"""ratsim.score: the runner's scorer on hand-made decisions with known precision and recall."""

import math

import numpy as np
import pytest

import ratsim


def two_passes():
    """Ten places 10 m apart, driven twice (pass 1 from t = 100 s). Pass 0 learns every place;
    pass 1 recalls places 0-5 where they were learnt (6 TP), recalls place 0 at places 6 and 7
    (2 FP) and takes places 8 and 9 for new ones (2 FN: they had been visited)."""
    x = np.tile(np.arange(10) * 10.0, 2)
    truth = np.column_stack([x, np.zeros(20)])
    ids = [None] * 10 + [0, 1, 2, 3, 4, 5, 0, 0, -1, -1]
    t = np.concatenate([np.arange(10.0), 100 + np.arange(10.0)])
    passes = [0] * 10 + [1] * 10
    return ids, truth, t, passes


def test_known_precision_and_recall():
    ids, truth, t, passes = two_passes()
    m = ratsim.score(ids, truth, t, passes, tolerance_m=2)
    pr = m["precision_recall"]
    assert (pr["tp"], pr["fp"], pr["tn"], pr["fn"], pr["skipped"]) == (6, 2, 10, 2, 0)
    assert pr["precision"] == pytest.approx(0.75) and pr["recall"] == pytest.approx(0.75)
    assert m["frames"] == 20 and m["config"]["pr_distance_m"] == 2
    assert m["loop_closure"]["used_passes"] and m["loop_closure"]["revisit_frames"] == 10
    assert m["loop_closure"]["recall"] == pytest.approx(0.6)  # 6 of 10 revisits recalled pass-0 places


def test_tolerance_changes_the_classes():
    ids, truth, t, passes = two_passes()
    # Within 100 m every recall is where its place was learnt: the two FPs become TPs.
    pr = ratsim.score(ids, truth, t, passes, tolerance_m=100)["precision_recall"]
    assert (pr["tp"], pr["fp"]) == (8, 0)


def test_own_new_place_ids_undecided_and_missing_truth():
    ids, truth, t, passes = two_passes()
    own = [100 + i for i in range(10)] + [100, 101, 102, 103, 104, 105, 100, 100, 200, 201]
    fresh = [True] * 10 + [False] * 8 + [True, True]
    a = ratsim.score(ids, truth, t, passes, tolerance_m=2)
    b = ratsim.score(own, truth, t, passes, new_place=fresh, tolerance_m=2)
    assert a["precision_recall"] == b["precision_recall"]
    undecided = np.zeros(20, bool)
    undecided[10] = True  # a TP frame left undecided
    truth_gaps = truth.copy()
    truth_gaps[11] = np.nan  # and one without truth
    pr = ratsim.score(ids, truth_gaps, t, passes, undecided=undecided, tolerance_m=2,
                      per_frame=True)["precision_recall"]
    assert (pr["tp"], pr["skipped"]) == (4, 2)
    assert pr["frames"][10:12] == ".." and pr["frames"][:10] == "N" * 10


def test_presets_and_heading():
    n = 4
    truth = np.array([[0, 0, 0], [0.1, 0, math.pi], [50, 0, 0], [0.1, 0, 0.0]])
    ids = [None, 0, None, 0]
    # Frame 1 faces the other way: FP with a heading tolerance, TP when heading is ignored.
    road = ratsim.score(ids, truth, config="road")["precision_recall"]
    aerial = ratsim.score(ids, truth, config="aerial")["precision_recall"]
    assert (road["tp"], road["fp"]) == (1, 1)
    assert (aerial["tp"], aerial["fp"]) == (2, 0)
    assert ratsim.score(ids, truth[:, :2])["precision_recall"]["tp"] == 2  # (x, y): heading ignored
    assert ratsim.score(ids, truth, config={"pr_distance_m": 1, "pr_heading_deg": 180})["config"][
        "pr_heading_deg"] == 180
    assert len(ids) == n


def test_nan_when_undefined():
    m = ratsim.score([None, None], [[0, 0], [100, 0]])
    assert m["precision_recall"]["precision"] is None  # no recalls: undefined, null as in metrics.json


def test_bad_input():
    with pytest.raises(ValueError, match="truth"):
        ratsim.score([None, 0], [[0, 0, 0]])
    with pytest.raises(ValueError, match="place id"):
        ratsim.score([None, -2], [[0, 0], [1, 1]])
    with pytest.raises(TypeError):
        ratsim.score([0.5, 1.5], [[0, 0], [1, 1]])
    with pytest.raises(ratsim.InputError, match="unknown preset"):
        ratsim.score([None], [[0, 0]], config="lunar")
    with pytest.raises(ratsim.InputError, match="pr_distance_m"):
        ratsim.score([None], [[0, 0]], config={"pr_distance_m": -1})
