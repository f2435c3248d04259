# Dataset round trips (tests/scenarios/round_trip.cmake): two laps of the lab with a small RGB-D
# camera and 10 % dropped frames, run live with visual odometry and with --wheel-odometry, exported
# in every format and replayed from each export.
description: "Round trip: lab, 2 laps, 160x120 RGB-D, 10 % drops"
random_seed: 4
world: {name: lab, seed: 0}
run: {laps: 2}
sensors:
  cameras:
    - {name: kinect, width_px: 160, height_px: 120}
events:
  - {kind: frame_fault, target: dropped, value: 0.1}
slam:
  params:
    templates: {default_threshold: 0.04}
