# CI: the lights-out run of lab_lights_out_short.yaml with fusion's dynamic weighting off (every
# sensor weight 1, the fusion paper's comparison, Fig. 10/12): the black camera then keeps every
# dark frame's super template away from the lit laps', so the dark lap learns its own (recall of lit
# templates near 0, the paper's result) and runs on experiences of its own: two maps, not one.
description: "CI: 3 lab laps, lights off for lap 2, fusion without dynamic weights"
random_seed: 1
world: {name: lab, seed: 0}
run: {laps: 3}
events:
  - {kind: lights_off, start: 2, end: 3, by_lap: true}
slam:
  odometry: wheel
  params:
    fusion: {enabled: true, super_threshold: 0.03, dynamic_weights: false}
# Measured (docs/fusion.md): dark recall 0 (weighted: 0.566), no dark frame on a lit lap's
# experience (weighted: 0.570), map 4.2 m RMS (weighted: 0.27 m); weights stay 1.
# Recall and map bounds from `ratsim reproduce --ci --seeds 1,2,3` (seeds 1, 2, 3 (own 1); docs/reproduction.md):
# recall min = worst seed less 0.03, map RMS max = worst seed plus 15 %, rounded outwards to
# 0.01 / 0.1 m.
bounds:
  fusion.dark.on_lit_experience: {max: 0.05}
  fusion.dark.frames: {min: 800}
  fusion.dark.mean_weight.camera: {min: 0.99}
  fusion.dark.recall: {max: 0.05}
  precision_recall.recall: {min: 0.9}
  map.rms_error_m: {max: 6.6}
