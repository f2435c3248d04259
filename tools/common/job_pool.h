// A pool of threads for independent in-process jobs (batch exports, reproduction runs).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/progress.h"

namespace ratsim {

// Runs job(i) for every i < count on `threads` threads (0: one per core), starting them in index
// order and none once *stop is set. A job that throws does not stop the others; once all have
// ended the first failure is rethrown as a runtime_error "name(i): what". progress counts jobs.
template <class Job, class Name>
void RunJobPool(size_t count, int threads, const std::atomic<bool>* stop, Progress& progress,
                Job job, Name name) {
  const int n = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::atomic<size_t> next{0};
  std::mutex mutex;
  std::string first_error;
  size_t done = 0;
  auto worker = [&] {
    for (size_t i; (i = next++) < count;) {
      if (stop && stop->load()) return;
      try {
        job(i);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex);
        if (first_error.empty()) first_error = name(i) + ": " + e.what();
      }
      std::lock_guard<std::mutex> lock(mutex);
      progress.Update(static_cast<int64_t>(++done));
    }
  };
  std::vector<std::thread> pool;
  for (int k = 0; k < n; ++k) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  progress.Finish();
  if (!first_error.empty()) throw std::runtime_error(first_error);
}

}  // namespace ratsim
