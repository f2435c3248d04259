#include "ratsim/sim/sensor_frame.h"

#include <cmath>

namespace ratsim::sim {

void TruthState::SetOrientation(const geometry::Quaternion& q) {
  const double n = std::sqrt(q.w() * q.w() + q.x() * q.x() + q.y() * q.y() + q.z() * q.z());
  const double sign = q.w() < 0 ? -1 : 1;  // q and -q are one rotation: keep w >= 0
  qw = sign * q.w() / n;
  qx = sign * q.x() / n;
  qy = sign * q.y() / n;
  qz = sign * q.z() / n;
}

void TruthState::SetEuler(double roll_rad, double pitch_rad, double yaw_rad) {
  SetOrientation(geometry::QuaternionFromEuler(roll_rad, pitch_rad, yaw_rad));
}

}  // namespace ratsim::sim
