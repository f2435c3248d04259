# CI version of suburb_day1: two laps of the 728 m loop section (whole laps: suburb_weeks_later_short
# starts where this one ends).
description: "CI: two laps of the suburb loop"
random_seed: 1
world: {name: suburb, seed: 0, variant: day1}
route: {name: loop}
run: {laps: 2}
slam:
  # Milford & Wyeth 2010 swept T_D 0.03-0.07; in the simulated suburb 0.045 merges places 10-25 m
  # apart (precision 0.90 on the CI loop), 0.03 keeps them apart (1.00, recall 0.99).
  params:
    templates: {default_threshold: 0.03}
# Recall and map bounds from `ratsim reproduce --ci --seeds 1,2,3` (seeds 1, 2, 3 (own 1); docs/reproduction.md):
# recall min = worst seed less 0.03, map RMS max = worst seed plus 15 %, rounded outwards to
# 0.01 / 0.1 m.
bounds:
  precision_recall.precision: {min: 0.95}
  loop_closure.recall: {min: 0.5}
  precision_recall.recall: {min: 0.96}
  map.rms_error_m: {max: 11}
