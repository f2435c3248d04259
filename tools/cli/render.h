// `ratsim render WORLD`: one sample of every camera of the world's vehicle (RGB and a depth
// picture), the range sensors, and a top view of the world with its route.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "common/run_folder.h"
#include "ratsim/sim/renderer.h"
#include "ratsim/sim/route.h"
#include "ratsim/sim/world.h"

namespace ratsim {

struct RenderOptions {
  std::string world;
  std::uint64_t seed = 0;  // the world seed of every shipped scenario
  std::string variant;
  double at_s = -1;       // time of the sample; < 0: when the vehicle is under way
  int top_view_px = 1000;
  bool shadows = false;
  std::string render_backend;  // "osmesa" or "egl"; empty: RATSIM_RENDER_BACKEND, else osmesa
};

// Writes into folder: world.xml (loadable MJCF), assets/, CAMERA.png, CAMERA_depth.png,
// laser.png (robot worlds), top_view.png, render.json. Returns render.json's content.
nlohmann::json RunRender(const RenderOptions& options, const RunFolder& folder);

// The top view's camera is at most this share of the world's far clipping plane above the ground.
constexpr double kTopViewMaxFarShare = 0.8;

// top_view.png's camera: straight down over the centre of the route's bounding box, seeing all of
// it with a margin; 50 degrees high, wider when that would put the ground beyond the far clipping
// plane (which the world sets for its own cameras).
sim::CameraView TopViewCamera(const sim::Route& route, const sim::World& world);

}  // namespace ratsim
