#include "ratsim/sim/renderer.h"

#include <cmath>

#include "ratsim/sim/osmesa_renderer.h"

namespace ratsim::sim {

std::unique_ptr<Renderer> MakeRenderer(RenderBackend backend, const RendererConfig& config) {
  switch (backend) {
    case RenderBackend::kOsmesa:
      return std::make_unique<OsmesaRenderer>(config);
  }
  throw SimError("render: unknown backend");
}

CameraView FixedCameraView(const World& world, int camera_id) {
  const mjModel* m = world.model();
  const mjData* d = world.data();
  if (camera_id < 0 || camera_id >= m->ncam) {
    throw SimError(world.source() + ": no camera with id " + std::to_string(camera_id));
  }
  const mjtNum* p = d->cam_xpos + 3 * camera_id;
  const mjtNum* x = d->cam_xmat + 9 * camera_id;  // row-major; columns are the camera axes
  CameraView v;
  v.pos_m = {p[0], p[1], p[2]};
  v.forward = {-x[2], -x[5], -x[8]};  // MuJoCo cameras look along their -z axis
  v.up = {x[1], x[4], x[7]};
  v.fovy_deg = m->cam_fovy[camera_id];
  return v;
}

std::array<double, 3> PixelDirection(const CameraView& view, int width, int height, double col,
                                     double row) {
  auto unit = [](std::array<double, 3> a) {
    const double n = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    return std::array<double, 3>{a[0] / n, a[1] / n, a[2] / n};
  };
  const auto f = unit(view.forward);
  const std::array<double, 3> r0 = {f[1] * view.up[2] - f[2] * view.up[1],
                                    f[2] * view.up[0] - f[0] * view.up[2],
                                    f[0] * view.up[1] - f[1] * view.up[0]};
  const auto r = unit(r0);
  const std::array<double, 3> u = {r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2],
                                   r[0] * f[1] - r[1] * f[0]};
  // Image-plane coordinates at unit distance; one pixel is 2 tan(fovy/2) / height.
  const double px = 2.0 * std::tan(view.fovy_deg * mjPI / 360.0) / height;
  const double x = (col - 0.5 * width) * px;
  const double y = (0.5 * height - row) * px;
  return {f[0] + x * r[0] + y * u[0], f[1] + x * r[1] + y * u[1], f[2] + x * r[2] + y * u[2]};
}

double MetricDepth(double buffer_depth, double near_m, double far_m) {
  return near_m * far_m / (far_m - buffer_depth * (far_m - near_m));
}

double NearClip_m(const World& world) {
  const mjModel* m = world.model();
  return static_cast<double>(m->vis.map.znear) * m->stat.extent;
}

double FarClip_m(const World& world) {
  const mjModel* m = world.model();
  return static_cast<double>(m->vis.map.zfar) * m->stat.extent;
}

double HorizonRange_m(const World& world) { return 0.69 * FarClip_m(world); }

}  // namespace ratsim::sim
