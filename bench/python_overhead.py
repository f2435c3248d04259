#!/usr/bin/env python3
"""What driving ratsim from Python costs, next to the C++ loop on the same frames.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py [--duration 10]

Times, on one scenario (default scenarios/ci/lab_short.yaml, 10 s = 100 frames of a 640x480
RGB-D camera, a laser and a sonar): the stream alone (`ratsim record`, C++; a Python loop over
ratsim.Simulation), RatSLAM on it (`ratsim run`, C++; ratsim.run() with the built-in system, the
C++ loop started from Python; a Python loop calling RatSlam.process per frame), and a trivial
Python system in the runner's loop. Also the cost per frame of the Python side alone, on frames
in memory. Not a test: docs/python.md quotes its figures. Wall-clock, so run it on a quiet machine.
"""

import argparse
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

import ratsim

ROOT = pathlib.Path(__file__).resolve().parents[1]


def timed(fn):
    start = time.perf_counter()
    result = fn()
    return time.perf_counter() - start, result


class Trivial:
    """Recalls the first place forever: no work, only the call."""

    def process(self, frame):
        return 0 if frame.index else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios/ci/lab_short.yaml"))
    ap.add_argument("--duration", type=float, default=10, help="simulated seconds (default 10)")
    ap.add_argument("--ratsim", default=os.environ.get("RATSIM_EXE", str(ROOT / "build/ratsim")))
    args = ap.parse_args()

    scenario = ratsim.load_scenario(args.scenario, duration_s=args.duration)
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="ratsim-bench-"))
    rows = []

    def row(what, seconds, frames):
        rows.append((what, seconds, frames))
        print(f"  {what:58s} {seconds:7.2f} s  {1000 * seconds / frames:7.1f} ms/frame", flush=True)

    def cli(*a):
        subprocess.run([args.ratsim, *map(str, a)], check=True, capture_output=True)

    print(f"{scenario.name}, {args.duration:g} s, camera {scenario.camera}", flush=True)
    try:
        # The stream alone.
        t, _ = timed(lambda: cli("record", args.scenario, "--duration", args.duration,
                                 "--out", tmp / "rec", "--quiet"))
        sim = ratsim.Simulation(scenario)
        t_iter, n = timed(lambda: sum(f.image is not None for f in sim))
        frames = sim.frames
        del sim
        row("stream: ratsim record (C++, simulate + write the log)", t, frames)
        row("stream: for f in ratsim.Simulation(s) (Python)", t_iter, frames)

        # RatSLAM on it.
        t_cli, _ = timed(lambda: cli("run", args.scenario, "--duration", args.duration, "--out", tmp / "run", "--quiet"))
        t_run, built_in = timed(lambda: ratsim.run(scenario))

        def python_loop():
            slam = ratsim.RatSlam(scenario)
            return [slam.process(f) for f in ratsim.Simulation(scenario)]

        t_loop, results = timed(python_loop)
        assert [r.template_id for r in results if r] == list(built_in.records["place_id"])
        row("RatSLAM: ratsim run (C++ loop, run folder)", t_cli, frames)
        row("RatSLAM: ratsim.run(s) (C++ loop from Python, no files)", t_run, frames)
        row("RatSLAM: Python loop, RatSlam.process(frame) per frame", t_loop, frames)

        # A trivial Python system in the runner's loop.
        t_trivial, _ = timed(lambda: ratsim.run(scenario, Trivial()))
        row("trivial Python system: ratsim.run(s, Trivial())", t_trivial, frames)

        # The Python side alone, on frames in memory (no simulation in the timing).
        fresh = list(ratsim.Recording(tmp / "rec"))  # fields are built on first access: time new frames
        t_touch, _ = timed(lambda: [(f.images, f.depth, f.ranges, f.truth, f.odometry, f.imu) for f in fresh])
        t_read, _ = timed(lambda: sum(1 for _ in ratsim.Recording(tmp / "rec")))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    print()
    print(f"Python loop over RatSlam.process / ratsim.run(s): {t_loop / t_run:.3f}")
    print(f"Python loop over Simulation / ratsim record:       {t_iter / rows[0][1]:.3f}")
    print(f"Python system call, per frame (trivial run minus Python iteration): "
          f"{1000 * (t_trivial - t_iter) / frames:.2f} ms")
    print(f"Frame fields (images, depth, ranges, truth, odometry, imu) on a new frame: "
          f"{1e6 * t_touch / len(fresh):.0f} us per frame")
    print(f"Recording playback (PNG and depth decoding): {1000 * t_read / len(fresh):.1f} ms per frame")
    return 0


if __name__ == "__main__":
    sys.exit(main())
