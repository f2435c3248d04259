# Seed 002, experiment 2: the mixed indoor-outdoor campus loop (212 m) with the lab robot's
# sensors (Kinect-like RGB-D, laser, sonar ring, wheel odometry): two laps by day, then two in the
# dark. Scenario events have no campus night (street lamps on, docs/worlds.md); `lights_off` is
# full darkness, the harder case for the camera, and the range sensors do not care.
description: "Seed 002 day and night on the campus: 2 laps lit, 2 dark, fusion"
random_seed: 2
world: {name: campus, seed: 2}
run: {laps: 4}
events:
  - {kind: lights_off, start: 2, end: 4, by_lap: true}
slam:
  odometry: wheel
  params:
    # S as measured in the lab (docs/fusion.md, "Lights out in the lab"); not yet measured here.
    fusion: {enabled: true, super_threshold: 0.03}
