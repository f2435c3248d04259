# Dataset round trip (tests/scenarios/dataset_round_trip.cmake): two laps of the lab with a small
# RGB-D camera, wheel odometry and 10 % dropped frames, exported and replayed from the export.
description: "Round trip: lab, 2 laps, 160x120 RGB-D, wheel odometry, 10 % drops"
random_seed: 4
world: {name: lab, seed: 0}
run: {laps: 2}
sensors:
  cameras:
    - {name: kinect, width_px: 160, height_px: 120}
events:
  - {kind: frame_fault, target: dropped, value: 0.1}
slam:
  odometry: wheel
  params:
    templates: {default_threshold: 0.04}
