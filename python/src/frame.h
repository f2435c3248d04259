// ratsim.Frame: one SensorFrame as Python sees it. Arrays are read-only views of the frame's
// pixels and vectors (no copies); the dicts are built on first access and kept.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "common.h"
#include "ratsim/scenarios/system.h"
#include "ratsim/sim/frame_source.h"

namespace ratsim::python {

class Frame {
 public:
  // observation: the robot's view (a system under test's input): truth, faults, lights, events
  // and laps read as None. index: the frame's index as the caller numbers it.
  Frame(std::shared_ptr<const sim::SensorFrame> frame, std::shared_ptr<const sim::StreamInfo> info,
        std::string camera, bool observation, std::int64_t index);

  // A system's input: the observation's sensors (the pixels shared) as a frame of their own.
  static Frame FromObservation(const scenarios::Observation& o,
                               std::shared_ptr<const sim::StreamInfo> info);

  const sim::SensorFrame& frame() const { return *frame_; }
  const std::shared_ptr<const sim::SensorFrame>& frame_ptr() const { return frame_; }
  const std::shared_ptr<const sim::StreamInfo>& info() const { return info_; }
  const std::string& camera() const { return camera_; }
  // Index of the SLAM camera in frame().cameras.
  size_t camera_index() const;
  bool observation() const { return observation_; }
  std::int64_t index() const { return index_; }

  py::object images() const;
  py::object depth() const;
  py::object ranges() const;
  py::object scans() const;
  py::object imu(bool truth) const;

 private:
  std::shared_ptr<const sim::SensorFrame> frame_;
  std::shared_ptr<const sim::StreamInfo> info_;
  std::string camera_;
  bool observation_ = false;
  std::int64_t index_ = 0;
  // Built on first access. No cycle: the arrays' bases hold C++ references, not this frame.
  mutable py::object images_, depth_, ranges_, scans_;
};

}  // namespace ratsim::python
