// RatSLAM (ratslam::Pipeline) as a system under test: the scenario's SLAM camera feeds templates
// and visual odometry, or with slam.odometry "wheel" the wheel odometry replaces visual odometry;
// with fusion every sensor of fusion.sensors is read from the observation (FusionReadings).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "ratslam/pipeline.h"
#include "ratsim/scenarios/scenario.h"
#include "ratsim/scenarios/system.h"

namespace ratsim::scenarios {

// A reading for every sensor of `params.sensors`, by name, from one observation. A sensor name
// means:
//  - a range sensor ("laser", "sonar"): its ranges (RangeReading);
//  - a camera: its depth image when it has one (DepthReading), else its image (ImageReading);
//  - "<camera>_depth" / "<camera>_image": that camera's depth / image explicitly;
//  - "camera", when no camera has that name: the image of the SLAM camera.
// Whether a camera has depth and its image size come from the observation's StreamInfo. So the
// fusion paper's sensors read the Kinect's depth as "kinect" and its colour image as "camera".
// Images are averaged to the cols x rows grid with cols * rows = length closest to the image's
// aspect ratio. What delivered nothing reads as nothing: a silent range sensor as out of range on
// every beam, a dropped camera as black and out of range; fusion then finds it unfamiliar.
// Throws ScenarioError naming the sensor when there is no such sensor or the length does not fit.
ratslam::SensorReadings FusionReadings(const Observation& observation, const ratslam::FusionParams& params);

// The cols x rows grid (cols * rows == length) whose aspect is closest to width / height; throws
// ScenarioError naming `sensor` when length is not positive.
std::pair<int, int> ReadingGrid(int length, int width_px, int height_px, const std::string& sensor);

class RatSlamSystem : public SystemUnderTest {
 public:
  // The scenario's slam settings (params, odometry source).
  explicit RatSlamSystem(const SlamSetup& slam);
  // Continues from a loaded pipeline (its parameters), with the given odometry source.
  RatSlamSystem(ratslam::Pipeline pipeline, bool wheel_odometry);

  std::string name() const override { return "ratslam"; }
  // With fusion and wheel odometry the other sensors carry a frame the camera missed.
  bool Takes(const Observation& observation) const override;
  PlaceDecision Process(const Observation& observation) override;
  std::optional<MapRecord> Map() const override;

  const ratslam::Pipeline& pipeline() const { return pipeline_; }
  // The pipeline's full result for the frame just processed (the CLI's frames.csv).
  const ratslam::FrameResult& last_result() const { return last_; }
  bool wheel_odometry() const { return wheel_; }
  // Fill last_result().cpu_ms (FrameInput::measure_stage_cpu) from the next frame on.
  void set_measure_stage_cpu(bool on) { measure_stage_cpu_ = on; }

 private:
  ratslam::Pipeline pipeline_;
  bool wheel_ = false;
  bool measure_stage_cpu_ = false;
  ratslam::FrameResult last_;
  std::vector<std::int64_t> created_frames_;  // per experience id
};

}  // namespace ratsim::scenarios
