# CI: the fusion paper's lights-out experiment cut to three lab laps, the lights off for lap 2,
# fusion on (docs/fusion.md). Checks that the dark lap recalls the lit laps' super templates and
# that the camera's weight falls in the dark while the range sensors keep theirs.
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
# Measured (docs/fusion.md, with the collision boxes visible to the rays): dark recall 0.566 to
# lit-lap templates within 1 m; mean dark weights kinect 0.79, laser 0.89, sonar 0.87, camera 0.08;
# 57 % of dark frames on experiences of the lit laps, 35 lit-dark map links (34 within 1 m), map
# 0.27 m RMS: one map. Without weighting (lab_lights_out_unweighted_short.yaml): 0, 0 %, 1, 4.2 m.
# Recall and map bounds from `ratsim reproduce --ci --seeds 1,2,3` (seeds 1, 2, 3 (own 1); docs/reproduction.md):
# recall min = worst seed less 0.03, map RMS max = worst seed plus 15 %, rounded outwards to
# 0.01 / 0.1 m.
bounds:
  fusion.dark.on_lit_experience: {min: 0.45}
  fusion.cross_lighting.links_correct: {min: 20}
  fusion.dark.frames: {min: 800}
  fusion.dark.mean_weight.camera: {max: 0.2}
  fusion.dark.mean_weight.laser: {min: 0.8}
  fusion.dark.recall: {min: 0.45}
  precision_recall.recall: {min: 0.92}
  map.rms_error_m: {max: 6.4}
