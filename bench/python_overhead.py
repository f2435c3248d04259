#!/usr/bin/env python3
"""What driving ratsim from Python costs, next to the C++ loop on the same frames.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py [--duration 10] [--repeat 3]

On one scenario (default scenarios/ci/lab_short.yaml for 10 s: 100 frames of a 640x480 RGB-D
camera, a laser and a sonar), live and replayed from a recording, each timed best of --repeat:

  - the runner's C++ loop with a trivial C++ system (ratsim.run(s, "_trivial"), the baseline),
  - a Python loop over the frames (for f in ratsim.Simulation(s) / ratsim.Recording(dir)),
  - the runner's loop with a trivial Python system (each frame becomes a Python Frame, one call),
  - RatSLAM in the C++ loop (ratsim.run(s)) and driven from Python (RatSlam.process per frame),

the Python side's own share measured inside the loop (RunResult.python_timing), and the cost of
reading a frame's fields, on frames in memory. Not a test:
docs/python.md quotes its figures. Wall clock: run it on a quiet machine.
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


class Trivial:
    """Recalls the first place forever: no work, only the call (the Python twin of "_trivial")."""

    def process(self, frame):
        return 0 if frame.index else None


def best(repeat, fn):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios/ci/lab_short.yaml"))
    ap.add_argument("--duration", type=float, default=10, help="simulated seconds (default 10)")
    ap.add_argument("--repeat", type=int, default=3, help="timings per figure, the best kept")
    ap.add_argument("--ratsim", default=os.environ.get("RATSIM_EXE", str(ROOT / "build/ratsim")))
    args = ap.parse_args()

    live = ratsim.load_scenario(args.scenario, duration_s=args.duration)
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="ratsim-bench-"))
    try:
        subprocess.run([args.ratsim, "record", args.scenario, "--duration", str(args.duration),
                        "--out", str(tmp / "rec"), "--quiet"], check=True, capture_output=True)
        replay = ratsim.load_scenario(recording=tmp / "rec")
        frames = ratsim.run(live, "_trivial").frames_simulated
        print(f"{live.name}, {args.duration:g} s = {frames} frames, camera {live.camera}, "
              f"best of {args.repeat}\n")
        t = {}
        for label, scenario, stream in [("live", live, lambda: ratsim.Simulation(live)),
                                        ("recording", replay, lambda: ratsim.Recording(tmp / "rec"))]:
            t[label, "c++"] = best(args.repeat, lambda: ratsim.run(scenario, "_trivial"))
            t[label, "iterate"] = best(args.repeat, lambda: sum(f.image is not None for f in stream()))
            t[label, "python"] = best(args.repeat, lambda: ratsim.run(scenario, Trivial()))
            timing = ratsim.run(scenario, Trivial()).python_timing  # measured inside the loop
            t[label, "frame"], t[label, "call"] = timing["frame_s"], timing["process_s"]

        def python_loop():
            slam = ratsim.RatSlam(live)
            return [slam.process(f) for f in ratsim.Simulation(live)]

        t["ratslam", "c++"] = best(args.repeat, lambda: ratsim.run(live))
        t["ratslam", "python"] = best(args.repeat, python_loop)
        fresh = list(ratsim.Recording(tmp / "rec"))  # fields are built on first access: new frames
        start = time.perf_counter()
        for f in fresh:
            f.images, f.depth, f.ranges, f.scans, f.truth, f.odometry, f.imu
        fields_us = 1e6 * (time.perf_counter() - start) / len(fresh)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    def line(what, seconds, base):
        print(f"  {what:62s} {seconds:6.2f} s {1000 * seconds / frames:6.1f} ms/frame  x{seconds / base:.3f}")

    for label in ("live", "recording"):
        base = t[label, "c++"]
        print(f"{label}:")
        line("runner, trivial C++ system (ratsim.run(s, \"_trivial\"))", base, base)
        line(f"Python loop over the frames (for f in {'Simulation' if label == 'live' else 'Recording'})",
             t[label, "iterate"], base)
        line("runner, trivial Python system (ratsim.run(s, Trivial()))", t[label, "python"], base)
        print(f"  inside the loop, per frame: {1e6 * t[label, 'frame'] / frames:.0f} us making the Python "
              f"frame, {1e6 * t[label, 'call'] / frames:.0f} us in the call to process() "
              f"({100 * (t[label, 'frame'] + t[label, 'call']) / base:.1f} % of the C++ loop)")
    base = t["ratslam", "c++"]
    print("RatSLAM (live):")
    line("C++ loop (ratsim.run(s))", base, base)
    line("Python loop, RatSlam.process(frame) per frame", t["ratslam", "python"], base)
    print(f"\nreading a new frame's fields (images, depth, ranges, scans, truth, odometry, imu): "
          f"{fields_us:.0f} us")
    return 0


if __name__ == "__main__":
    sys.exit(main())
