#!/usr/bin/env python3
"""Runs ratsim_sim_bench's speed levers and the default run, and writes the table of docs/benchmarks_sim.md.

    bench/benchmarks_sim_table.py [--bench build/ratsim_sim_bench] [--ratsim build/ratsim] [--write-doc]

One invocation measures every lever off and on on this machine's state:
- BM_SimulationLever (bench/bench_sim.cpp): each world's full sensor set with today's defaults
  (lever 0) and with one lever changed (1: per-pixel work on one thread, the code before; 2:
  per-row noise streams; 3 and 4: smaller fisheye cube faces), --sim-repetitions runs of
  --frames frames each, interleaved at random; a cell is the median frame rate (wall time: the
  levers move work between threads).
- The README's default run (`ratsim run --out DIR`) end to end, --run-repetitions times; a cell is
  the median of timing.json's frames_per_s (world generation included). With --prefetch 0,1 it
  also times the next frame simulated while SLAM works (--prefetch-frames 1), alternated with the
  default (0). Prefetching is off by default: read ahead, the simulation draws both park cameras
  on one thread (two GL contexts beside SLAM crashed inside Mesa, docs/STATUS.md), which made the
  default run slower (docs/benchmarks_sim.md), so it is timed only when asked.

Only ratios from one invocation are worth quoting on a shared machine. --write-doc replaces the
text between the markers in docs/benchmarks_sim.md; without it the table goes to stdout.
bench/benchmarks_table.py --sim runs this too, so one command regenerates both documents.
"""
import argparse
import json
import os
import pathlib
import shutil
import statistics
import subprocess
import sys
import tempfile

BEGIN, END = "<!-- benchmarks_sim_table: begin -->", "<!-- benchmarks_sim_table: end -->"
ROOT = pathlib.Path(__file__).resolve().parent.parent
WORLDS = {0: "park", 2: "lab", 3: "campus"}
SETS = {0: "full aerial set (2 fisheye 240x200, link model)", 2: "full robot set (RGB-D 640x480, laser, 8 sonars)",
        3: "full robot set"}
TARGETS = {0: 60, 2: 100, 3: 100}  # frames/s, issue 16 item 3
DEFAULT_RUN_TARGET = 50
# (label, world, lever off, lever on, same bytes?)
LEVERS = [
    ("per-pixel work on OpenCV's threads (noise, depth read-back)", 0, 1, 0, True),
    ("per-pixel work on OpenCV's threads (noise, depth read-back)", 2, 1, 0, True),
    ("per-pixel work on OpenCV's threads (noise, depth read-back)", 3, 1, 0, True),
    ("per-row noise streams (`noise: {streams: row}`)", 0, 0, 2, False),
    ("per-row noise streams (`noise: {streams: row}`)", 2, 0, 2, False),
    ("per-row noise streams (`noise: {streams: row}`)", 3, 0, 2, False),
    ("fisheye faces 3/4 (`fisheye_face_px: 121`)", 0, 0, 3, False),
    ("fisheye faces 1/2 (`fisheye_face_px: 81`)", 0, 0, 4, False),
]


