# CI version of suburb_day1: one and a half laps of the 728 m loop section.
description: "CI: 1.5 laps of the suburb loop"
random_seed: 1
world: {name: suburb, seed: 0, variant: day1}
route: {name: loop}
run: {laps: 1.5}
bounds:
  precision_recall.precision: {min: 0.95}
  loop_closure.recall: {min: 0.5}
