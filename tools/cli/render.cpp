#include "cli/render.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/errors.h"
#include "common/png_file.h"
#include "ratsim/geometry/angles.h"
#include "ratsim/scenarios/world_setup.h"
#include "ratsim/sim/depth_picture.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;

// Range sensors seen from above, robot at the centre facing up: laser beams grey, their hits
// black, sonar cones' returns red.
cv::Mat RangePicture(const sim::SensorFrame& f, int size_px) {
  cv::Mat img(size_px, size_px, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Point centre(size_px / 2, size_px / 2);
  double max_range = 1;
  for (const auto& r : f.ranges) max_range = std::max(max_range, r.max_range_m);
  const double px_per_m = 0.45 * size_px / max_range;
  auto to_px = [&](double angle, double range) {
    // Robot x (forward) is image up, robot y (left) is image left.
    return cv::Point(static_cast<int>(std::lround(centre.x - range * std::sin(angle) * px_per_m)),
                     static_cast<int>(std::lround(centre.y - range * std::cos(angle) * px_per_m)));
  };
  for (double r = 1; r <= max_range; r += 1) {
    cv::circle(img, centre, static_cast<int>(r * px_per_m), cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
  }
  for (const auto& r : f.ranges) {
    if (r.silent) continue;
    const bool sonar = r.name == "sonar";
    for (size_t i = 0; i < r.ranges_m.size(); ++i) {
      const cv::Point p = to_px(r.angles_rad[i], r.ranges_m[i]);
      if (sonar) {
        cv::line(img, centre, p, cv::Scalar(120, 120, 255), 2, cv::LINE_AA);
        if (!r.no_return[i]) cv::circle(img, p, 5, cv::Scalar(0, 0, 220), 2, cv::LINE_AA);
      } else {
        cv::line(img, centre, p, cv::Scalar(215, 215, 215), 1, cv::LINE_AA);
        if (!r.no_return[i]) cv::circle(img, p, 2, cv::Scalar(0, 0, 0), cv::FILLED, cv::LINE_AA);
      }
    }
  }
  cv::circle(img, centre, 6, cv::Scalar(200, 90, 20), cv::FILLED);
  cv::putText(img, fmt::format("laser (black), sonar (red); rings every 1 m; robot faces up"),
              {8, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return img;
}

// The world as `render` shows it: the options' shadows and backend, no link losses or
// degradations (a sample of what the cameras see).
scenarios::WorldSetup SetUpWorld(const RenderOptions& o, const fs::path& assets) {
  scenarios::WorldSetup setup;
  try {
    setup = scenarios::DefaultWorldSetup(o.world, o.seed, assets, o.variant);
  } catch (const scenarios::ScenarioError& e) {
    throw InputError(e.what());
  }
  setup.simulation.render.shadows = o.shadows;
  try {
    setup.simulation.render_backend = o.render_backend.empty()
                                          ? sim::DefaultRenderBackend()
                                          : sim::RenderBackendFromName(o.render_backend);
  } catch (const sim::SimError& e) {
    throw InputError(e.what());
  }
  setup.simulation.radio.reset();
  for (auto& cam : setup.simulation.cameras) cam.radio_link = false;
  return setup;
}

// The MJCF names its textures by the temporary folder's path; point it at the final one.
void WriteWorldMjcf(const RunFolder& folder, std::string mjcf) {
  const std::string tmp = folder.dir().string(), final_dir = folder.target().string();
  for (size_t pos = 0; (pos = mjcf.find(tmp, pos)) != std::string::npos; pos += final_dir.size()) {
    mjcf.replace(pos, tmp.size(), final_dir);
  }
  WriteTextFile(folder / "world.xml", mjcf);
}

// CAMERA.png (and CAMERA_depth.png for depth cameras) of the sample; returns render.json's
// "cameras".
nlohmann::json WriteCameraPictures(const RunFolder& folder, const sim::SensorFrame& f) {
  nlohmann::json cams = nlohmann::json::array();
  for (const auto& c : f.cameras) {
    if (c.bgr.empty()) continue;
    WritePng(folder / (c.name + ".png"), c.bgr);
    nlohmann::json j = {{"name", c.name}, {"width_px", c.bgr.cols}, {"height_px", c.bgr.rows},
                        {"fault", sim::FrameFaultName(c.fault)},
                        {"pose", {c.pose.x_m, c.pose.y_m, c.pose.z_m, c.pose.yaw_rad()}}};
    if (!c.depth_m.empty()) {
      WritePng(folder / (c.name + "_depth.png"), sim::WriteDepthPicture(c.depth_m, 0.5, 4.5));
      j["depth"] = c.name + "_depth.png";
    }
    cams.push_back(j);
  }
  return cams;
}

// Depth pictures for cameras without depth in the stream: render depth once more.
void WriteExtraDepthPictures(const RunFolder& folder, const std::vector<sim::CameraSpec>& cameras,
                             sim::Renderer& renderer, const sim::World& world) {
  for (const auto& spec : cameras) {
    if (spec.depth) continue;
    sim::RenderOptions ro;
    ro.rgb = false;
    ro.depth = true;
    const int id = world.CameraId(spec.name);
    sim::Frame d;
    if (spec.fisheye) {
      sim::FisheyeRig rig({spec.width_px, spec.height_px, spec.fisheye_fov_deg, 0});
      d = rig.Render(renderer, world, sim::FixedCameraView(world, id), ro);
    } else {
      d = renderer.Render(world, id, spec.width_px, spec.height_px, ro);
    }
    WritePng(folder / (spec.name + "_depth.png"), sim::WriteDepthPicture(d.depth_m, 0.5, 60));
  }
}

// The route sampled every 0.25 m, with its bounding box.
struct RoutePath {
  std::vector<std::array<double, 2>> points;
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
};

RoutePath SampleRoute(const sim::Route& route) {
  RoutePath r;
  for (double s = 0; s <= route.length_m(); s += 0.25) {
    const auto p = route.At(s);
    r.points.push_back({p.x_m, p.y_m});
    r.x0 = std::min(r.x0, p.x_m); r.x1 = std::max(r.x1, p.x_m);
    r.y0 = std::min(r.y0, p.y_m); r.y1 = std::max(r.y1, p.y_m);
  }
  return r;
}

}  // namespace

sim::CameraView TopViewCamera(const sim::Route& route, const sim::World& world) {
  const RoutePath path = SampleRoute(route);
  const double span = std::max(path.x1 - path.x0, path.y1 - path.y0) * 1.25 + 4;
  double fovy = 50;
  double height = 0.5 * span / std::tan(0.5 * fovy * geometry::kPi / 180);
  // Nothing beyond the far clipping plane is drawn: at 50 degrees the suburb's tour (~700 m
  // across) would put the camera ~940 m above a ground that is clipped at 800 m. Stay below the
  // plane (the clip is on depth, so a flat ground is at the camera's height in every pixel) and
  // widen the view instead.
  const double max_height = kTopViewMaxFarShare * sim::FarClip_m(world);
  if (height > max_height) {
    height = max_height;
    fovy = 2 * std::atan(0.5 * span / height) * 180 / geometry::kPi;
  }
  sim::CameraView top;
  top.pos_m = {0.5 * (path.x0 + path.x1), 0.5 * (path.y0 + path.y1), height};
  top.forward = {0, 0, -1};
  top.up = {0, 1, 0};
  top.fovy_deg = fovy;
  return top;
}

namespace {

// Top view: a camera straight down over the route's centre, high enough to see all of it, with
// the route, its start, the vehicle and the base station (if any) drawn on it.
cv::Mat TopView(const RenderOptions& o, const sim::Route& route, const sim::SensorFrame& f,
                sim::Renderer& renderer, const sim::World& world) {
  const RoutePath path = SampleRoute(route);
  const sim::CameraView top = TopViewCamera(route, world);
  const double fovy = top.fovy_deg, height = top.pos_m[2];
  sim::RenderOptions tro;
  tro.depth = false;
  // Worlds keep ceilings and roofs in geom group 2, so a view from above sees inside.
  tro.geomgroup = {true, true, false, false, false, false};
  // The skybox is a sphere round the camera, some 0.7 x the far clip away (HorizonRange_m): from
  // higher up it hides the ground (the suburb's view from 640 m showed only sky). Looking down
  // there is no sky to see.
  tro.skybox = false;
  tro.shadows = o.shadows;
  const int n = o.top_view_px;
  cv::Mat view = renderer.Render(world, top, n, n, tro).bgr;
  const double px = 2 * std::tan(0.5 * fovy * geometry::kPi / 180) / n;  // per metre of height
  auto to_px = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround(0.5 * n + (x - top.pos_m[0]) / height / px)),
                     static_cast<int>(std::lround(0.5 * n - (y - top.pos_m[1]) / height / px)));
  };
  const auto& pts = path.points;
  for (size_t i = 1; i < pts.size(); ++i) {
    cv::line(view, to_px(pts[i - 1][0], pts[i - 1][1]), to_px(pts[i][0], pts[i][1]),
             cv::Scalar(0, 215, 255), 2, cv::LINE_AA);
  }
  cv::circle(view, to_px(pts[0][0], pts[0][1]), 7, cv::Scalar(0, 160, 0), cv::FILLED, cv::LINE_AA);
  cv::circle(view, to_px(f.vehicle.x_m, f.vehicle.y_m), 7, cv::Scalar(0, 0, 230), 2, cv::LINE_AA);
  const int station = mj_name2id(world.model(), mjOBJ_SITE, "base_station");
  if (station >= 0) {
    const mjtNum* p = world.data()->site_xpos + 3 * station;
    cv::drawMarker(view, to_px(p[0], p[1]), cv::Scalar(255, 0, 255), cv::MARKER_TRIANGLE_UP, 18, 3);
  }
  cv::putText(view, fmt::format("{} (seed {}): route {:.0f} m (yellow, start green), vehicle red{}",
                                o.world, o.seed, route.length_m(), station >= 0 ? ", base station magenta" : ""),
              {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  return view;
}

}  // namespace

nlohmann::json RunRender(const RenderOptions& o, const RunFolder& folder) {
  const scenarios::WorldSetup setup = SetUpWorld(o, folder / "assets");
  const auto t0 = std::chrono::steady_clock::now();
  sim::Simulation simulation(setup.simulation);
  const double at = o.at_s >= 0 ? o.at_s : setup.settle_s;
  simulation.AdvanceTo(at);
  const sim::SensorFrame f = simulation.Next();
  const double sample_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  WriteWorldMjcf(folder, setup.simulation.world_mjcf);
  const nlohmann::json cams = WriteCameraPictures(folder, f);
  sim::Renderer& renderer = *simulation.renderer();
  const sim::World& world = simulation.world();
  WriteExtraDepthPictures(folder, setup.simulation.cameras, renderer, world);
  if (!f.ranges.empty()) WritePng(folder / "ranges.png", RangePicture(f, 600));
  const sim::Route route(setup.route.waypoints, setup.route.options);
  WritePng(folder / "top_view.png", TopView(o, route, f, renderer, world));

  const mjModel* m = world.model();
  nlohmann::json out = {
      {"world", o.world}, {"seed", o.seed}, {"variant", o.variant}, {"time_s", f.time_s},
      {"route_length_m", route.length_m()}, {"geoms", m->ngeom}, {"meshes", m->nmesh},
      {"textures", m->ntex}, {"lights", m->nlight}, {"render_backend", renderer.backend()},
      {"cameras", cams},
      {"vehicle", {f.vehicle.x_m, f.vehicle.y_m, f.vehicle.z_m, f.vehicle.yaw_rad()}}};
  WriteTextFile(folder / "render.json", out.dump(2) + "\n");
  out["sample_wall_s"] = sample_s;
  return out;
}

}  // namespace ratsim