def run_levers(bench, repetitions, frames):
    cmd = [bench, "--benchmark_filter=BM_SimulationLever/", f"--benchmark_repetitions={repetitions}",
           "--benchmark_enable_random_interleaving=true", "--benchmark_format=json"]
    done = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, RATSIM_BENCH_FRAMES=str(frames)))
    if done.returncode != 0:
        sys.exit(f"{' '.join(cmd)} exited {done.returncode}: {done.stderr.strip()}")
    rates = {}
    for b in json.loads(done.stdout)["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        name = b["run_name"].split("/iterations")[0]  # BM_SimulationLever/world:W/lever:L
        world = int(name.split("world:")[1].split("/")[0])
        lever = int(name.split("lever:")[1])
        factor = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
        rates.setdefault((world, lever), []).append((b["frames_per_s"], b["cpu_time"] * factor))
    return {k: (statistics.median(r for r, _ in v), statistics.median(c for _, c in v)) for k, v in rates.items()}


def run_default(ratsim, repetitions, max_frames, prefetches=(0,)):
    """Median frames_per_s of the default run for each --prefetch-frames value, alternated."""
    rates = {p: [] for p in prefetches}
    work = pathlib.Path(tempfile.mkdtemp(prefix="ratsim_sim_table_"))
    try:
        for _ in range(repetitions):
            for prefetch in prefetches:
                out = work / f"default_{prefetch}"
                cmd = [ratsim, "run", "--quiet", "--force", "--prefetch-frames", str(prefetch), "--out", str(out)]
                if max_frames > 0:
                    cmd += ["--max-frames", str(max_frames)]
                done = subprocess.run(cmd, capture_output=True, text=True)
                if done.returncode != 0:
                    sys.exit(f"{' '.join(cmd)} exited {done.returncode}: {done.stderr.strip()}")
                rates[prefetch].append(json.loads((out / "timing.json").read_text())["frames_per_s"])
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return {k: statistics.median(v) for k, v in rates.items()}


def fmt(v):
    return "-" if v is None else (f"{v:.1f}" if v < 100 else f"{v:.0f}")


def met(v, target):
    if target is None or v is None:
        return "-"
    return "yes" if v >= target else f"no ({v / target:.2f})"


def table(levers, default_run, a):
    lines = [f"Generated by `bench/benchmarks_sim_table.py --write-doc` (or `bench/benchmarks_table.py --sim "
             f"--write-doc`): medians of {a.sim_repetitions} interleaved repetitions of {a.frames} frames each "
             f"(BM_SimulationLever), and of {a.run_repetitions} alternated default runs"
             f"{f' of {a.run_frames} frames' if a.run_frames > 0 else ''}; frames/s.", ""]
    lines += ["| benchmark | off: frames/s | on: frames/s | on/off | CPU ms/frame off / on | same bytes | "
              "target (on) | met? |",
              "|---|---|---|---|---|---|---|---|"]
    for world in WORLDS:
        v = levers.get((world, 0))
        if v is None:
            continue
        lines.append(f"| {WORLDS[world]}, {SETS[world]}, today's defaults | | {fmt(v[0])} | | {v[1]:.1f} | yes | "
                     f">= {TARGETS[world]} | {met(v[0], TARGETS[world])} |")
    if default_run:
        off = default_run[0]
        lines.append(f"| default run end to end (`ratsim run`) | | {fmt(off)} | | | yes | >= {DEFAULT_RUN_TARGET} | "
                     f"{met(off, DEFAULT_RUN_TARGET)} |")
        if 1 in default_run:
            on = default_run[1]
            lines.append(f"| default run, SLAM beside the next frame's simulation (`--prefetch-frames 1`, "
                         f"off by default) | {fmt(off)} | {fmt(on)} | {on / off:.2f} | | yes | "
                         f">= {DEFAULT_RUN_TARGET} | {met(on, DEFAULT_RUN_TARGET)} |")
    for label, world, off_lever, on_lever, same in LEVERS:
        off, on = levers.get((world, off_lever)), levers.get((world, on_lever))
        if off is None or on is None:
            continue
        lines.append(f"| {WORLDS[world]}: {label} | {fmt(off[0])} | {fmt(on[0])} | {on[0] / off[0]:.2f} | "
                     f"{off[1]:.1f} / {on[1]:.1f} | {'yes' if same else 'no'} | >= {TARGETS[world]} | "
                     f"{met(on[0], TARGETS[world])} |")
    lines += ["", f"Load average when the table was made: {load()}."]
    return "\n".join(lines)


def load():
    try:
        return " / ".join(pathlib.Path("/proc/loadavg").read_text().split()[:3]) + " (1 / 5 / 15 min)"
    except OSError:
        return "unknown"


def write_doc(doc, text, begin=BEGIN, end=END):
    """Replaces what lies between the markers begin and end in doc with text."""
    content = doc.read_text()
    if begin not in content or end not in content:
        sys.exit(f"{doc}: markers {begin} / {end} not found")
    head, rest = content.split(begin, 1)
    _, tail = rest.split(end, 1)
    doc.write_text(f"{head}{begin}\n{text}\n{end}{tail}")
    print(f"wrote {doc}")


def add_arguments(ap, standalone=False):
    names = ["--sim-bench", "--bench"] if standalone else ["--sim-bench"]
    ap.add_argument(*names, dest="sim_bench", default=str(ROOT / "build/ratsim_sim_bench"))
    ap.add_argument("--ratsim", default=str(ROOT / "build/ratsim"))
    ap.add_argument("--sim-repetitions", dest="sim_repetitions", type=int, default=5)
    ap.add_argument("--frames", type=int, default=96, help="frames per BM_SimulationLever repetition")
    ap.add_argument("--run-repetitions", type=int, default=2, help="default runs per --prefetch value")
    ap.add_argument("--run-frames", type=int, default=-1, help="stop each default run after N frames (-1: whole)")
    ap.add_argument("--prefetch", default="0",
                    help="--prefetch-frames values of the default run, e.g. 0,1 (default 0: prefetching is off by default)")
    ap.add_argument("--sim-doc", default=str(ROOT / "docs/benchmarks_sim.md"))


def generate(a, write):
    levers = run_levers(a.sim_bench, a.sim_repetitions, a.frames)
    prefetches = tuple(int(v) for v in a.prefetch.split(","))
    if 0 not in prefetches:
        sys.exit("--prefetch must include 0 (the default the target is stated for)")
    default_run = run_default(a.ratsim, a.run_repetitions, a.run_frames, prefetches) if a.run_repetitions > 0 else None
    text = table(levers, default_run, a)
    if write:
        write_doc(pathlib.Path(a.sim_doc), text)
    else:
        print(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(ap, standalone=True)
    ap.add_argument("--write-doc", action="store_true")
    a = ap.parse_args()
    generate(a, a.write_doc)


if __name__ == "__main__":
    main()
