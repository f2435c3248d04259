# Stress: the lab's lights go out for 30 s mid-run (real darkness: black frames), then come back.
description: "Stress: lights off for 30 s mid-run in the lab"
random_seed: 4
world: {name: lab, seed: 0}
run: {laps: 1.5}
slam:
  odometry: wheel
  params:
    templates: {default_threshold: 0.04}  # lab_short: precision 0.97 (0.84 at the aerial 0.06)
events:
  - {kind: lights_off, start: 40, end: 70}
# Recall and map bounds from `ratsim reproduce --ci --seeds 1,2,3` (seeds 1, 2, 3, 4 (own 4); docs/reproduction.md):
# recall min = worst seed less 0.03, map RMS max = worst seed plus 15 %, rounded outwards to
# 0.01 / 0.1 m.
bounds:
  frames: {min: 1}
  precision_recall.precision: {min: 0.8}
  precision_recall.recall: {min: 0.95}
  map.rms_error_m: {max: 0.8}
