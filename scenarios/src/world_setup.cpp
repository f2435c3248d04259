#include "ratsim/scenarios/world_setup.h"

#include <algorithm>

namespace ratsim::scenarios {

namespace {

void CheckWorld(const std::string& world) {
  const auto names = worlds::WorldNames();
  if (std::find(names.begin(), names.end(), world) != names.end()) return;
  std::string known;
  for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
  throw ScenarioError("unknown world '" + world + "' (known: " + known + ")");
}

}  // namespace

void AttachWorld(const std::string& world, std::uint64_t world_seed, const std::string& variant,
                 const std::filesystem::path& asset_dir, sim::SimulationConfig* c) {
  CheckWorld(world);
  try {
    c->world_mjcf = worlds::WorldMjcf(world, world_seed, asset_dir, {variant});
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(e.what());
  }
  c->world_name = world + ".xml";
  c->on_load = [world, world_seed](sim::World& w) { worlds::FinishWorld(w, world, world_seed); };
}

WorldSetup DefaultWorldSetup(const std::string& world, std::uint64_t seed,
                             const std::filesystem::path& asset_dir, const std::string& variant) {
  WorldSetup s = DefaultWorldSetup(world);
  s.simulation.seed = seed;
  AttachWorld(world, seed, variant, asset_dir, &s.simulation);
  return s;
}

WorldSetup DefaultWorldSetup(const std::string& world, const std::string& route) {
  CheckWorld(world);
  WorldSetup s;
  sim::SimulationConfig& c = s.simulation;
  try {
    s.route = route.empty() ? worlds::WorldRouteOf(world) : worlds::WorldRouteOf(world, route);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(e.what());
  }
  c.route = s.route.waypoints;
  c.route_options = s.route.options;
  c.variation = s.route.variation;
  c.speed_m_per_s = s.route.speed_m_per_s;
  if (world == "park") {
    // Milford et al. 2011: forward and backward ~170 deg cameras at 240x200, ~12 fps and variable,
    // frames over a 5.8 GHz link to a base station.
    c.vehicle = sim::VehicleKind::kQuadrotor;
    c.frame_rate_hz = 12;
    c.frame_interval_jitter = 0.2;
    for (const char* name : {"camera_front", "camera_back"}) {
      sim::CameraSpec cam;
      cam.name = name;
      cam.width_px = 240;
      cam.height_px = 200;
      cam.fisheye = true;
      cam.fisheye_fov_deg = 170;
      cam.radio_link = true;
      c.cameras.push_back(cam);
    }
    c.radio = sim::RadioLinkConfig{};
    s.settle_s = 8;
  } else if (world == "suburb") {
    // Milford & Wyeth 2010: a windshield webcam, 62 x 46 degrees, 15 fps, reduced to 320x240.
    c.vehicle = sim::VehicleKind::kCar;
    c.frame_rate_hz = 15;
    sim::CameraSpec cam;
    cam.name = "windshield_camera";
    cam.width_px = 320;
    cam.height_px = 240;
    cam.fovy_deg = 46;
    c.cameras.push_back(cam);
  } else {
    // The fusion paper: Kinect-like RGB-D (57 x 43 degrees, 0.5-4.5 m), SICK-like laser, 8 sonars,
    // wheel odometry, 10 Hz.
    c.vehicle = sim::VehicleKind::kDiffDrive;
    c.frame_rate_hz = 10;
    sim::CameraSpec cam;
    cam.name = "kinect";
    cam.width_px = 640;
    cam.height_px = 480;
    cam.fovy_deg = 43;
    cam.depth = true;
    c.cameras.push_back(cam);
    c.laser = sim::LaserConfig{};
    c.sonar = sim::SonarConfig{};
    // The indoor worlds draw their scenery as a few large meshes, which mj_ray tests triangle by
    // triangle, and give the same furniture as collision boxes in geom group 4: the range
    // sensors see those (about 100x faster, and what a 2-D scanner resolves anyway).
    sim::GeomGroups proxies{};
    proxies[4] = true;
    c.laser->hit_groups = proxies;
    c.sonar->hit_groups = proxies;
  }
  return s;
}

}  // namespace ratsim::scenarios
