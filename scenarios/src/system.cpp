#include "ratsim/scenarios/system.h"

namespace ratsim::scenarios {

Observation Observe(const sim::SensorFrame& f, const sim::StreamInfo& info, size_t camera,
                    std::optional<sim::OdometrySample> odometry) {
  Observation o;
  o.stream_index = f.index;
  o.time_s = f.time_s;
  o.info = &info;
  o.camera = camera;
  o.cameras.reserve(f.cameras.size());
  for (const sim::CameraSample& c : f.cameras) {
    o.cameras.push_back({c.name, c.fault == sim::FrameFault::kDropped || c.bgr.empty(), c.bgr, c.depth_m});
  }
  o.ranges.reserve(f.ranges.size());
  for (const sim::RangeSample& r : f.ranges) {
    o.ranges.push_back({r.name, r.angles_rad, r.ranges_m, r.no_return, r.max_range_m, r.silent});
  }
  o.odometry = odometry;
  o.imu.reserve(f.imu.size());
  for (const sim::ImuSample& s : f.imu) o.imu.push_back({s.time_s, s.gyro_rad_per_s, s.accel_m_per_s2});
  return o;
}

bool SystemUnderTest::Takes(const Observation& o) const { return !o.slam_camera().dropped; }

}  // namespace ratsim::scenarios
