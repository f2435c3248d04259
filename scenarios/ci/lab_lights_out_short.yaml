# CI: seed 002's lights-out experiment cut to three lab laps, the lights off for lap 2, fusion on
# (docs/fusion.md). Checks that the dark lap recalls the lit laps' super templates and that the
# camera's weight falls in the dark while the range sensors keep theirs.
description: "CI: 3 lab laps, lights off for lap 2, multi-sensor fusion"
random_seed: 1
world: {name: lab, seed: 0}
run: {laps: 3}
events:
  - {kind: lights_off, start: 2, end: 3, by_lap: true}
slam:
  odometry: wheel
  params:
    # S: the paper's 0.07 lets a super template cover ~3 m of the lab (37 in three laps); 0.03
    # measured best for dark-lap recall (docs/fusion.md, "Lights out in the lab").
    fusion: {enabled: true, super_threshold: 0.03}
# Measured (docs/fusion.md): dark recall 0.026, mean dark weights kinect 0.12, laser 1.00, sonar
# 1.00, camera 0.08 as the lab is on main, where the range sensors see nothing (invisible
# collision boxes are skipped by ray casts); with the world fixed 0.566 and 0.79 / 0.89 / 0.87 /
# 0.08. Raise fusion.dark.recall to {min: 0.45} once the world is fixed.
bounds:
  fusion.dark.frames: {min: 800}
  fusion.dark.mean_weight.camera: {max: 0.2}
  fusion.dark.mean_weight.laser: {min: 0.8}
  fusion.dark.recall: {min: 0.01}
