# Milford et al. 2011, dataset 2: the same park at another time of day (a low western sun, dimmer
# and from the other side) over a poor radio link (interference 2.2: ~30 % of frames unusable,
# dropped or degraded), flown after dataset 1 into the same map and scored on its own frames only.
description: "Milford et al. 2011, dataset 2: other time of day, ~30 % unusable frames, after dataset 1"
random_seed: 2
world: {name: park, seed: 0}
run: {laps: 3}
radio: {enabled: true, interference: 2.2}
events:
  - {kind: sun, target: sun, vector: [0.8, 0.25, -0.45], value: 0.8}
slam:
  camera: camera_front
after: aerial_park_5loops.yaml
bounds:
  precision_recall.precision: {min: 0.9}
