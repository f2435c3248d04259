// Saved map state (map_state.bin, what `replay --load-state` reads): Pipeline::Load. A state it
// accepts must save again and go on processing frames.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <sstream>
#include <string>

#include <opencv2/core.hpp>

#include "ratslam/pipeline.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  std::optional<ratslam::Pipeline> p;
  try {
    p.emplace(ratslam::Pipeline::Load(in));
  } catch (const std::exception&) {
    return 0;
  }
  std::ostringstream out;
  p->Save(out);
  // One frame through every stage of the loaded map (odometry given: no second frame needed).
  const ratslam::PipelineParams& params = p->params();
  ratslam::FrameInput frame;
  frame.image = cv::Mat(params.odometry.image_height_px, params.odometry.image_width_px, CV_8U);
  cv::randu(frame.image, 0, 256);
  frame.odometry = ratslam::Odometry{0.1, 0.01};
  for (const ratslam::SensorSpec& s : params.fusion.sensors) {
    frame.sensors[s.name] = std::vector<float>(static_cast<size_t>(s.length), 0.5f);
  }
  try {
    p->Process(frame);
  } catch (const std::invalid_argument&) {
    // An image or reading the parameters reject (e.g. a size they cannot take) is not the
    // loader's business.
  }
  return 0;
}
