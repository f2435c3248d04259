// ratsim streams as MCAP channels that Foxglove opens with no set-up: JSON messages (message
// encoding "json") under JSON schemas (schema encoding "jsonschema") named after Foxglove's
// well-known schemas, bytes fields base64 as those schemas say (docs/datasets.md, "MCAP").
//
//   McapTopics topics(writer);
//   McapSensorStreams sensors(topics, {});
//   for each frame: sensors.Frame(frame, info);
//
// Used by `ratsim export --format mcap` (dataset_export.cpp) and `ratsim run --mcap`
// (cli/mcap_recorder.cpp), so both write the sensor topics alike.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "datasets/optical_frames.h"
#include "datasets/mcap_writer.h"
#include "ratsim/sim/frame_source.h"
#include "ratsim/text/number_text.h"

namespace ratsim::mcap {

// ---- JSON pieces, written by hand: a 640x480 frame is a megabyte of base64 per message ----
// Numbers: JsonNumberText (ratsim/text/number_text.h), NaN and infinities as null.
std::string Quote(std::string_view s);  // a JSON string literal
std::string Base64(std::string_view bytes);
std::string Time(std::uint64_t ns);   // {"sec":..,"nsec":..}
std::string Vec3(double x, double y, double z);
std::string Quaternion(const geometry::Quaternion& q);
std::string Pose(const geometry::Pose3& T);
std::uint64_t Nanoseconds(double t_s);  // rounded; a negative time is an error of the caller

// The JSON schema of a schema name this module writes (foxglove.CompressedImage, ...,
// ratsim.Imu); throws std::invalid_argument for another name.
std::string Schema(const std::string& name);

// foxglove.Log levels.
enum class LogLevel { kInfo = 2, kWarning = 3, kError = 4 };
std::string LogJson(std::uint64_t ns, LogLevel level, const std::string& message, const std::string& name);

// Channels by topic, created (with their schema) on first use, so a stream's sensors need not
// be known up front.
class McapTopics {
 public:
  explicit McapTopics(McapWriter& writer) : writer_(writer) {}
  // metadata: the channel's, when this call creates it.
  void Write(const std::string& topic, const std::string& schema, std::uint64_t ns, std::string_view json,
             const std::map<std::string, std::string>& metadata = {});
  McapWriter& writer() { return writer_; }

 private:
  McapWriter& writer_;
  std::map<std::string, std::uint16_t> schemas_, channels_;
};

struct SensorStreamOptions {
  enum class Image { kPng, kJpeg } image = Image::kPng;
  int png_compression = 1;
  int jpeg_quality = 90;
  // Images at 1 / image_step of the camera's size (area-averaged), depth images every
  // depth_step-th pixel of every depth_step-th row; each channel's metadata "step" says which.
  int image_step = 1, depth_step = 1;
  std::vector<std::string> cameras;  // empty: every camera of the stream
  std::uint64_t time_offset_ns = 0;  // added to every time (later phases of a run)
};

// Topics, per frame of a stream (frame ids: world, base_link, <camera>_optical, <range sensor>):
//   /<camera>/image   foxglove.CompressedImage (png or jpeg), when the camera delivered
//   /<camera>/depth   foxglove.RawImage 16UC1, millimetres (0: no return), depth cameras;
//                     depth_step > 1 subsamples it
//   /<range sensor>   foxglove.LaserScan (laser, sonar), when not silent
//   /imu              ratsim.Imu, one message per IMU sample at its own time
//   /odometry         ratsim.Odometry, when the frame carries odometry
//   /tf               foxglove.FrameTransforms: world->base_link (truth), base_link->sensors
//   /truth/pose       foxglove.PoseInFrame, the vehicle in world
//   /events           foxglove.Log: the stream (first frame), lights off/on, events starting /
//                     ending, camera faults, sensors falling silent / back
class McapSensorStreams {
 public:
  McapSensorStreams(McapTopics& topics, SensorStreamOptions options);
  // Writes the frame. Returns, per selected camera, whether an image was written. Throws
  // InputError naming the frame for a negative time or an image that does not encode.
  std::vector<bool> Frame(const sim::SensorFrame& f, const sim::StreamInfo& info);
  void set_time_offset_ns(std::uint64_t ns) { options_.time_offset_ns = ns; }
  // Sensor mounts are read again from the next frame (a new phase may carry other sensors).
  void ResetMounts() { mounted_ = false, mounts_.clear(); }
  // A fixed transform sent with every frame's /tf from now on (e.g. world -> map).
  void AddTransform(const std::string& parent, const std::string& child, const geometry::Pose3& parent_from_child) {
    extra_.emplace_back(parent, child, parent_from_child);
  }
  std::uint64_t last_time_ns() const { return last_ns_; }  // the latest time written

 private:
  void Mounts(const sim::SensorFrame& f, const sim::StreamInfo& info);
  void Images(const sim::SensorFrame& f, const sim::StreamInfo& info, std::uint64_t ns, std::vector<bool>* sent);
  void Ranges(const sim::SensorFrame& f, std::uint64_t ns);
  void Inertial(const sim::SensorFrame& f, std::uint64_t ns);
  void Transforms(const sim::SensorFrame& f, std::uint64_t ns);
  void Events(const sim::SensorFrame& f, const sim::StreamInfo& info, std::uint64_t ns);

  McapTopics& topics_;
  SensorStreamOptions options_;
  bool mounted_ = false;
  std::vector<std::size_t> cameras_;  // selected, indices into the frame's cameras
  std::vector<std::pair<std::string, geometry::Pose3>> mounts_;  // child frame, body_from_child
  std::vector<std::tuple<std::string, std::string, geometry::Pose3>> extra_;
  std::optional<bool> lights_on_;
  std::set<std::string> events_, silent_;
  std::uint64_t last_ns_ = 0;
};

}  // namespace ratsim::mcap
