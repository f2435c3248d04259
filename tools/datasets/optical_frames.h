// Dataset frames on top of ratsim::geometry: a truth state as a pose, the change between ratsim's
// camera axes (x forward, y left, z up) and the optical axes the datasets use (x right, y down,
// z forward), and the rounding of sensor mounts.
#pragma once

#include <cmath>

#include "ratsim/geometry/pose.h"
#include "ratsim/sim/sensor_frame.h"

namespace ratsim::dataset {

// World-from-frame pose of a truth state (its quaternion; the Euler angles are redundant).
inline geometry::Pose3 FromTruth(const sim::TruthState& s) {
  return geometry::PoseFromQuaternion(geometry::Quaternion(s.qw, s.qx, s.qy, s.qz),
                                      geometry::Vector3{s.x_m, s.y_m, s.z_m});
}

// camera_from_optical: optical x (right) = -y, optical y (down) = -z, optical z (viewing
// direction) = +x. Columns are the optical axes in ratsim's camera frame.
inline geometry::Matrix3 CameraFromOptical() {
  geometry::Matrix3 m;
  m << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return m;
}

// World-from-optical pose of a camera whose truth is given in ratsim's camera axes.
inline geometry::Pose3 OpticalPose(const sim::TruthState& camera) {
  geometry::Pose3 r = FromTruth(camera);
  r.R = geometry::Multiply(r.R, CameraFromOptical());
  return r;
}

// A sensor mount rounded to 1e-12 (m, or unit-matrix entries): the products of truth poses leave
// 1e-16 residues on exact mounts (2.2e-16 for a zero, 0.05000000000000004 for 0.05).
inline geometry::Pose3 CleanMount(geometry::Pose3 T) {
  const auto clean = [](double v) { return std::round(v * 1e12) / 1e12 + 0.0; };
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) T.R(i, j) = clean(T.R(i, j));
    T.t[i] = clean(T.t[i]);
  }
  return T;
}

}  // namespace ratsim::dataset
