# Stress: interference snow on a fifth of the frames, tearing and frozen frames, and two seconds
# of black frames every lap (dimmed to nothing).
description: "Stress: snow, tearing, frozen and black frames in the lab"
random_seed: 5
world: {name: lab, seed: 0}
run: {laps: 1.5}
slam:
  odometry: wheel
  params:
    templates: {default_threshold: 0.04}  # lab_short: precision 0.97 (0.84 at the aerial 0.06)
events:
  - {kind: frame_fault, target: snow, value: 0.2}
  - {kind: frame_fault, target: tearing, value: 0.05}
  - {kind: frame_fault, target: frozen, value: 0.05}
  - {kind: lights_off, start: 20, end: 22}
  - {kind: lights_off, start: 110, end: 112}
# Recall and map bounds from `ratsim reproduce --ci --seeds 1,2,3` (seeds 1, 2, 3, 5 (own 5); docs/reproduction.md):
# recall min = worst seed less 0.03, map RMS max = worst seed plus 15 %, rounded outwards to
# 0.01 / 0.1 m. Precision, which the noise frames pull down, the same way (seed 2: 0.781).
bounds:
  frames: {min: 1}
  precision_recall.precision: {min: 0.75}
  precision_recall.recall: {min: 0.96}
  map.rms_error_m: {max: 6.3}
