"""A home-made place recogniser in ratsim's loop, scored beside RatSLAM on the same frames.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/mean_image_matcher.py [SCENARIO]

Nearest neighbour over 16x12 normalised grey thumbnails (numpy only): a frame recalls the most
similar stored place, or becomes a new place when none is within the threshold (mean absolute
difference of the normalised thumbnails). Default scenario: three lab laps with the lights off
for lap 2 (scenarios/ci/lab_lights_out_short.yaml); a few minutes on 2 cores.
"""
import sys
import numpy as np
import ratsim


class MeanImageMatcher:
    def __init__(self, threshold=0.2):
        self.places, self.threshold = [], threshold  # a thumbnail per place; list index = place id

    def process(self, frame):  # frame.image: HxWx3 uint8 BGR (the scenario's SLAM camera)
        g = frame.image.mean(axis=2)
        h, w = g.shape[0] // 12, g.shape[1] // 16
        t = g[: 12 * h, : 16 * w].reshape(12, h, 16, w).mean(axis=(1, 3))
        t = (t - t.mean()) / (t.std() + 1e-6)
        if self.places:
            d = np.abs(np.array(self.places) - t).mean(axis=(1, 2))
            if d.min() < self.threshold:
                return int(d.argmin())  # the place recalled
        self.places.append(t)  # a new place (None): the runner numbers it len(self.places) - 1


scenario = ratsim.load_scenario((sys.argv[1:] or ["scenarios/ci/lab_lights_out_short.yaml"])[0])
for system in (MeanImageMatcher(), "ratslam"):
    print(ratsim.run(scenario, system))  # precision, recall, loop-closure recall, bounds
