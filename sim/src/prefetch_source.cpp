#include "ratsim/sim/prefetch_source.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace ratsim::sim {

PrefetchSource::PrefetchSource(Factory make, int ahead_frames)
    : ahead_(static_cast<size_t>(std::max(1, ahead_frames))) {
  thread_ = std::thread([this, make = std::move(make)] { Loop(make); });
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return created_; });
  if (make_error_) {  // nothing to read
    lock.unlock();
    thread_.join();
    std::rethrow_exception(make_error_);
  }
}

PrefetchSource::~PrefetchSource() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

std::optional<SensorFrame> PrefetchSource::Next() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return !ready_.empty() || ended_; });
  if (ready_.empty()) {  // ended: an error once, then the end
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
    return std::nullopt;
  }
  std::optional<SensorFrame> f = std::move(ready_.front());
  ready_.pop_front();
  if (!f) ready_.push_front(std::nullopt);  // the end stays the end
  lock.unlock();
  changed_.notify_all();  // room for the next frame
  return f;
}

void PrefetchSource::Loop(const Factory& make) {
  std::unique_ptr<FrameSource> inner;
  try {
    inner = make();
    if (!inner) throw std::invalid_argument("PrefetchSource: the factory made no source");
    info_ = inner->info();  // before created_: the caller reads it once the constructor returns
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    make_error_ = std::current_exception();
    created_ = true;
    changed_.notify_all();
    return;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  created_ = true;
  changed_.notify_all();
  while (true) {
    changed_.wait(lock, [&] { return quit_ || (!ended_ && ready_.size() < ahead_); });
    if (quit_) break;
    lock.unlock();
    std::optional<SensorFrame> f;
    std::exception_ptr error;
    try {
      f = inner->Next();
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    if (error) {
      error_ = error;
      ended_ = true;
    } else {
      if (!f) ended_ = true;
      ready_.push_back(std::move(f));
    }
    changed_.notify_all();
  }
  lock.unlock();
  inner.reset();  // on this thread, where it was made and read
}

}  // namespace ratsim::sim
