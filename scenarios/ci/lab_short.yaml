# CI: two laps of the lab (~72 m) with the Kinect-like camera, laser, sonar and wheel odometry.
description: "CI: two laps of the lab, RGB-D, laser, sonar"
random_seed: 1
world: {name: lab, seed: 0}
run: {laps: 2}
slam:
  params:
    templates: {default_threshold: 0.04}  # precision 0.97 on this run (0.84 at the aerial 0.06)
# Recall and map bounds from `ratsim reproduce --ci --seeds 1,2,3` (seeds 1, 2, 3 (own 1); docs/reproduction.md):
# recall min = worst seed less 0.03, map RMS max = worst seed plus 15 %, rounded outwards to
# 0.01 / 0.1 m.
# lab_short chose T_D 0.04 on seed 1 (its own); T_D is kept and the bounds take the worst seed
# of all, seed 1 included: from seeds 2 and 3 alone map RMS would be max 1.1 m, below seed 1's
# 1.19 m.
bounds:
  precision_recall.precision: {min: 0.93}
  loop_closure.recall: {min: 0.8}
  precision_recall.recall: {min: 0.96}
  map.rms_error_m: {max: 1.4}
