// A thread with a renderer of its own, so that several cameras of one frame render at once:
// llvmpipe rasterises on its own threads, but each render's geometry work runs on the thread that
// calls it, so one calling thread leaves the second core idle for much of a frame. The GL context
// is created, used and destroyed on the worker thread only.
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include "ratsim/sim/renderer.h"

namespace ratsim::sim::detail {

class RenderWorker {
 public:
  using Factory = std::function<std::unique_ptr<Renderer>()>;
  // Starts the thread and creates its renderer there with make(); rethrows a creation failure.
  explicit RenderWorker(Factory make);
  // Destroys the renderer on its thread and joins it.
  ~RenderWorker();
  RenderWorker(const RenderWorker&) = delete;
  RenderWorker& operator=(const RenderWorker&) = delete;

  // Runs job(renderer) on the worker thread. One job at a time: Wait() before the next Start().
  void Start(std::function<void(Renderer&)> job);
  // Returns when the job has finished; rethrows what it threw.
  void Wait();

 private:
  void Loop(const Factory& make);

  std::mutex mutex_;
  std::condition_variable wake_;
  std::function<void(Renderer&)> job_;
  bool busy_ = false, quit_ = false, ready_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace ratsim::sim::detail
