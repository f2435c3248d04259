# CI version of aerial_park_5loops: two loops (~206 m), the forward camera only.
description: "CI: two loops over the park, forward fisheye"
random_seed: 1
world: {name: park, seed: 0}
run: {laps: 2}
sensors:
  cameras:
    - {name: camera_front}
bounds:
  precision_recall.precision: {min: 0.95}
  loop_closure.recall: {min: 0.5}
  map.rms_error_m: {max: 15}
