#!/usr/bin/python3
"""Writes a small ROS 1 bag by hand, independently of ratsim's writer, with Debian's python3-rosbag.

    /usr/bin/python3 write_bag.py OUT.bag [--frames 60] [--lap 30]

A robot drives a circle, one lap every `lap` frames at 10 Hz; its camera sees a window sliding
along a seeded texture and back to the start each lap, so the second lap revisits the first's
views. Topics: /camera/image_raw/compressed (sensor_msgs/CompressedImage, jpeg, 64x48),
/odom (nav_msgs/Odometry, 20 Hz: twice per image, the path's pose), /gt (geometry_msgs/PoseStamped,
at the image times). Deterministic: the same arguments give the same bag.
"""
import argparse
import math
import random

import cv2
import numpy as np
import rosbag
import rospy
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CompressedImage

WIDTH, HEIGHT, SHIFT_PX = 64, 48, 4
RADIUS_M, T0_S, RATE_HZ = 5.0, 100.0, 10.0


def texture(width, height, seed=7):
    rng = random.Random(seed)
    noise = np.array([[[rng.randrange(256) for _ in range(3)] for _ in range(width // 8)]
                      for _ in range(height // 8)], dtype=np.uint8)
    big = cv2.resize(noise, (width, height), interpolation=cv2.INTER_CUBIC)
    return cv2.GaussianBlur(big, (9, 9), 0)


def pose_at(t_s, lap):
    """Position and heading on the circle at time t_s (counter-clockwise, heading tangent)."""
    angle = 2 * math.pi * (t_s - T0_S) * RATE_HZ / lap
    return RADIUS_M * math.cos(angle), RADIUS_M * math.sin(angle), angle + math.pi / 2


def set_pose(pose, x, y, yaw):
    pose.position.x, pose.position.y, pose.position.z = x, y, 0.0
    pose.orientation.z, pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("out")
    parser.add_argument("--frames", type=int, default=60)
    parser.add_argument("--lap", type=int, default=30)
    a = parser.parse_args()
    tex = texture(WIDTH + SHIFT_PX * a.lap + 8, HEIGHT)
    with rosbag.Bag(a.out, "w") as bag:
        for i in range(a.frames):
            t_s = T0_S + i / RATE_HZ
            stamp = rospy.Time.from_sec(t_s)
            x0 = SHIFT_PX * (i % a.lap)
            image = CompressedImage()
            image.header.stamp, image.header.frame_id = stamp, "camera"
            image.format = "jpeg"
            image.data = cv2.imencode(".jpg", tex[:, x0:x0 + WIDTH], [cv2.IMWRITE_JPEG_QUALITY, 95])[1].tobytes()
            bag.write("/camera/image_raw/compressed", image, stamp)
            gt = PoseStamped()
            gt.header.stamp, gt.header.frame_id = stamp, "world"
            set_pose(gt.pose, *pose_at(t_s, a.lap))
            bag.write("/gt", gt, stamp)
            for half in (0.0, 0.5):  # odometry at twice the image rate, interleaved
                t_odom = t_s + half / RATE_HZ
                odom = Odometry()
                odom.header.stamp, odom.header.frame_id = rospy.Time.from_sec(t_odom), "odom"
                odom.child_frame_id = "base_link"
                set_pose(odom.pose.pose, *pose_at(t_odom, a.lap))
                bag.write("/odom", odom, odom.header.stamp)


if __name__ == "__main__":
    main()
