# Seed 001, dataset 2: the same tour weeks later: the parked cars are elsewhere and the sun is
# lower and from another side. Driven after day 1 into the same map, scored on its own frames.
description: "Seed 001 weeks later: moved cars, other light, after day 1"
random_seed: 2
world: {name: suburb, seed: 0, variant: weeks_later}
route: {name: tour}
run: {laps: 1}
events:
  - {kind: sun, target: sun, vector: [-0.6, 0.5, -0.62], value: 0.9}
after: suburb_day1.yaml
slam:
  # Seed 001 swept T_D 0.03-0.07; in the simulated suburb 0.045 merges places 10-25 m apart
  # (precision 0.90 on the CI loop), 0.03 keeps them apart (1.00, recall 0.99).
  params:
    templates: {default_threshold: 0.03}
bounds:
  precision_recall.precision: {min: 0.9}
