// Small helpers for the command-line tests: scratch folders and synthetic image sequences.
#pragma once

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace ratsim::testing {

namespace fs = std::filesystem;

// A fresh folder under the test's temporary directory, removed at the end.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("ratsim_" + std::string(info->test_suite_name()) + "_" + info->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    if (std::getenv("RATSIM_KEEP_SCRATCH") == nullptr) fs::remove_all(path_);
  }
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& s) const { return path_ / s; }

 private:
  fs::path path_;
};

inline std::string ReadFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void WriteFile(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// A smooth seeded texture; frames are windows sliding along it and back to the start, so the
// second pass revisits the first pass's views.
inline cv::Mat Texture(uint32_t seed, int width, int height) {
  std::mt19937 rng(seed);
  cv::Mat noise(height / 8, width / 8, CV_8UC3);
  for (auto it = noise.begin<cv::Vec3b>(); it != noise.end<cv::Vec3b>(); ++it) {
    *it = cv::Vec3b(rng() % 256, rng() % 256, rng() % 256);
  }
  cv::Mat big;
  cv::resize(noise, big, cv::Size(width, height), 0, 0, cv::INTER_CUBIC);
  cv::GaussianBlur(big, big, cv::Size(9, 9), 0);
  return big;
}

// Writes `frames` images of w x h: a window moving 4 px per frame over a loop of `loop` frames.
inline void WriteSlidingSequence(const fs::path& dir, int frames, int loop, int w = 240, int h = 200,
                                 uint32_t seed = 7) {
  fs::create_directories(dir);
  const cv::Mat tex = Texture(seed, w + 4 * loop + 8, h);
  for (int i = 0; i < frames; ++i) {
    const int x = 4 * (i % loop);
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.png", i);
    cv::imwrite((dir / name).string(), tex(cv::Rect(x, 0, w, h)));
  }
}

}  // namespace ratsim::testing
