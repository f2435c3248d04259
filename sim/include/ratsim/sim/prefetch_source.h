// A FrameSource that makes the next frames of another source on a thread of its own while the
// caller works on the current one: a live run simulates frame n + 1 while SLAM processes frame n.
// The inner source is created, read and destroyed on that thread only (a simulation's GL contexts
// stay on one thread), and it is read in order, so the frames are the ones it gives when read
// directly, to the byte. A simulation that renders on worker threads of its own
// (SimulationConfig::render_threads > 1) would put GL on two threads beside the caller's, which
// crashed inside llvmpipe: read ahead, give it render_threads 1 (scenarios::MakeSimulatedSource
// does).
#pragma once

#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "ratsim/sim/frame_source.h"

namespace ratsim::sim {

class PrefetchSource : public FrameSource {
 public:
  using Factory = std::function<std::unique_ptr<FrameSource>()>;
  // Starts the thread, creates the inner source there with make() and returns once it exists;
  // rethrows what make() threw. ahead_frames: frames made before the caller asks (>= 1).
  explicit PrefetchSource(Factory make, int ahead_frames = 1);
  // Stops reading (a frame being made is finished and dropped), destroys the inner source on its
  // thread and joins it.
  ~PrefetchSource() override;
  PrefetchSource(const PrefetchSource&) = delete;
  PrefetchSource& operator=(const PrefetchSource&) = delete;

  const StreamInfo& info() const override { return info_; }
  // The inner source's next frame (waits for it); rethrows what the inner Next() threw, after
  // which the stream has ended.
  std::optional<SensorFrame> Next() override;

 private:
  void Loop(const Factory& make);

  const size_t ahead_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::optional<SensorFrame>> ready_;  // made, not yet taken; nullopt = the end
  std::exception_ptr make_error_;
  std::exception_ptr error_;  // from the inner Next(): the end of the stream
  bool created_ = false, ended_ = false, quit_ = false;
  StreamInfo info_;
  std::thread thread_;
};

}  // namespace ratsim::sim
