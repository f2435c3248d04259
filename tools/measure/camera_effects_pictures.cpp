// The pictures and the exposure-lag table of docs/camera_effects.md: each effect before / after,
// side by side, 240x100 (two 120x100 halves), plus auto-exposure over a dimming and a lights-out
// event in the lab.
//   camera_effects_pictures OUT_DIR
// Writes OUT_DIR/camera_effects_{vignetting,motion_blur,jpeg,analog_video,auto_exposure,
// auto_exposure_lights_on}.png and prints the
// mean luma of every lab frame with and without auto-exposure (a Markdown table) to stdout.
#include <mujoco/mujoco.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "ratsim/geometry/angles.h"
#include "ratsim/scenarios/world_setup.h"
#include "ratsim/sim/camera_effects.h"
#include "ratsim/sim/simulation.h"

namespace fs = std::filesystem;
using namespace ratsim;

namespace {

constexpr int kW = 120, kH = 100;

void Write(const fs::path& file, const cv::Mat& left, const cv::Mat& right) {
  cv::Mat both;
  cv::hconcat(left, right, both);
  if (!cv::imwrite(file.string(), both)) {
    std::fprintf(stderr, "cannot write %s\n", file.c_str());
    std::exit(1);
  }
  std::fprintf(stderr, "wrote %s\n", file.c_str());
}

// The park's forward camera as a 120x100 pinhole, at the moment of the first 100 s of flight
// (0.5 s steps) when it turns fastest: blur shows best where the image moves sideways.
void ParkPictures(const fs::path& out) {
  scenarios::WorldSetup setup = scenarios::DefaultWorldSetup("park", 0, fs::temp_directory_path() / "ratsim_effects_park");
  setup.simulation.cameras.resize(1);
  setup.simulation.cameras[0].fisheye = false;
  setup.simulation.cameras[0].fovy_deg = 75;
  setup.simulation.cameras[0].width_px = kW;
  setup.simulation.cameras[0].height_px = kH;
  auto twist_at = [&](sim::Simulation& s, double t, mjtNum* twist) {
    s.AdvanceTo(t);
    mj_forward(s.world().model(), s.world().data());
    mj_objectVelocity(s.world().model(), s.world().data(), mjOBJ_CAMERA,
                      s.world().CameraId(setup.simulation.cameras[0].name), twist, 0);
  };
  double turn_t = setup.settle_s + 5, best = -1;
  {
    sim::Simulation search(setup.simulation);
    for (double t = setup.settle_s + 5; t < setup.settle_s + 100; t += 0.5) {
      mjtNum twist[6];
      twist_at(search, t, twist);
      const double yaw_rate = std::abs(twist[2]);
      if (yaw_rate > best) best = yaw_rate, turn_t = t;
    }
  }
  sim::Simulation simulation(setup.simulation);
  mjtNum twist[6];
  twist_at(simulation, turn_t, twist);
  sim::World& world = simulation.world();
  const int cam = world.CameraId(setup.simulation.cameras[0].name);
  const sim::CameraView view = sim::FixedCameraView(world, cam);
  sim::Renderer& r = *simulation.renderer();
  sim::RenderOptions o;
  o.depth = false;
  const cv::Mat base = r.Render(world, view, kW, kH, o).bgr;

  // Lens: full cos^4 (strength 1) of this 75-degree pinhole.
  {
    cv::Mat linear;
    base.convertTo(linear, CV_32FC3);
    const double focal_px = 0.5 * kH / std::tan(0.5 * 75 * geometry::kPi / 180);
    sim::ApplyLensGain(sim::VignetteGain(kW, kH, focal_px, false, 1.0), &linear);
    Write(out / "camera_effects_vignetting.png", base, sim::ExposeFrame(linear, 1));
  }
  // Motion blur: the camera's own velocity at this instant, 40 ms in 8 sub-frames.
  {
    const std::array<double, 3> w = {twist[0], twist[1], twist[2]}, v = {twist[3], twist[4], twist[5]};
    std::fprintf(stderr, "park camera at %.1f s: %.2f m/s, %.2f rad/s\n", turn_t, std::hypot(v[0], v[1], v[2]),
                 std::hypot(w[0], w[1], w[2]));
    cv::Mat linear = cv::Mat::zeros(kH, kW, CV_32FC3);
    const std::vector<double> offsets = sim::SubFrameOffsets_s({40, 8});
    for (double t : offsets) cv::accumulate(r.Render(world, sim::MovedView(view, v, w, t), kW, kH, o).bgr, linear);
    Write(out / "camera_effects_motion_blur.png", base, sim::ExposeFrame(linear, 1.0 / offsets.size()));
  }
  {
    cv::Mat jpeg = base.clone();
    sim::ApplyJpeg(15, &jpeg);
    Write(out / "camera_effects_jpeg.png", base, jpeg);
  }
  {
    cv::Mat analog = base.clone();
    std::mt19937_64 rng(1);
    sim::ApplyAnalogVideo({true, 4, 2, 0.7}, &analog, rng);
    Write(out / "camera_effects_analog_video.png", base, analog);
  }
}

// The lab robot's camera at 120x100 through a dimming to a quarter (10-13 s) and the lights out
// (16-19 s), with and without auto-exposure (tau 0.5 s).
std::vector<sim::SensorFrame> LabFrames(bool auto_exposure) {
  scenarios::WorldSetup setup = scenarios::DefaultWorldSetup("lab", 0, fs::temp_directory_path() / "ratsim_effects_lab");
  setup.simulation.cameras.resize(1);
  sim::CameraSpec& c = setup.simulation.cameras[0];
  c.width_px = kW;
  c.height_px = kH;
  c.depth = false;
  c.effects.auto_exposure.enabled = auto_exposure;
  c.effects.auto_exposure.time_constant_s = 0.5;
  setup.simulation.laser.reset();
  setup.simulation.sonar.reset();
  sim::Event dim;
  dim.kind = sim::EventKind::kLightGain;
  dim.start = 10;
  dim.end = 13;
  dim.value = 0.25;
  sim::Event off;
  off.kind = sim::EventKind::kLightsOff;
  off.start = 16;
  off.end = 19;
  setup.simulation.events = {dim, off};
  sim::Simulation simulation(setup.simulation);
  simulation.AdvanceTo(9);
  std::vector<sim::SensorFrame> frames;
  while (simulation.time_s() < 21) frames.push_back(simulation.Next());
  return frames;
}

void LabExposure(const fs::path& out) {
  const std::vector<sim::SensorFrame> fixed = LabFrames(false), ae = LabFrames(true);
  std::printf("| t (s) | light | mean luma, fixed gain | mean luma, auto-exposure |\n|---|---|---|---|\n");
  for (size_t i = 0; i < fixed.size() && i < ae.size(); ++i) {
    const sim::SensorFrame& f = fixed[i];
    std::printf("| %.1f | %s | %.1f | %.1f |\n", f.time_s,
                !f.lights_on ? "off" : f.light_gain < 1 ? "x0.25" : "on", sim::MeanLuma(f.cameras[0].bgr),
                sim::MeanLuma(ae[i].cameras[0].bgr));
  }
  // Top row fixed gain, bottom auto-exposure: before the dimming, 0.1 s, 0.5 s and 1.5 s into it;
  // then the same after the lights come back on at 19 s.
  auto strip = [&](const std::vector<sim::SensorFrame>& frames, const std::vector<double>& times) {
    std::vector<cv::Mat> tiles;
    for (double t : times) {
      for (const auto& f : frames) {
        if (f.time_s + 1e-9 >= t) {
          cv::Mat small;
          cv::resize(f.cameras[0].bgr, small, cv::Size(kW / 2, kH / 2), 0, 0, cv::INTER_AREA);
          tiles.push_back(small);
          break;
        }
      }
    }
    cv::Mat row;
    cv::hconcat(tiles, row);
    return row;
  };
  for (const auto& [name, times] :
       std::vector<std::pair<std::string, std::vector<double>>>{{"camera_effects_auto_exposure.png", {9.5, 10.1, 10.5, 11.5}},
                                                               {"camera_effects_auto_exposure_lights_on.png", {15.5, 19.1, 19.5, 20.5}}}) {
    cv::Mat both;
    cv::vconcat(strip(fixed, times), strip(ae, times), both);
    cv::imwrite((out / name).string(), both);
    std::fprintf(stderr, "wrote %s\n", (out / name).c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  const fs::path out = argv[1];
  fs::create_directories(out);
  ParkPictures(out);
  LabExposure(out);
  return 0;
}
