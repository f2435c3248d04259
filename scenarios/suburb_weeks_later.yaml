# Milford & Wyeth 2010, dataset 2: the same tour weeks later: the parked cars are elsewhere and the
# sun is lower and from another side. Driven after day 1 into the same map, scored on its own
# frames.
description: "Milford & Wyeth 2010 weeks later: moved cars, other light, after day 1"
random_seed: 2
world: {name: suburb, seed: 0, variant: weeks_later}
route: {name: tour}
run: {laps: 1}
events:
  - {kind: sun, target: sun, vector: [-0.6, 0.5, -0.62], value: 0.9}
after: suburb_day1.yaml
slam:
  # Day 1's T_D (suburb_day1.yaml). Measured (docs/reproduction.md): precision 0.983 / recall
  # 0.883 with expectation, 0.978 / 0.677 without.
  params:
    templates: {default_threshold: 0.02}
bounds:
  precision_recall.precision: {min: 0.9}
