# Stress: the camera delivers nothing for 15 s, the laser for 30 s and the sonar for the whole
# second lap; slam carries the odometry over the camera's silence.
description: "Stress: silent camera, laser and sonar in the lab"
random_seed: 6
world: {name: lab, seed: 0}
run: {laps: 1.5}
slam:
  odometry: wheel
  params:
    templates: {default_threshold: 0.04}  # lab_short: precision 0.97 (0.84 at the aerial 0.06)
events:
  - {kind: silent, target: kinect, start: 30, end: 45}
  - {kind: silent, target: laser, start: 20, end: 50}
  - {kind: silent, target: sonar, start: 1, end: 2, by_lap: true}
# Recall and map bounds from `ratsim reproduce --ci --seeds 1,2,3` (seeds 1, 2, 3, 6 (own 6); docs/reproduction.md):
# recall min = worst seed less 0.03, map RMS max = worst seed plus 15 %, rounded outwards to
# 0.01 / 0.1 m.
bounds:
  frames: {min: 1}
  precision_recall.precision: {min: 0.8}
  precision_recall.recall: {min: 0.96}
  map.rms_error_m: {max: 1.4}
