# The fusion paper, experiment 1: five laps of the lab with the Kinect-like RGB-D camera, the laser,
# the sonar ring and wheel odometry; the lights are on for laps 0-1 and off for laps 2-4.
# Multi-sensor fusion with dynamic weights (docs/fusion.md): the camera's weight should fall in the
# dark while the depth, laser and sonar keep recognising the lit laps' places. fusion.csv holds the
# weights (plots/fusion_weights.png, the paper's Fig. 9).
description: "The fusion paper lights out: 5 lab laps, lights off for laps 2-4, fusion"
random_seed: 1
world: {name: lab, seed: 0}
run: {laps: 5}
events:
  - {kind: lights_off, start: 2, end: 5, by_lap: true}
slam:
  odometry: wheel
  params:
    # S: the paper's 0.07 lets a super template cover ~3 m of the lab (37 in three laps); 0.03
    # measured best for dark-lap recall (docs/fusion.md, "Lights out in the lab").
    fusion: {enabled: true, super_threshold: 0.03}
# Measured (docs/fusion.md): dark recall 0.576 to lit-lap super templates within 1 m, mean dark
# weights kinect 0.85, laser 0.95, sonar 0.88, camera 0.09; precision 0.931.
bounds:
  fusion.dark.mean_weight.camera: {max: 0.2}
  fusion.dark.mean_weight.laser: {min: 0.8}
  fusion.dark.recall: {min: 0.45}
