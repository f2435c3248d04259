#include "common/progress.h"

#include <unistd.h>

#include <cstdio>

namespace ratsim {

Progress::Progress(std::string label, int64_t total, bool quiet, std::string unit)
    : label_(std::move(label)),
      total_(total),
      unit_(std::move(unit)),
      enabled_(!quiet && isatty(fileno(stderr))),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - std::chrono::seconds(1)) {}

Progress::~Progress() { Finish(); }

void Progress::Update(int64_t done) {
  done_ = done;
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < std::chrono::milliseconds(100) && done != total_) return;
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? done / elapsed : 0;
  if (total_ > 0) {
    constexpr int kWidth = 30;
    const double f = std::min(1.0, static_cast<double>(done) / total_);
    const int filled = static_cast<int>(f * kWidth);
    char bar[kWidth + 1];
    for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '=' : (i == filled ? '>' : ' ');
    bar[kWidth] = 0;
    const double eta = rate > 0 ? (total_ - done) / rate : 0;
    std::fprintf(stderr, "\r%s [%s] %lld/%lld %s %3.0f%% %6.*f %s/s ETA %d:%02d ", label_.c_str(), bar,
                 static_cast<long long>(done), static_cast<long long>(total_), unit_.c_str(), 100 * f,
                 rate < 10 ? 2 : 1, rate, unit_.c_str(), static_cast<int>(eta) / 60, static_cast<int>(eta) % 60);
  } else {
    std::fprintf(stderr, "\r%s %lld %s %6.*f %s/s ", label_.c_str(), static_cast<long long>(done), unit_.c_str(),
                 rate < 10 ? 2 : 1, rate, unit_.c_str());
  }
  std::fflush(stderr);
}

void Progress::Finish() {
  if (!enabled_ || finished_) return;
  finished_ = true;
  std::fprintf(stderr, "\n");
}

}  // namespace ratsim
