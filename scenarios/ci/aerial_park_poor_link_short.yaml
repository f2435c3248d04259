# CI version of aerial_park_poor_link: one loop at another time of day over the poor link, after
# aerial_park_short.
description: "CI: one loop, low sun, interference 2.2, after aerial_park_short"
random_seed: 2
world: {name: park, seed: 0}
run: {laps: 1}
sensors:
  cameras:
    - {name: camera_front}
radio: {enabled: true, interference: 2.2}
events:
  - {kind: sun, target: sun, vector: [0.8, 0.25, -0.45], value: 0.8}
after: aerial_park_short.yaml
# Recall and map bounds from `ratsim reproduce --ci --seeds 1,2,3` (seeds 1, 2, 3 (own 2); docs/reproduction.md):
# recall min = worst seed less 0.03, map RMS max = worst seed plus 15 %, rounded outwards to
# 0.01 / 0.1 m.
bounds:
  precision_recall.precision: {min: 0.9}
  precision_recall.recall: {min: 0.92}
  map.rms_error_m: {max: 4.1}
