# Stress: half of all camera frames never arrive (the odometry of lost frames is carried on).
description: "Stress: 50 % dropped camera frames in the lab"
random_seed: 3
world: {name: lab, seed: 0}
run: {laps: 1.5}
slam:
  odometry: wheel
  params:
    templates: {default_threshold: 0.04}  # lab_short: precision 0.97 (0.84 at the aerial 0.06)
events:
  - {kind: frame_fault, target: dropped, value: 0.5}
bounds:
  frames: {min: 1}
  precision_recall.precision: {min: 0.8}
