# CI version of aerial_park_5loops: two loops (~206 m), the forward camera only.
description: "CI: two loops over the park, forward fisheye"
random_seed: 1
world: {name: park, seed: 0}
run: {laps: 2}
sensors:
  cameras:
    - {name: camera_front}
# Recall and map bounds from `ratsim reproduce --ci --seeds 1,2,3` (seeds 1, 2, 3 (own 1); docs/reproduction.md):
# recall min = worst seed less 0.03, map RMS max = worst seed plus 15 %, rounded outwards to
# 0.01 / 0.1 m.
bounds:
  precision_recall.precision: {min: 0.95}
  loop_closure.recall: {min: 0.5}
  precision_recall.recall: {min: 0.9}
  map.rms_error_m: {max: 4.3}
