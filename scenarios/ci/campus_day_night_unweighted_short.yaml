# CI: campus_day_night_short.yaml with fusion's dynamic weighting off (all weights 1), the
# comparison of the fusion paper's campus experiment: weighted night recall must beat this one's.
# The fusion paper's day/night campus experiment cut to one lit and one dark lap of the 212 m
# indoor-outdoor loop, the robot at 1 m/s and 5 Hz frames (the full scenario: 0.5 m/s, 10 Hz,
# two laps of each), the Kinect at 320x240 (fusion reads it at 12x9 and odometry is the wheels'),
# to keep CI short. Fusion with dynamic weights; lab_lights_out's S.
description: "CI: campus, 1 lap lit then 1 dark, fusion without dynamic weights"
random_seed: 2
world: {name: campus, seed: 2}
route: {speed_m_per_s: 1.0}
sensors:
  frame_rate_hz: 5
  cameras:
    - {name: kinect, width_px: 320, height_px: 240}
run: {laps: 2}
events:
  - {kind: lights_off, start: 1, end: 2, by_lap: true}
slam:
  odometry: wheel
  params:
    fusion: {enabled: true, super_threshold: 0.03, dynamic_weights: false}
# Measured (docs/fusion.md): dark recall 0 (weighted 0.346), no dark frame on a lit-lap experience;
# weights stay 1.
# Recall and map bounds from `ratsim reproduce --ci --seeds 1,2,3` (seeds 1, 2, 3 (own 2); docs/reproduction.md):
# recall min = worst seed less 0.03, map RMS max = worst seed plus 15 %, rounded outwards to
# 0.01 / 0.1 m.
bounds:
  fusion.dark.frames: {min: 900}
  fusion.dark.mean_weight.camera: {min: 0.99}
  fusion.dark.recall: {max: 0.05}
  fusion.dark.on_lit_experience: {max: 0.05}
  precision_recall.recall: {min: 0.79}
  map.rms_error_m: {max: 31.4}
