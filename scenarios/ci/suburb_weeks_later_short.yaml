# CI version of suburb_weeks_later: half a lap of the loop with moved cars and other light, after
# suburb_loop_short.
description: "CI: half a loop weeks later, after suburb_loop_short"
random_seed: 2
world: {name: suburb, seed: 0, variant: weeks_later}
route: {name: loop}
run: {laps: 0.5}
events:
  - {kind: sun, target: sun, vector: [-0.6, 0.5, -0.62], value: 0.9}
after: suburb_loop_short.yaml
slam:
  # Milford & Wyeth 2010 swept T_D 0.03-0.07; in the simulated suburb 0.045 merges places 10-25 m
  # apart (precision 0.90 on the CI loop), 0.03 keeps them apart (1.00, recall 0.99).
  params:
    templates: {default_threshold: 0.03}
# Recall and map bounds from `ratsim reproduce --ci --seeds 1,2,3` (seeds 1, 2, 3 (own 2); docs/reproduction.md):
# recall min = worst seed less 0.03, map RMS max = worst seed plus 15 %, rounded outwards to
# 0.01 / 0.1 m.
bounds:
  precision_recall.precision: {min: 0.9}
  precision_recall.recall: {min: 0.96}
  map.rms_error_m: {max: 10.4}
