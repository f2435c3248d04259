"""ratsim: simulated worlds, sensor streams, RatSLAM and its scorer, from Python.

    import ratsim
    scenario = ratsim.load_scenario("scenarios/ci/lab_short.yaml", duration_s=5)
    for frame in ratsim.Simulation(scenario):
        frame.image          # HxWx3 uint8 BGR, a read-only view (no copy)
        frame.truth.x_m      # the vehicle's exact pose

docs/python.md has the whole API and its representation choices. Errors in the input (a missing
file, a malformed field, a bad override) raise ratsim.InputError, a ValueError, with the command
line's one-line message.
"""

from ._ratsim import (  # noqa: F401  (the public API)
    CameraInfo,
    Frame,
    FrameResult,
    InputError,
    RangeInfo,
    RatSlam,
    Recording,
    Scenario,
    Simulation,
    StreamInfo,
)
from . import _ratsim
from ._types import Odometry, Pose  # noqa: F401
from ._run import RunResult, run, score  # noqa: F401

__all__ = [
    "CameraInfo", "Frame", "FrameResult", "InputError", "Odometry", "Pose", "RangeInfo", "RatSlam",
    "Recording", "RunResult", "Scenario", "Simulation", "StreamInfo", "load_scenario", "run", "score",
]


def load_scenario(path=None, *, recording=None, world=None, seed=None, duration_s=None,
                  camera=None, wheel_odometry=False, params=None):
    """A scenario, resolved exactly as ``ratsim run`` resolves it.

    path: a scenario file (YAML, docs/scenarios.md); None: the built-in default (Milford et al. 2011's
    quadrotor over the park), or with ``world`` that world's defaults ("park", "suburb", "lab",
    "campus"; only without a path). recording: a `ratsim record` folder instead: its
    scenario.yaml, and ratsim.run() replays its frames (``--replay``; no seed or duration).
    seed: overrides random_seed (``--seed``). duration_s: simulated seconds once under way; clears
    the lap count (``--duration``). camera: the SLAM camera (``slam.camera``).
    wheel_odometry: slam.odometry = wheel (``--wheel-odometry``). params: SLAM parameter
    overrides, ``{"group.field": value}`` (or nested dicts), each like ``--set group.field=value``.

    Raises ratsim.InputError (a ValueError) with the CLI's message for a missing or malformed
    file, an unknown camera, a bad override.
    """
    return _ratsim._load_scenario(path, recording, world, seed, duration_s, camera,
                                  bool(wheel_odometry), params)
