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
bounds:
  precision_recall.precision: {min: 0.9}
