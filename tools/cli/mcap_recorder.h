// `ratsim run --mcap`: run.mcap in the run folder, for Foxglove. The sensor topics of
// datasets/mcap_streams.h (images as JPEG and depth at half resolution, encoded and compressed
// on a worker thread: the run pays a frame copy) and the system's outputs:
//   /ratslam/decision        ratsim.PlaceDecision per decided frame (frames.csv's rows)
//   /ratslam/pose            foxglove.PoseInFrame, the map pose estimate (frame `map`)
//   /ratslam/experience_map  foxglove.SceneUpdate: experiences as spheres, links as lines
//                            (loop closures red), at most once per simulated second
//   /ratslam/events          foxglove.Log: each loop closure
// The map frame is placed in world at the vehicle's first planar pose (RatSLAM's map starts at
// the origin there), so map and truth overlay in the 3D panel.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "datasets/mcap_streams.h"
#include "datasets/mcap_writer.h"
#include "ratsim/scenarios/ratslam_system.h"
#include "ratsim/scenarios/runner.h"

namespace ratsim {

// Runs tasks in order on one thread, at most `depth` queued: the run hands its frames over and
// goes on, memory stays bounded and the file has the bytes it would have written inline.
class OrderedWorker {
 public:
  explicit OrderedWorker(std::size_t depth);
  ~OrderedWorker();  // waits for the queue; errors dropped (Finish() reports them)
  // Blocks while the queue is full; rethrows the error of an earlier task.
  void Post(std::function<void()> task);
  // Waits for every task; rethrows the first error.
  void Finish();

 private:
  void Loop();
  std::mutex m_;
  std::condition_variable ready_, full_;
  std::deque<std::function<void()>> q_;
  std::size_t depth_;
  bool done_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: starts once the rest is built
};

class McapRecorder : public scenarios::RunObserver {
 public:
  // ratslam: the system when it is RatSLAM (template ids and the experience map), else null.
  McapRecorder(const std::filesystem::path& file, const scenarios::Scenario& scenario,
               const scenarios::RatSlamSystem* ratslam);

  void StreamOpened(const scenarios::Phase& phase, const sim::StreamInfo& info) override;
  void FrameArrived(const scenarios::Phase& phase, const sim::SensorFrame& frame) override;
  void FrameDecided(const scenarios::FrameContext& context) override;
  // The last map, then the file is closed (throws std::runtime_error naming it on failure).
  void AddMetrics(const scenarios::RunResult& result, nlohmann::json* extra) override;
  // One line for the run's summary: file, messages, size.
  std::string Summary() const;

 private:
  std::uint64_t Ns(double time_s) const { return mcap::Nanoseconds(time_s) + offset_ns_; }
  void Write(const char* topic, const char* schema, std::uint64_t ns, std::string json);  // via the worker
  void Decision(const scenarios::FrameContext& c, std::uint64_t ns);
  void MapOutputs(const scenarios::FrameContext& c, std::uint64_t ns);
  void LoopClosures(std::uint64_t ns);
  void PublishMap(std::uint64_t ns);

  std::int64_t loop_link_min_frames_;
  const scenarios::RatSlamSystem* ratslam_;
  McapWriter writer_;
  mcap::McapTopics topics_;
  mcap::McapSensorStreams sensors_;
  std::shared_ptr<const sim::StreamInfo> info_;  // of the phase being run
  std::uint64_t offset_ns_ = 0, frame_period_ns_ = 0;
  bool any_frame_ = false, map_placed_ = false, phase_start_ = false;
  std::vector<std::int64_t> created_frame_;  // per experience id
  std::vector<bool> loop_link_;              // per link index
  std::size_t links_seen_ = 0;
  bool map_dirty_ = false, map_published_ = false;
  std::uint64_t map_published_ns_ = 0, last_ns_ = 0;
  // Last: destroyed first, so its thread stops before what it writes to goes.
  OrderedWorker worker_{8};
};

}  // namespace ratsim
