# Seed 001, dataset 1: a car drives the suburb's 2.8 km tour twice (loops and intersections:
# places are revisited within and across laps), windshield camera 62 x 46 deg at 15 fps.
description: "Seed 001 day 1: two laps of the 2.8 km suburban tour"
random_seed: 1
world: {name: suburb, seed: 0, variant: day1}
route: {name: tour}
run: {laps: 2}
slam:
  # Seed 001 swept T_D 0.03-0.07; in the simulated suburb 0.045 merges places 10-25 m apart
  # (precision 0.90 on the CI loop), 0.03 keeps them apart (1.00, recall 0.99).
  params:
    templates: {default_threshold: 0.03}
bounds:
  precision_recall.precision: {min: 0.95}
