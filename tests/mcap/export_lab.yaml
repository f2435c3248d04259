# MCAP interop test (run_mcap_test.cmake): 8 s of the lab exported with --format mcap. A small
# RGB-D camera, laser, sonar, IMU at 100 Hz, 10 % dropped frames and the lights off from 3 to 5 s,
# so every topic and a few events are in the file.
description: "MCAP export: 8 s of the lab, 160x120 RGB-D, laser, sonar, IMU, drops, lights off"
random_seed: 3
world: {name: lab, seed: 0}
run: {duration_s: 8}
sensors:
  cameras:
    - {name: kinect, width_px: 160, height_px: 120}
  imu: {rate_hz: 100}
events:
  - {kind: frame_fault, target: dropped, value: 0.1}
  - {kind: lights_off, start: 3, end: 5}
