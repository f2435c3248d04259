// Timed measurement of frame logs on rendered frames (not a test): bytes per frame and write /
// read time per frame for the park (quadrotor, two 170-degree fisheye cameras at 240x200) and
// the lab (robot, 640x480 RGB-D, laser, sonar), each with a 200 Hz IMU, for the default image
// codings and the alternatives they were chosen over. Prints a Markdown table.
//
//   frame_log_measure [frames=40] [folder=/tmp]
#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "ratsim/scenarios/world_setup.h"
#include "ratsim/sim/frame_log.h"
#include "ratsim/sim/simulation.h"
#include "ratsim/worlds/world_catalog.h"

namespace {

using namespace ratsim;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// CPU time of this thread: coding runs on one thread, and on a shared machine its wall time
// says more about the other users than about the coding.
double CpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

// The live-run setups of the park and the lab, as `ratsim run` builds them, with a 200 Hz IMU.
sim::SimulationConfig Setup(const std::string& world, const fs::path& assets, double* settle_s) {
  scenarios::WorldSetup setup = scenarios::DefaultWorldSetup(world, 1, assets / world);
  setup.simulation.imu_rate_hz = 200;
  *settle_s = setup.settle_s;
  return setup.simulation;
}

bool SameImage(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int r = 0; r < a.rows; ++r) {
    if (std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()) != 0) return false;
  }
  return true;
}

struct Coding {
  const char* name;
  sim::FrameLogOptions options;
};

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 40;
  const fs::path folder = fs::path(argc > 2 ? argv[2] : "/tmp") / "ratsim_frame_log_measure";
  fs::remove_all(folder);
  fs::create_directories(folder);

  std::vector<Coding> codings;
  codings.push_back({"PNG (RLE) + planes/zlib 1 (default)", {}});
  sim::FrameLogOptions huffman;
  huffman.png_strategy = 2;
  codings.push_back({"PNG (Huffman) + planes/zlib 1", huffman});
  sim::FrameLogOptions png_default;
  png_default.png_strategy = 0;
  codings.push_back({"PNG (zlib default, level 1) + planes/zlib 1", png_default});
  sim::FrameLogOptions zlib;
  zlib.colour_codec = zlib.depth_codec = sim::ImageCodec::kZlib;
  codings.push_back({"raw+zlib 1 for both", zlib});
  sim::FrameLogOptions zlib6 = zlib;
  zlib6.zlib_level = 6;
  codings.push_back({"raw+zlib 6 for both", zlib6});
  sim::FrameLogOptions raw;
  raw.colour_codec = raw.depth_codec = sim::ImageCodec::kRaw;
  codings.push_back({"raw (no compression)", raw});

  std::printf("| world | coding | bytes/frame | write CPU ms/frame | read CPU ms/frame |\n");
  std::printf("|---|---|---|---|---|\n");
  for (const std::string world : {"park", "lab"}) {
    double settle = 0;
    sim::Simulation simulation(Setup(world, folder / "assets", &settle));
    simulation.AdvanceTo(settle);
    std::vector<sim::SensorFrame> live;
    const auto render = Clock::now();
    for (int i = 0; i < frames; ++i) live.push_back(simulation.Next());
    const double render_s = Seconds(render);
    size_t raw_image_bytes = 0;
    for (const auto& f : live) {
      for (const auto& c : f.cameras) {
        raw_image_bytes += c.bgr.total() * c.bgr.elemSize() + c.depth_m.total() * c.depth_m.elemSize();
      }
    }
    for (const Coding& coding : codings) {
      const fs::path path = folder / (world + "_" + std::to_string(&coding - codings.data()) + ".rsf");
      sim::FrameLogWriter writer(path, simulation.stream_info(), "{}", coding.options);
      const std::uint64_t header = writer.bytes_written();
      const double write = CpuSeconds();
      for (const auto& f : live) writer.Write(f);
      writer.Close();
      const double write_s = CpuSeconds() - write;
      const double per_frame = double(writer.bytes_written() - header) / frames;
      sim::FrameLogReader reader(path);
      double read_s = 0;
      int n = 0;
      bool same = true;
      for (;;) {
        const double read = CpuSeconds();
        auto f = reader.Next();
        read_s += CpuSeconds() - read;
        if (!f) break;
        for (size_t c = 0; c < f->cameras.size(); ++c) {
          same &= SameImage(f->cameras[c].bgr, live[n].cameras[c].bgr) &&
                  SameImage(f->cameras[c].depth_m, live[n].cameras[c].depth_m);
        }
        ++n;
      }
      if (!same || n != frames) {
        std::fprintf(stderr, "%s: read back differs\n", path.c_str());
        return 1;
      }
      std::printf("| %s | %s | %.0f (%.2f of raw images) | %.2f | %.2f |\n", world.c_str(),
                  coding.name, per_frame, per_frame / (double(raw_image_bytes) / frames),
                  1e3 * write_s / frames, 1e3 * read_s / frames);
    }
    std::printf("| %s | (simulating and rendering, wall time) | %.0f raw image bytes | %.1f | |\n",
                world.c_str(), double(raw_image_bytes) / frames, 1e3 * render_s / frames);
  }
  fs::remove_all(folder);
  return 0;
}
