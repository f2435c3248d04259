# Milford et al. 2011, dataset 1: the quadrotor flies five loops (~515 m) over the park at ~3 m/s
# and 3-4 m altitude, forward and backward 170-degree cameras at ~12 fps over a 5.8 GHz link. Every
# lap varies (lateral +-1 m, altitude +-0.5 m, speed +-10 %, heading +-5 deg).
description: "Milford et al. 2011, dataset 1: five loops over the park, two fisheye cameras, radio link"
random_seed: 1
world: {name: park, seed: 0}
run: {laps: 5}
slam:
  camera: camera_front
bounds:
  precision_recall.precision: {min: 0.95}
  loop_closure.recall: {min: 0.5}
