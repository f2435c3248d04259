# Determinism with every camera effect on (docs/camera_effects.md): 8 s of the lab with a small
# camera, motion blur, vignetting, auto-exposure through a lights-off event, JPEG and the analog
# link. tests/scenarios/CMakeLists.txt runs it twice and compares every output's bytes.
description: "Determinism: lab, 8 s, 160x120 camera with every camera effect"
random_seed: 3
world: {name: lab, seed: 0}
run: {duration_s: 8}
sensors:
  cameras:
    - name: kinect
      width_px: 160
      height_px: 120
      effects:
        vignetting: {strength: 0.6}
        motion_blur: {exposure_ms: 30, sub_frames: 3}
        auto_exposure: {enabled: true, target_mean: 110, time_constant_s: 0.4, gain_min: 0.25, gain_max: 8}
        jpeg: {quality: 40}
        analog_video: {enabled: true, noise_sigma: 4, chroma_bleed_px: 2, line_jitter_px: 0.7}
events:
  - {kind: lights_off, start: 3, end: 5}
slam:
  odometry: wheel
  params:
    templates: {default_threshold: 0.04}
