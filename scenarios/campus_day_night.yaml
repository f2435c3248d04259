# The fusion paper, experiment 2: the mixed indoor-outdoor campus loop (212 m) with the lab robot's
# sensors (Kinect-like RGB-D, laser, sonar ring, wheel odometry): two laps by day, then two in the
# dark. Scenario events have no campus night (street lamps on, docs/worlds.md); `lights_off` is
# full darkness, the harder case for the camera, and the range sensors do not care.
description: "The fusion paper day and night on the campus: 2 laps lit, 2 dark, fusion"
random_seed: 2
world: {name: campus, seed: 2}
run: {laps: 4}
events:
  - {kind: lights_off, start: 2, end: 4, by_lap: true}
slam:
  odometry: wheel
  params:
    # S as measured in the lab (docs/fusion.md, "Lights out in the lab"); the campus's own S and
    # sthresh are not tuned yet (its corridors alias for the range sensors, docs/fusion.md).
    fusion: {enabled: true, super_threshold: 0.03}
# Measured (docs/fusion.md, "Day and night on the campus"): night recall 0.356 to day super
# templates within 1 m (unweighted: see the doc), mean night weights camera 0.08, kinect 0.86,
# laser 0.92, sonar 0.88.
bounds:
  fusion.dark.mean_weight.camera: {max: 0.2}
  fusion.dark.mean_weight.laser: {min: 0.8}
  fusion.dark.recall: {min: 0.25}
