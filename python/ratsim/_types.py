"""Small value types of ratsim, as named tuples (immutable, unpackable, ``_asdict()``)."""

from collections import namedtuple

Odometry = namedtuple("Odometry", "translation_m rotation_rad")
Odometry.__doc__ = """Motion since the previous frame: translation along the heading (m) and
rotation (rad, positive = left, counter-clockwise)."""

Pose = namedtuple(
    "Pose",
    "x_m y_m z_m roll_rad pitch_rad yaw_rad qw qx qy qz "
    "vx_m_per_s vy_m_per_s vz_m_per_s wx_rad_per_s wy_rad_per_s wz_rad_per_s",
)
Pose.__doc__ = """An exact pose: world axes x east, y north, z up; Euler angles Z-Y-X; the
world-from-body quaternion (qw, qx, qy, qz); linear velocity in world axes, angular velocity in
body axes."""
