# CI version of aerial_park_aliased (docs/aliased_park.md): two loops over the aliased park, the
# forward fisheye through the same poor analog camera.
description: "CI: two loops over the aliased park, forward fisheye, poor analog camera"
random_seed: 1
world: {name: park, variant: aliased, seed: 0}
run: {laps: 2}
sensors:
  cameras:
    - name: camera_front
      effects:
        vignetting: {strength: 0.6}
        jpeg: {quality: 30}
        analog_video: {enabled: true, noise_sigma: 6, chroma_bleed_px: 2, line_jitter_px: 1.0}
slam:
  params:
    # Expectation's operating point in this park (docs/aliased_park.md): the default 0.06 is past
    # the T_D at which its chains run away (precision 0.45-0.65 over seeds 1-3).
    templates: {default_threshold: 0.045}
# Bounds from `ratsim reproduce --ci --seeds 1,2,3` (own 1; docs/aliased_park.md): precision, recall
# and loop-closure recall min = worst seed less 0.03, map RMS max = worst seed plus 15 %, rounded
# outwards to 0.01 / 0.1 m. Seed 2's map is broken (12.5 m RMS), so the map bound is loose.
bounds:
  precision_recall.precision: {min: 0.89}
  precision_recall.recall: {min: 0.84}
  loop_closure.recall: {min: 0.44}
  map.rms_error_m: {max: 14.4}
