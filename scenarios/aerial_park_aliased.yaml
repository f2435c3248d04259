# Milford et al. 2011, dataset 1, in a park as aliased as theirs (docs/aliased_park.md): variant
# "aliased" (one grass tile repeated, identical trees on a 5 x 6 m grid, identical buildings),
# five loops at the paper's ~3 m/s and 3 m altitude, and the forward fisheye through the camera
# effects of a small analog FPV camera: lens shading, JPEG on board, the analog 5.8 GHz link.
description: "Milford et al. 2011, dataset 1, aliased park: five loops, poor analog camera"
random_seed: 1
world: {name: park, variant: aliased, seed: 0}
run: {laps: 5}
sensors:
  cameras:
    - name: camera_front
      effects:
        vignetting: {strength: 0.6}
        jpeg: {quality: 30}
        analog_video: {enabled: true, noise_sigma: 6, chroma_bleed_px: 2, line_jitter_px: 1.0}
slam:
  camera: camera_front
  params:
    templates: {default_threshold: 0.045}  # as in ci/aerial_park_aliased_short.yaml
