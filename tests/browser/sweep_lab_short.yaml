# The browser test's sweep: scenarios/ci/lab_short.yaml cut to 20 s once under way, so that
# recording it and replaying two trials stays within seconds (`ratsim sweep` has no --duration).
name: sweep_lab_short
description: "Browser test: 20 s of the lab, RGB-D, laser, sonar"
random_seed: 1
world: {name: lab, seed: 0}
run: {laps: 2, duration_s: 20}
slam:
  params:
    templates: {default_threshold: 0.04}
