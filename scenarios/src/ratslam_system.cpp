#include "ratsim/scenarios/ratslam_system.h"

#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "ratslam/fusion.h"

namespace ratsim::scenarios {
namespace {

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() > tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::vector<float> CameraImage(const CameraObservation& c, const ratslam::SensorSpec& spec, int width_px,
                               int height_px) {
  const auto [cols, rows] = ReadingGrid(spec.length, width_px, height_px, spec.name);
  // Dropped: no light reached the sensor, as far as fusion can tell.
  if (c.bgr.empty()) return std::vector<float>(static_cast<size_t>(spec.length), 0.0f);
  return ratslam::ImageReading(c.bgr, cols, rows);
}

std::vector<float> CameraDepth(const CameraObservation& c, const ratslam::SensorSpec& spec, int width_px,
                               int height_px) {
  const auto [cols, rows] = ReadingGrid(spec.length, width_px, height_px, spec.name);
  // Dropped: nothing returned.
  if (c.depth_m.empty()) return std::vector<float>(static_cast<size_t>(spec.length), float(spec.max_reading));
  return ratslam::DepthReading(c.depth_m, spec.max_reading, cols, rows);
}

// The camera a fusion sensor name reads, and whether its depth; -1 when the name is no camera.
std::pair<int, bool> FusionCamera(const std::string& name, const sim::StreamInfo& info, size_t slam_camera) {
  auto camera = [&](const std::string& n) -> int {
    for (size_t i = 0; i < info.cameras.size(); ++i) {
      if (info.cameras[i].name == n) return static_cast<int>(i);
    }
    return -1;
  };
  const std::string base = name.size() > 6 ? name.substr(0, name.size() - 6) : "";
  int cam = -1;
  if ((cam = camera(name)) >= 0) return {cam, info.cameras[cam].depth};
  if (EndsWith(name, "_depth") && (cam = camera(base)) >= 0) {
    if (!info.cameras[cam].depth) throw ScenarioError("fusion sensor '" + name + "': camera '" + base + "' has no depth");
    return {cam, true};
  }
  if (EndsWith(name, "_image") && (cam = camera(base)) >= 0) return {cam, false};
  if (name == "camera" && slam_camera < info.cameras.size()) return {static_cast<int>(slam_camera), false};
  return {-1, false};
}

}  // namespace

std::pair<int, int> ReadingGrid(int length, int width_px, int height_px, const std::string& sensor) {
  if (length < 1) throw ScenarioError("fusion sensor '" + sensor + "': length must be >= 1");
  const double aspect = height_px > 0 && width_px > 0 ? double(width_px) / double(height_px) : 4.0 / 3.0;
  int best_cols = length;
  double best = std::numeric_limits<double>::infinity();
  for (int cols = 1; cols <= length; ++cols) {
    if (length % cols != 0) continue;
    const double err = std::abs(std::log(double(cols) / double(length / cols) / aspect));
    if (err < best - 1e-12) {
      best = err;
      best_cols = cols;
    }
  }
  return {best_cols, length / best_cols};
}

ratslam::SensorReadings FusionReadings(const Observation& o, const ratslam::FusionParams& params) {
  const sim::StreamInfo& info = *o.info;
  if (o.cameras.size() != info.cameras.size()) throw std::logic_error("FusionReadings: camera count");
  ratslam::SensorReadings out;
  for (const ratslam::SensorSpec& spec : params.sensors) {
    const std::string& name = spec.name;
    const RangeObservation* range = nullptr;
    for (const auto& r : o.ranges) {
      if (r.name == name) range = &r;
    }
    std::vector<float> v;
    if (range) {
      if (range->silent || range->ranges_m.empty()) {
        v.assign(static_cast<size_t>(spec.length), static_cast<float>(range->max_range_m));
      } else {
        v = ratslam::RangeReading(range->ranges_m, range->max_range_m, range->no_return);
      }
    } else {
      const auto [cam, depth] = FusionCamera(name, info, o.camera);
      if (cam < 0) {
        std::string have;
        for (const auto& c : info.cameras) have += (have.empty() ? "" : ", ") + c.name;
        for (const auto& r : o.ranges) have += (have.empty() ? "" : ", ") + r.name;
        throw ScenarioError("fusion sensor '" + name + "' is none of the scenario's sensors (" + have + ")");
      }
      const sim::CameraInfo& ci = info.cameras[cam];
      const CameraObservation& c = o.cameras[cam];
      v = depth ? CameraDepth(c, spec, ci.width_px, ci.height_px) : CameraImage(c, spec, ci.width_px, ci.height_px);
    }
    if (v.size() != static_cast<size_t>(spec.length)) {
      throw ScenarioError(fmt::format("fusion sensor '{}': the scenario's sensor gives {} values, fusion.sensors "
                                      "says length {}", name, v.size(), spec.length));
    }
    out[name] = std::move(v);
  }
  return out;
}

RatSlamSystem::RatSlamSystem(const SlamSetup& slam)
    : pipeline_(slam.params), wheel_(slam.odometry == "wheel") {}

RatSlamSystem::RatSlamSystem(ratslam::Pipeline pipeline, bool wheel_odometry)
    : pipeline_(std::move(pipeline)), wheel_(wheel_odometry) {}

bool RatSlamSystem::Takes(const Observation& o) const {
  return !o.slam_camera().dropped || (pipeline_.params().fusion.enabled && wheel_);
}

PlaceDecision RatSlamSystem::Process(const Observation& o) {
  ratslam::FrameInput in;
  in.timestamp_s = o.time_s;
  in.image = o.slam_camera().bgr;
  in.measure_stage_cpu = measure_stage_cpu_;
  if (wheel_) {
    const sim::OdometrySample od = o.odometry.value_or(sim::OdometrySample{});
    in.odometry = ratslam::Odometry{od.translation_m, od.rotation_rad};
    in.measure_visual_odometry = true;  // frames.csv and the MCAP topics report vo
  }
  if (pipeline_.params().fusion.enabled) in.sensors = FusionReadings(o, pipeline_.params().fusion);
  last_ = pipeline_.Process(in);
  if (last_.experience_created) {
    const size_t id = static_cast<size_t>(last_.experience_id);
    if (created_frames_.size() <= id) created_frames_.resize(id + 1, -1);
    created_frames_[id] = last_.frame;
  }
  PlaceDecision d;
  d.undecided = last_.corrupted || last_.view.corrupted;
  d.place_id = last_.view.id;
  d.new_place = last_.view.learnt;
  d.pose = PoseEstimate{last_.map_x_m, last_.map_y_m, last_.map_th_rad};
  return d;
}

std::optional<MapRecord> RatSlamSystem::Map() const {
  return ToMapRecord(pipeline_.experience_map(), created_frames_);
}

}  // namespace ratsim::scenarios
