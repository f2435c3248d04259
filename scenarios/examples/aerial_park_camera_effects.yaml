# Example: the CI park flight (scenarios/ci/aerial_park_short.yaml) through a camera with every
# effect of docs/camera_effects.md: a 170-degree lens's shading, 8 ms of motion blur, an
# auto-exposure that lags by half a second, JPEG on board and the analog 5.8 GHz video link.
description: "Example: two park loops, forward fisheye with every camera effect"
random_seed: 1
world: {name: park, seed: 0}
run: {laps: 2}
sensors:
  cameras:
    - name: camera_front
      effects:
        vignetting: {strength: 0.5}
        motion_blur: {exposure_ms: 8, sub_frames: 3}
        auto_exposure: {enabled: true, target_mean: 110, time_constant_s: 0.5, gain_min: 0.25, gain_max: 8}
        jpeg: {quality: 50}
        analog_video: {enabled: true, noise_sigma: 4, chroma_bleed_px: 2, line_jitter_px: 0.7}
