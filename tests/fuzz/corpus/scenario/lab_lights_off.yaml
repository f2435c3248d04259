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
bounds:
  frames: {min: 1}
  precision_recall.precision: {min: 0.8}
