// Off-screen rendering of a World into OpenCV images: colour (8UC3, BGR, top row first) and metric
// depth (32FC1, metres along the camera's forward axis). One GL context per renderer; the backend
// (OSMesa or Mesa's EGL surfaceless platform, which survives Mesa >= 25.1 dropping OSMesa) is
// hidden behind the Renderer interface.
#pragma once

#include <mujoco/mujoco.h>
#include <opencv2/core.hpp>

#include <array>
#include <memory>
#include <optional>
#include <string>

#include "ratsim/sim/world.h"

namespace ratsim::sim {

struct RenderOptions {
  bool shadows = false;      // shadow maps are llvmpipe's main cost (about 3x slower outdoors)
  bool skybox = true;        // the skybox is unlit: switch it off for darkness
  bool reflections = true;   // MuJoCo's planar reflections (material reflectance > 0)
  bool rgb = true;           // read back colour
  bool depth = true;         // read back depth (nearly free)
  // Geom groups drawn (MuJoCo's default: 0-2). Vehicles put their own geoms in
  // kVehicleGeomGroup (3, see vehicles.h), so on-board cameras do not see the robot.
  std::array<bool, mjNGROUP> geomgroup = {true, true, true, false, false, false};
  // Leave out of each render the geoms entirely outside its view frustum (and casting no shadow
  // or reflection into it). The image is the same bytes either way; llvmpipe's cost per render
  // grows with the geometry submitted, so views of a part of a tiled world get cheaper.
  bool frustum_culling = true;
};

// The part of the image plane at unit distance along forward (x right, y up) that an off-axis
// image spans, e.g. the used part of a wide-angle rig's cube face. Pixels stay square, so
// (right - left) / (top - bottom) must equal the image's width / height.
struct ImageWindow {
  double left = -1, right = 1, bottom = -1, top = 1;
};

// A pinhole camera anywhere in the world, MuJoCo's convention: looks along `forward`, image up is
// `up`, right is forward x up. fovy is the vertical field of view; pixels are square.
struct CameraView {
  std::array<double, 3> pos_m = {0, 0, 0};
  std::array<double, 3> forward = {1, 0, 0};  // need not be unit; normalised on use
  std::array<double, 3> up = {0, 0, 1};       // made orthogonal to forward on use
  double fovy_deg = 45;
  std::optional<ImageWindow> window;  // set: an off-axis image over this window; fovy ignored
};

// What one render submitted (for a composed frame such as a fisheye: summed over its renders).
struct RenderStats {
  int geoms_in_scene = 0;  // geoms mjv_updateScene produced
  int geoms_culled = 0;    // of those, left out by frustum culling
};

struct Frame {
  cv::Mat bgr;      // CV_8UC3, BGR, row 0 is the top of the image; empty if not requested
  // CV_32FC1; +inf (as in REP 118) where no surface is nearer than HorizonRange_m (sky).
  cv::Mat depth_m;
  RenderStats stats;
};

struct RendererConfig {
  // Multisampling. 0 by default: with MSAA the depth read back is one sample's (4x: 0.375 px off
  // the pixel centre, measured as a 1 % depth error on a floor at grazing view) and llvmpipe
  // renders at half the rate. -1: the model's <quality offsamples> (MuJoCo's default 4).
  int msaa_samples = 0;
  int shadow_map_px = -1;  // -1: the model's <quality shadowsize> (MuJoCo default 4096)
};

class Renderer {
 public:
  virtual ~Renderer() = default;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // A camera of the model by id. Throws SimError for an unknown id or a bad size.
  virtual Frame Render(const World& world, int camera_id, int width, int height,
                       const RenderOptions& options = {}) = 0;
  // A free camera (e.g. the faces of a wide-angle rig). Same near/far planes as model cameras
  // (znear/zfar * extent), so depth means the same thing. Throws SimError for a window whose
  // aspect differs from width / height.
  virtual Frame Render(const World& world, const CameraView& view, int width, int height,
                       const RenderOptions& options = {}) = 0;
  Frame Render(const World& world, const std::string& camera_name, int width, int height,
               const RenderOptions& options = {}) {
    return Render(world, world.CameraId(camera_name), width, height, options);
  }

  // Heightfield data changed after loading (m->hfield_data): push it to this renderer's context.
  virtual void UploadHeightField(const World& world, int hfield_id) = 0;
  // Drop the GL resources of the current model (they are rebuilt on the next Render). Needed only
  // if a model's textures or meshes were edited in place, which the renderer cannot detect.
  virtual void ForgetModel() = 0;
  virtual std::string backend() const = 0;

 protected:
  Renderer() = default;
};

// The backend is chosen once per process: MuJoCo's GL loader takes eglGetProcAddress from the
// whole process when it finds it, so once libEGL is loaded OSMesa contexts cannot load GL, and the
// loader's function table is shared by every context. The first renderer created claims the
// process for its backend; creating one of the other backend afterwards throws SimError.
enum class RenderBackend { kOsmesa, kEgl };
// "osmesa" or "egl"; throws SimError naming any other value.
RenderBackend RenderBackendFromName(const std::string& name);
std::string RenderBackendName(RenderBackend backend);
// From environment variable RATSIM_RENDER_BACKEND ("osmesa" or "egl"; unset or empty: osmesa).
// Throws SimError naming the variable and its value if it is set to anything else.
RenderBackend DefaultRenderBackend();
// Throws SimError if the backend cannot create a context or the process holds the other backend.
// The default argument is read from the environment at each call.
std::unique_ptr<Renderer> MakeRenderer(RenderBackend backend = DefaultRenderBackend(),
                                       const RendererConfig& config = {});

// The pose and field of view of model camera `camera_id` in the world's current state.
CameraView FixedCameraView(const World& world, int camera_id);

// Direction through pixel (col, row) (row 0 at the top; pixel centres at +0.5) scaled so that its
// component along forward is 1: the surface point is pos + depth_m * dir, the range along the
// ray is depth_m * |dir|.
std::array<double, 3> PixelDirection(const CameraView& view, int width, int height, double col,
                                     double row);

// The depth-buffer conversion of MuJoCo 2.2.2 (standard, not reversed Z).
double MetricDepth(double buffer_depth, double near_m, double far_m);
// Near and far clip planes of the world's cameras: znear/zfar * stat.extent.
double NearClip_m(const World& world);
double FarClip_m(const World& world);
// Range along a pixel ray beyond which depth is +inf: MuJoCo draws the skybox as a sphere about
// the camera at 0.70-0.76 of the far plane (measured), hiding anything further; the same cut is
// applied without the skybox so depth does not depend on it.
double HorizonRange_m(const World& world);

}  // namespace ratsim::sim
