# Milford & Wyeth 2010, dataset 1: a car drives the suburb's 2.8 km tour twice (loops and
# intersections: places are revisited within and across laps), windshield camera 62 x 46 deg at 15
# fps.
description: "Milford & Wyeth 2010 day 1: two laps of the 2.8 km suburban tour"
random_seed: 1
world: {name: suburb, seed: 0, variant: day1}
route: {name: tour}
run: {laps: 2}
slam:
  # Milford & Wyeth 2010 swept T_D 0.01-0.15 (best at 0.045); the simulated suburb's 32x32 templates
  # differ less, so its sweep (docs/reproduction.md) peaks lower: at 0.02 precision 0.968 / recall
  # 0.999 with expectation, at 0.03 precision falls to 0.928.
  params:
    templates: {default_threshold: 0.02}
bounds:
  precision_recall.precision: {min: 0.95}
