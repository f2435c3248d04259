#!/usr/bin/env python3
"""Compares the images of two exported folders (`ratsim export --format folder`) file by file.

    bench/compare_images.py BEFORE_DIR AFTER_DIR [--camera NAME]

For each camera folder present in both, over the frames both hold: the largest and the mean
absolute difference of a colour value (8-bit levels), the share of pixels with any channel
changed, and for depth folders (16-bit PNGs, mm) the same in millimetres. Used to state how far
an option that changes image bytes (docs/benchmarks_sim.md) moves the images from today's.
"""
import argparse
import pathlib
import sys

import cv2
import numpy as np


def compare(a_dir, b_dir):
    names = sorted(p.name for p in a_dir.glob("*.png") if (b_dir / p.name).exists())
    if not names:
        return None
    max_diff, sum_diff, values, changed, pixels = 0, 0.0, 0, 0, 0
    for n in names:
        a = cv2.imread(str(a_dir / n), cv2.IMREAD_UNCHANGED).astype(np.int64)
        b = cv2.imread(str(b_dir / n), cv2.IMREAD_UNCHANGED).astype(np.int64)
        if a.shape != b.shape:
            sys.exit(f"{n}: shapes differ {a.shape} {b.shape}")
        d = np.abs(a - b)
        max_diff = max(max_diff, int(d.max()))
        sum_diff += float(d.sum())
        values += d.size
        per_pixel = d if d.ndim == 2 else d.max(axis=2)
        changed += int(np.count_nonzero(per_pixel))
        pixels += per_pixel.size
    return len(names), max_diff, sum_diff / values, changed / pixels


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", type=pathlib.Path)
    ap.add_argument("after", type=pathlib.Path)
    a = ap.parse_args()
    print("| camera folder | frames | max abs diff | mean abs diff | pixels changed |")
    print("|---|---|---|---|---|")
    for cam in sorted(p for p in a.before.iterdir() if p.is_dir() and (a.after / p.name).is_dir()):
        r = compare(cam, a.after / cam.name)
        if r:
            n, mx, mean, share = r
            print(f"| {cam.name} | {n} | {mx} | {mean:.3f} | {100 * share:.2f} % |")


if __name__ == "__main__":
    main()
