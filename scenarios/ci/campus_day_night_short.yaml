# CI: the fusion paper's day/night campus experiment cut to one lit and one dark lap of the 212 m
# indoor-outdoor loop, the robot at 1 m/s and 5 Hz frames (the full scenario: 0.5 m/s, 10 Hz,
# two laps of each), the Kinect at 320x240 (fusion reads it at 12x9 and odometry is the wheels'),
# to keep CI short. Fusion with dynamic weights; lab_lights_out's S.
description: "CI: campus, 1 lap lit then 1 dark, fusion"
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
    fusion: {enabled: true, super_threshold: 0.03}
# Measured (docs/fusion.md): dark recall 0.346 to lit-lap super templates within 1 m (unweighted:
# 0), mean dark weights camera 0.08, kinect 0.69, laser 0.97, sonar 0.89; 41 % of dark frames on
# lit-lap experiences (at 640x480: 0.368, 49 %). 55 s on the loaded 2-core machine.
# Recall and map bounds from `ratsim reproduce --ci --seeds 1,2,3` (seeds 1, 2, 3 (own 2); docs/reproduction.md):
# recall min = worst seed less 0.03, map RMS max = worst seed plus 15 %, rounded outwards to
# 0.01 / 0.1 m.
bounds:
  fusion.dark.frames: {min: 900}
  fusion.dark.mean_weight.camera: {max: 0.2}
  fusion.dark.mean_weight.laser: {min: 0.8}
  fusion.dark.recall: {min: 0.25}
  fusion.dark.on_lit_experience: {min: 0.3}
  precision_recall.recall: {min: 0.82}
  map.rms_error_m: {max: 34.7}
