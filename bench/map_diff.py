#!/usr/bin/env python3
"""Two runs of the same stream compared lap by lap: where their maps differ and how good each is.

    bench/map_diff.py RUN_A RUN_B [--json OUT.json]

RUN_A and RUN_B are `ratsim run` folders of the same scenario and seed that differ only in how the
experience map is relaxed (e.g. experience_map.max_link_updates): the same frames, the same
decisions, the same experiences and links, other map poses. Per lap (frames.csv's lap column):

  - online: the frames' map poses as the run estimated them then (frames.csv map_x_m, map_y_m),
    the RMS and largest distance between the two runs, and each run's lap-local error: the RMS
    distance to the ground truth after the similarity that best maps that lap's estimates onto
    its truth (so the lap's own shape counts, not where earlier false loop closures put it);
  - final: the experiences the lap created, in each run's final map (experience_map.json), the
    RMS and largest distance between the runs.

Then both runs' metrics.json map figures. Needs numpy. Exit 2 if the runs are not of one stream.
"""
import argparse
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np


def read_frames(run):
    cols = ("frame", "lap", "map_x_m", "map_y_m", "gt_x_m", "gt_y_m", "experience_id", "experience_created",
            "template_id")
    with open(run / "frames.csv", newline="") as f:
        r = csv.reader(f)
        header = next(r)
        missing = [c for c in cols if c not in header]
        if missing:
            raise SystemExit(f"{run / 'frames.csv'}: no column {', '.join(missing)}")
        idx = [header.index(c) for c in cols]
        rows = [[row[i] for i in idx] for row in r]
    out = {c: [row[k] for row in rows] for k, c in enumerate(cols)}
    num = lambda v: float(v) if v not in ("", "nan") else math.nan
    return {
        "frame": np.array([int(v) for v in out["frame"]]),
        "lap": np.array([int(v) if v else -1 for v in out["lap"]]),
        "map": np.array([[num(x), num(y)] for x, y in zip(out["map_x_m"], out["map_y_m"])]),
        "gt": np.array([[num(x), num(y)] for x, y in zip(out["gt_x_m"], out["gt_y_m"])]),
        "experience": np.array([int(v) for v in out["experience_id"]]),
        "created": np.array([v == "1" for v in out["experience_created"]]),
        "template": np.array([int(v) for v in out["template_id"]]),
    }


def similarity_rms(src, dst):
    """RMS of dst - (s R src + t) for the least-squares similarity (Umeyama)."""
    ok = np.isfinite(src).all(axis=1) & np.isfinite(dst).all(axis=1)
    src, dst = src[ok], dst[ok]
    if len(src) < 3:
        return math.nan
    ms, md = src.mean(axis=0), dst.mean(axis=0)
    a, b = src - ms, dst - md
    u, d, vt = np.linalg.svd(b.T @ a / len(src))
    s_fix = np.diag([1.0, np.sign(np.linalg.det(u @ vt))])
    rot = u @ s_fix @ vt
    var = (a ** 2).sum() / len(src)
    scale = (d * np.diag(s_fix)).sum() / var if var > 0 else 1.0
    fitted = scale * (a @ rot.T) + md
    return float(np.sqrt(((dst - fitted) ** 2).sum(axis=1).mean()))


def rms_max(d):
    if len(d) == 0:
        return math.nan, math.nan
    return float(np.sqrt((d ** 2).mean())), float(d.max())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_a", type=Path)
    ap.add_argument("run_b", type=Path)
    ap.add_argument("--json", type=Path, help="write the table as JSON here")
    o = ap.parse_args()
    for run in (o.run_a, o.run_b):
        for f in ("frames.csv", "experience_map.json", "metrics.json"):
            if not (run / f).is_file():
                print(f"{run}: not a run folder (no {f})", file=sys.stderr)
                return 2
    a, b = read_frames(o.run_a), read_frames(o.run_b)
    n = min(len(a["frame"]), len(b["frame"]))
    for key in ("frame", "lap", "experience", "template"):
        if len(a[key]) != len(b[key]) or not np.array_equal(a[key], b[key]):
            print(f"{o.run_a} and {o.run_b}: not one stream (frames.csv {key} differs)", file=sys.stderr)
            return 2
    map_a = json.loads((o.run_a / "experience_map.json").read_text())["experiences"]
    map_b = json.loads((o.run_b / "experience_map.json").read_text())["experiences"]
    if len(map_a) != len(map_b):
        print(f"{o.run_a} and {o.run_b}: not one stream (experience counts differ)", file=sys.stderr)
        return 2
    final_a = np.array([[e["x_m"], e["y_m"]] for e in map_a])
    final_b = np.array([[e["x_m"], e["y_m"]] for e in map_b])
    lap_of_experience = np.full(len(map_a), -1)
    lap_of_experience[a["experience"][a["created"]]] = a["lap"][a["created"]]

    rows = []
    for lap in sorted(set(a["lap"][:n].tolist())):
        sel = a["lap"] == lap
        online = np.linalg.norm(a["map"][sel] - b["map"][sel], axis=1)
        final = np.linalg.norm(final_a[lap_of_experience == lap] - final_b[lap_of_experience == lap], axis=1)
        rows.append({
            "lap": lap + 1,
            "frames": int(sel.sum()),
            "online_diff_rms_m": rms_max(online)[0], "online_diff_max_m": rms_max(online)[1],
            "lap_error_a_m": similarity_rms(a["map"][sel], a["gt"][sel]),
            "lap_error_b_m": similarity_rms(b["map"][sel], b["gt"][sel]),
            "experiences": int((lap_of_experience == lap).sum()),
            "final_diff_rms_m": rms_max(final)[0], "final_diff_max_m": rms_max(final)[1],
        })
    metrics = {}
    for name, run in (("a", o.run_a), ("b", o.run_b)):
        m = json.loads((run / "metrics.json").read_text()).get("map") or {}
        metrics[name] = {k: m.get(k) for k in ("rms_error_m", "link_correct_share", "loop_correct_share")}

    print(f"A {o.run_a}\nB {o.run_b}")
    print("| lap | frames | online A-B RMS m | online A-B max m | lap error A m | lap error B m | "
          "experiences made | final A-B RMS m | final A-B max m |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['lap']} | {r['frames']:,} | {r['online_diff_rms_m']:.3f} | {r['online_diff_max_m']:.3f} | "
              f"{r['lap_error_a_m']:.2f} | {r['lap_error_b_m']:.2f} | {r['experiences']:,} | "
              f"{r['final_diff_rms_m']:.3f} | {r['final_diff_max_m']:.3f} |")
    for name in ("a", "b"):
        m = metrics[name]
        print(f"{name.upper()}: map RMS {m['rms_error_m']:.2f} m, links correct {m['link_correct_share']:.4f}, "
              f"loop links correct {m['loop_correct_share']:.4f}")
    if o.json:
        o.json.write_text(json.dumps({"laps": rows, "metrics": metrics}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
