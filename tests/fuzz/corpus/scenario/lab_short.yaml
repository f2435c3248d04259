# CI: two laps of the lab (~72 m) with the Kinect-like camera, laser, sonar and wheel odometry.
description: "CI: two laps of the lab, RGB-D, laser, sonar"
random_seed: 1
world: {name: lab, seed: 0}
run: {laps: 2}
slam:
  params:
    templates: {default_threshold: 0.04}  # precision 0.97 on this run (0.84 at the aerial 0.06)
bounds:
  precision_recall.precision: {min: 0.93}
  loop_closure.recall: {min: 0.8}
  map.rms_error_m: {max: 3}
