// A progress bar with rate and ETA on a terminal; silent when stderr is not a terminal or when
// quiet, so CI logs stay clean.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace ratsim {

class Progress {
 public:
  // total <= 0: unknown length (count and rate only). unit names what is counted ("frames",
  // "trials", "datasets") in the count and the rate.
  Progress(std::string label, int64_t total, bool quiet, std::string unit = "frames");
  ~Progress();
  void Update(int64_t done);
  void Finish();

 private:
  std::string label_;
  int64_t total_;
  std::string unit_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
  int64_t done_ = 0;
};

}  // namespace ratsim
