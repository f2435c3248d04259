#include "render_worker.h"

#include <utility>

namespace ratsim::sim::detail {

RenderWorker::RenderWorker(Factory make) {
  thread_ = std::thread([this, make = std::move(make)] { Loop(make); });
  std::unique_lock<std::mutex> lock(mutex_);
  wake_.wait(lock, [this] { return ready_; });
  if (error_) {
    lock.unlock();
    thread_.join();
    std::rethrow_exception(error_);
  }
}

RenderWorker::~RenderWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void RenderWorker::Start(std::function<void(Renderer&)> job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (busy_) throw SimError("render worker: Start() before the previous job's Wait()");
    job_ = std::move(job);
    busy_ = true;
    error_ = nullptr;
  }
  wake_.notify_all();
}

void RenderWorker::Wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  wake_.wait(lock, [this] { return !busy_; });
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void RenderWorker::Loop(const Factory& make) {
  std::unique_ptr<Renderer> renderer;
  try {
    renderer = make();
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = std::current_exception();
    ready_ = true;
    wake_.notify_all();
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ready_ = true;
  }
  wake_.notify_all();
  for (;;) {
    std::function<void(Renderer&)> job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return quit_ || (busy_ && job_); });
      if (quit_ && !busy_) break;
      job = std::move(job_);
      job_ = nullptr;
    }
    std::exception_ptr error;
    try {
      job(*renderer);
    } catch (...) {
      error = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = error;
      busy_ = false;
    }
    wake_.notify_all();
  }
  renderer.reset();  // the GL context goes on the thread it was made on
}

}  // namespace ratsim::sim::detail
