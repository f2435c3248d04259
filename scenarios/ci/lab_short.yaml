# CI: two laps of the lab (~72 m) with the Kinect-like camera, laser, sonar and wheel odometry.
description: "CI: two laps of the lab, RGB-D, laser, sonar"
random_seed: 1
world: {name: lab, seed: 0}
run: {laps: 2}
bounds:
  precision_recall.precision: {min: 0.9}
