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


def lap_ends(frames_csv, n):
    """(first, last) row of each complete lap from frames.csv's lap column, or None without it."""
    if not frames_csv.exists():
        return None
    with open(frames_csv, newline="") as f:
        r = csv.reader(f)
        header = next(r)
        if "lap" not in header:
            return None
        i = header.index("lap")
        laps = [int(row[i]) for row in r]
    laps = laps[:n]
    out, start = [], 0
    for k in range(1, len(laps)):
        if laps[k] != laps[k - 1]:
            out.append((start, k - 1))
            start = k
    return out  # the last, unfinished lap left out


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
    ap.add_argument("--frames-per-lap", type=int, default=4200,
                    help="lap length when frames.csv has no lap column (the tour at a steady 10 m/s, 15 fps)")
    ap.add_argument("--json", type=pathlib.Path, help="also write the numbers here")
    o = ap.parse_args()
    p = read_profile(o.run / "profile.csv")
    timing = json.loads((o.run / "timing.json").read_text()).get("profile", {})
    n = len(p["frame"])
    out = {"frames": n, "timing_profile": timing}
    print(f"{n} frames; map at the end: "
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
    # Lap by lap, at the same place: memory at each lap's last frame (the simulation's own heap
    # changes along the route, with the scene), and each lap's median CPU time per frame.
    laps = lap_ends(o.run / "frames.csv", n)
    if laps is None:
        laps = [(k * o.frames_per_lap, (k + 1) * o.frames_per_lap - 1) for k in range(n // o.frames_per_lap)]
    rows = []
    for k, (a, b) in enumerate(laps):
        row = {"lap": k + 1, "first_frame": a, "last_frame": b, "templates": int(p["templates"][b]),
               "experiences": int(p["experiences"][b]), "links": int(p["links"][b]),
               "rss_mb": float(p["rss_mb"][b])}
        if "heap_mb" in p:
            row["heap_mb"] = float(p["heap_mb"][b])
        for k2 in ("sim_cpu_ms", "slam_cpu_ms", "match_cpu_ms", "odometry_cpu_ms", "pose_cells_cpu_ms", "map_cpu_ms",
                   "view_prepare_cpu_ms", "wall_ms"):
            if k2 in p:
                row[k2] = float(np.median(p[k2][a:b + 1]))
        if "match_cpu_ms" in p:
            row["slam_rest_cpu_ms"] = float(np.median(p["slam_cpu_ms"][a:b + 1] - p["match_cpu_ms"][a:b + 1]))
        rows.append(row)
    mem["laps"] = rows
    if rows:
        print("lap  frames          templates experiences links  resident_MB heap_MB | median CPU ms: sim slam match "
              "odometry pose_cells map")
        for r in rows:
            print(f"{r['lap']:3d}  {r['first_frame']:6d}-{r['last_frame']:6d}  {r['templates']:8d} {r['experiences']:10d} "
                  f"{r['links']:6d}  {r['rss_mb']:10.2f} {r.get('heap_mb', float('nan')):8.2f} | "
                  + " ".join(f"{r.get(k, float('nan')):.3f}" for k in ("sim_cpu_ms", "slam_cpu_ms", "match_cpu_ms",
                                                                      "odometry_cpu_ms", "pose_cells_cpu_ms",
                                                                      "map_cpu_ms")))
    if len(rows) >= 3 and "heap_mb" in p and timing.get("bytes_per_template") is not None:
        # From the end of lap 1 (start-up done) to the end of the last lap: the heap's growth
        # against what the stated bytes per template, experience and frame predict.
        a, b = rows[0], rows[-1]
        per_frame = timing.get("recorder_bytes_per_frame", 0) + timing.get("runner_bytes_per_frame", 0)
        predicted = ((b["templates"] - a["templates"]) * timing["bytes_per_template"] +
                     (b["experiences"] - a["experiences"]) * timing["bytes_per_experience"] +
                     (b["last_frame"] - a["last_frame"]) * per_frame) / 1e6
        lapfit = {"from_lap": 1, "to_lap": b["lap"], "heap_growth_mb": b["heap_mb"] - a["heap_mb"],
                  "rss_growth_mb": b["rss_mb"] - a["rss_mb"], "predicted_mb": predicted,
                  "frames": b["last_frame"] - a["last_frame"]}
        lapfit["unexplained_bytes_per_frame"] = (lapfit["heap_growth_mb"] - predicted) * 1e6 / lapfit["frames"]
        # The per-frame records live in std::vectors, whose capacity doubles: held bytes are the
        # per-frame bytes times the next power of two of the frame count.
        def held(frames):
            return per_frame * (1 << int(frames).bit_length())
        predicted_capacity = predicted - (b["last_frame"] - a["last_frame"]) * per_frame / 1e6 + \
            (held(b["last_frame"] + 1) - held(a["last_frame"] + 1)) / 1e6
        lapfit["predicted_with_capacity_mb"] = predicted_capacity
        mem["lap_ends"] = lapfit
        print(f"heap from the end of lap 1 to the end of lap {b['lap']}: {lapfit['heap_growth_mb']:+.2f} MB "
              f"(resident {lapfit['rss_growth_mb']:+.2f} MB) over {lapfit['frames']} frames; predicted by the stated "
              f"bytes {predicted:+.2f} MB; unexplained {lapfit['unexplained_bytes_per_frame']:+.1f} B/frame; with the "
              f"per-frame vectors' doubled capacity {predicted_capacity:+.2f} MB")
    if len(rows) >= 3 and "match_cpu_ms" in p:
        # Per-lap medians against the map's size: what the cost per frame grows with.
        t = np.array([r["templates"] for r in rows], float)
        links = np.array([r["links"] for r in rows], float)
        f = np.array([r["last_frame"] for r in rows], float)
        lapcpu = {}
        for k in ("sim_cpu_ms", "slam_cpu_ms", "match_cpu_ms", "slam_rest_cpu_ms", "odometry_cpu_ms",
                  "pose_cells_cpu_ms", "map_cpu_ms", "view_prepare_cpu_ms"):
            y = np.array([r[k] for r in rows])
            c_t, rms_t = fit([t], y)
            c_l, rms_l = fit([links], y)
            c_f, rms_f = fit([f], y)
            lapcpu[k] = {"lap1_ms": float(y[0]), "last_lap_ms": float(y[-1]), "per_1000_templates_ms": c_t[1] * 1e3,
                         "per_1000_links_ms": c_l[1] * 1e3, "per_10000_frames_ms": c_f[1] * 1e4,
                         "rms_templates_ms": rms_t, "rms_links_ms": rms_l}
            print(f"  {k:20s} lap 1 {y[0]:.3f} ms, last lap {y[-1]:.3f} ms; slope {c_t[1] * 1e3:+.4f} ms per 1000 "
                  f"templates, {c_l[1] * 1e3:+.4f} per 1000 links, {c_f[1] * 1e4:+.4f} per 10,000 frames")
        out["cpu_per_lap"] = lapcpu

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
