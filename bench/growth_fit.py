#!/usr/bin/env python3
"""Growth with the work: what a long run's memory and per-frame cost grow with (docs/benchmarks.md).

    bench/growth_fit.py RUN_FOLDER [--skip-frames N] [--frames-per-lap N] [--json OUT.json]

Reads RUN_FOLDER/profile.csv and timing.json (`ratsim run ... --profile`) and prints:

- memory: resident set size and heap in use, each fitted as a + b_t * templates + b_e * experiences
  + b_f * frames (least squares over the frames after --skip-frames, start-up done), next to the
  heap bytes the map states in timing.json; and the resident memory of the first and last lap at
  the same frame of the lap, with the map's size then;
- per-frame CPU time (the columns the CPU split added): medians of windows of 1 % of the frames,
  each stage fitted against the number of templates, experiences and frames, so a slope says what
  the stage's cost grows with.

Per-frame CPU times are medians of windows, so other load on a shared machine (which stretches a
few frames) moves the fits little; CPU time, unlike wall time, does not count time spent waiting
for a core.
"""
import argparse
import csv
import json
import pathlib
import sys

import numpy as np


def read_profile(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{path}: no frames")
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def windowed_median(y, window):
    n = len(y) // window
    return np.median(y[: n * window].reshape(n, window), axis=1)


def fit(columns, y):
    """Least squares y = c0 + sum c_i * column_i; returns the coefficients and the residual RMS."""
    a = np.column_stack([np.ones(len(y))] + columns)
    c, *_ = np.linalg.lstsq(a, y, rcond=None)
    return c, float(np.sqrt(np.mean((a @ c - y) ** 2)))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", type=pathlib.Path)
    ap.add_argument("--skip-frames", type=int, default=4200, help="start-up frames left out of the memory fit")
    ap.add_argument("--frames-per-lap", type=int, default=4200, help="the suburb tour at 10 m/s and 15 fps")
    ap.add_argument("--json", type=pathlib.Path, help="also write the numbers here")
    o = ap.parse_args()
    p = read_profile(o.run / "profile.csv")
    timing = json.loads((o.run / "timing.json").read_text()).get("profile", {})
    n = len(p["frame"])
    out = {"frames": n, "laps": n / o.frames_per_lap, "timing_profile": timing}
    print(f"{n} frames ({n / o.frames_per_lap:.2f} laps of {o.frames_per_lap} frames); map at the end: "
          f"{int(p['templates'][-1])} templates, {int(p['experiences'][-1])} experiences, {int(p['links'][-1])} links")

    # Memory: bytes per template, experience and frame, of the resident set and (where profile.csv
    # has it) of the heap in use, which free pages left resident by start-up do not hide.
    s = slice(min(o.skip_frames, n // 2), n)
    cols = [p["templates"][s], p["experiences"][s], p["frame"][s]]
    mem = {"fit_from_frame": int(p["frame"][s][0]), "rss_first_mb": float(p["rss_mb"][0]),
           "rss_peak_mb": float(p["rss_mb"].max()), "rss_at_fit_start_mb": float(p["rss_mb"][s][0])}
    for key in ("rss_mb", "heap_mb"):
        if key not in p:
            continue
        c, rms = fit(cols, p[key][s] * 1e6)
        mem[key] = {"intercept_mb": c[0] / 1e6, "bytes_per_template": c[1], "bytes_per_experience": c[2],
                    "bytes_per_frame": c[3], "residual_rms_mb": rms / 1e6, "first_mb": float(p[key][0]),
                    "at_fit_start_mb": float(p[key][s][0]), "last_mb": float(p[key][-1])}
    # Stated heap bytes of the map at the end (timing.json) and what they predict for the growth.
    if timing.get("bytes_per_template") is not None:
        mem["stated_bytes_per_template"] = timing["bytes_per_template"]
        mem["stated_bytes_per_experience"] = timing["bytes_per_experience"]
        grown_t = p["templates"][-1] - p["templates"][s][0]
        grown_e = p["experiences"][-1] - p["experiences"][s][0]
        grown_f = p["frame"][-1] - p["frame"][s][0]
        mem["stated_growth_mb"] = (grown_t * timing["bytes_per_template"] + grown_e * timing["bytes_per_experience"] +
                                   grown_f * timing.get("recorder_bytes_per_frame", 0) +
                                   grown_f * timing.get("runner_bytes_per_frame", 0)) / 1e6
        mem["measured_growth_mb"] = float(p["rss_mb"][-1] - p["rss_mb"][s][0])
        if "heap_mb" in p:
            mem["measured_heap_growth_mb"] = float(p["heap_mb"][-1] - p["heap_mb"][s][0])
    out["memory"] = mem
    print(f"memory: resident {mem['rss_first_mb']:.1f} MB at frame 0, {mem['rss_at_fit_start_mb']:.1f} MB at frame "
          f"{mem['fit_from_frame']}, peak {mem['rss_peak_mb']:.1f} MB")
    for key in ("rss_mb", "heap_mb"):
        if key in mem:
            m = mem[key]
            print(f"  {key}: {m['first_mb']:.2f} MB at frame 0, {m['at_fit_start_mb']:.2f} at frame "
                  f"{mem['fit_from_frame']}, {m['last_mb']:.2f} at the end; fit {m['intercept_mb']:.2f} MB + "
                  f"{m['bytes_per_template']:.0f} B/template + {m['bytes_per_experience']:.0f} B/experience + "
                  f"{m['bytes_per_frame']:.1f} B/frame (residual {m['residual_rms_mb']:.3f} MB RMS)")
    if "stated_growth_mb" in mem:
        print(f"  timing.json: {timing['bytes_per_template']:.0f} B/template, {timing['bytes_per_experience']:.0f} "
              f"B/experience (heap), {timing.get('recorder_bytes_per_frame', 0)} + "
              f"{timing.get('runner_bytes_per_frame', 0)} B/frame (recorder + runner): growth "
              f"{mem['stated_growth_mb']:.2f} MB stated; measured {mem['measured_growth_mb']:.2f} MB resident, "
              f"{mem.get('measured_heap_growth_mb', float('nan')):.2f} MB heap")
    # The first and the last full lap at the same frame of the lap.
    lap = o.frames_per_lap
    laps = n // lap
    if laps >= 2:
        rows = []
        for k in (0, laps - 1):
            i = k * lap + lap - 1
            rows.append({"lap": k + 1, "frame": int(p["frame"][i]), "rss_mb": float(p["rss_mb"][i]),
                         "heap_mb": float(p["heap_mb"][i]) if "heap_mb" in p else None,
                         "templates": int(p["templates"][i]), "experiences": int(p["experiences"][i])})
            print(f"  end of lap {k + 1}: {rows[-1]['rss_mb']:.1f} MB resident, heap {rows[-1]['heap_mb']} MB, with "
                  f"{rows[-1]['templates']} templates, {rows[-1]['experiences']} experiences")
        mem["laps"] = rows

    # Per-frame CPU time: what each part grows with.
    if "match_cpu_ms" not in p:
        print("no CPU columns in profile.csv (written before they existed)")
    else:
        window = max(1, n // 100)
        med = {k: windowed_median(p[k], window) for k in p}
        med["slam_rest_cpu_ms"] = windowed_median(p["slam_cpu_ms"] - p["match_cpu_ms"], window)
        med["record_cpu_ms"] = windowed_median(p["cpu_ms"] - p["sim_cpu_ms"] - p["slam_cpu_ms"], window)
        t, e, f = med["templates"], med["experiences"], med["frame"]
        cpu = {"window_frames": window}
        print(f"per-frame CPU time, medians of {len(t)} windows of {window} frames; first window -> last window:")
        for k in ("cpu_ms", "sim_cpu_ms", "slam_cpu_ms", "view_prepare_cpu_ms", "match_cpu_ms", "odometry_cpu_ms",
                  "pose_cells_cpu_ms", "map_cpu_ms", "slam_rest_cpu_ms", "record_cpu_ms"):
            y = med[k]
            (c_t, rms_t) = fit([t], y)
            (c_f, rms_f) = fit([f], y)
            (c_e, rms_e) = fit([e], y)
            cpu[k] = {"first_ms": float(y[0]), "last_ms": float(y[-1]), "median_ms": float(np.median(y)),
                      "per_1000_templates_ms": c_t[1] * 1e3, "per_1000_experiences_ms": c_e[1] * 1e3,
                      "per_10000_frames_ms": c_f[1] * 1e4, "rms_vs_templates_ms": rms_t,
                      "rms_vs_experiences_ms": rms_e, "rms_vs_frames_ms": rms_f}
            print(f"  {k:22s} {y[0]:7.3f} -> {y[-1]:7.3f} ms (median {np.median(y):7.3f}); slope "
                  f"{c_t[1] * 1e3:+.4f} ms per 1000 templates, {c_e[1] * 1e3:+.4f} per 1000 experiences, "
                  f"{c_f[1] * 1e4:+.4f} per 10,000 frames")
        out["cpu"] = cpu
    if o.json:
        o.json.write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
