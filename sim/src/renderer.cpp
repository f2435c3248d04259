#include "ratsim/sim/renderer.h"

#include <cmath>
#include <cstdlib>
#include <mutex>
#include <optional>

#include "gl_scene.h"
#include "egl_renderer.h"
#include "osmesa_renderer.h"

namespace ratsim::sim {

namespace detail {

void ClaimRenderBackend(RenderBackend backend, const std::function<void()>& first_claim) {
  static std::mutex mutex;
  static std::optional<RenderBackend> holder;
  const std::lock_guard<std::mutex> lock(mutex);
  if (holder == backend) return;
  if (holder) {
    if (*holder == RenderBackend::kEgl) {
      throw SimError("render: the EGL backend is loaded in this process; OSMesa cannot be used "
                     "beside it (MuJoCo's GL loader would take EGL's entry points)");
    }
    throw SimError("render: an OSMesa renderer was made in this process; the EGL backend cannot "
                   "be used beside it (MuJoCo's GL loader shares one function table)");
  }
  if (first_claim) first_claim();
  holder = backend;
}

}  // namespace detail

RenderBackend RenderBackendFromName(const std::string& name) {
  if (name == "osmesa") return RenderBackend::kOsmesa;
  if (name == "egl") return RenderBackend::kEgl;
  throw SimError("render backend: unknown name \"" + name + "\" (osmesa or egl)");
}

std::string RenderBackendName(RenderBackend backend) {
  switch (backend) {
    case RenderBackend::kOsmesa: return "osmesa";
    case RenderBackend::kEgl: return "egl";
  }
  throw SimError("render backend: unknown value " + std::to_string(static_cast<int>(backend)));
}

RenderBackend DefaultRenderBackend() {
  const char* env = std::getenv("RATSIM_RENDER_BACKEND");
  if (!env || !*env) return RenderBackend::kOsmesa;
  try {
    return RenderBackendFromName(env);
  } catch (const SimError&) {
    throw SimError(std::string("RATSIM_RENDER_BACKEND: unknown render backend \"") + env +
                   "\" (osmesa or egl)");
  }
}

std::unique_ptr<Renderer> MakeRenderer(RenderBackend backend, const RendererConfig& config) {
  switch (backend) {
    case RenderBackend::kOsmesa:
      return std::make_unique<OsmesaRenderer>(config);
    case RenderBackend::kEgl:
      return std::make_unique<EglRenderer>(config);
  }
  throw SimError("render: unknown backend " + std::to_string(static_cast<int>(backend)));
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
  // Image-plane coordinates at unit distance; one pixel is 2 tan(fovy/2) / height, or the
  // window's height / height about the window's centre.
  double px = 2.0 * std::tan(view.fovy_deg * mjPI / 360.0) / height, cx = 0, cy = 0;
  if (view.window) {
    px = (view.window->top - view.window->bottom) / height;
    cx = 0.5 * (view.window->left + view.window->right);
    cy = 0.5 * (view.window->bottom + view.window->top);
  }
  const double x = (col - 0.5 * width) * px + cx;
  const double y = (0.5 * height - row) * px + cy;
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
