#include "gl_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <opencv2/imgproc.hpp>

#include "parallel_rows.h"

#include "ratsim/geometry/vector.h"

namespace ratsim::sim::detail {
namespace {

constexpr int kMaxImageSide = 8192;
// Depth pictures from this many pixels up are converted on OpenCV's threads.
constexpr size_t kParallelDepthPixels = size_t{1} << 15;

geometry::Vector3 Normalised(const geometry::Vector3& v) {
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (!(n > 0) || !std::isfinite(n)) throw SimError("camera view: zero or non-finite direction");
  return {v[0] / n, v[1] / n, v[2] / n};
}


// Replaces the camera mjv_updateScene computed with a free pinhole camera; the frustum is built the
// way mjv_updateCamera builds it for model cameras so depth conversion is the same.
void SetFreeCamera(const CameraView& view, double near_m, double far_m, int width, int height,
                   mjvScene* scn) {
  if (!view.window && !(view.fovy_deg > 0 && view.fovy_deg < 180)) {
    throw SimError("camera view: fovy_deg must be in (0, 180), got " +
                   std::to_string(view.fovy_deg));
  }
  const geometry::Vector3 fwd = Normalised(geometry::ToVector3(view.forward));
  // Throws if up is parallel to forward.
  const geometry::Vector3 right = Normalised(geometry::Cross(fwd, geometry::ToVector3(view.up)));
  const geometry::Vector3 up = geometry::Cross(right, fwd);
  // mjr_render derives the horizontal extent from the viewport's aspect about frustum_center.
  double center = 0, bottom = 0, top = 0;
  if (view.window) {
    const ImageWindow& w = *view.window;
    const double span_x = w.right - w.left, span_y = w.top - w.bottom;
    if (!(span_x > 0) || !(span_y > 0) || !std::isfinite(span_x) || !std::isfinite(span_y) ||
        std::abs(span_x * height - span_y * width) > 1e-9 * span_x * height) {
      throw SimError("camera view: window " + std::to_string(span_x) + " x " +
                     std::to_string(span_y) + " does not have the image's aspect " +
                     std::to_string(width) + "x" + std::to_string(height));
    }
    center = near_m * 0.5 * (w.left + w.right);
    bottom = near_m * w.bottom;
    top = near_m * w.top;
  } else {
    top = near_m * std::tan(view.fovy_deg * mjPI / 360.0);
    bottom = -top;
  }
  for (mjvGLCamera& c : scn->camera) {
    for (int i = 0; i < 3; ++i) {
      c.pos[i] = static_cast<float>(view.pos_m[static_cast<size_t>(i)]);
      c.forward[i] = static_cast<float>(fwd[i]);
      c.up[i] = static_cast<float>(up[i]);
    }
    c.frustum_center = static_cast<float>(center);
    c.frustum_bottom = static_cast<float>(bottom);
    c.frustum_top = static_cast<float>(top);
    c.frustum_near = static_cast<float>(near_m);
    c.frustum_far = static_cast<float>(far_m);
  }
  // The headlight rides on the camera: move it with the replacement.
  for (int i = 0; i < scn->nlight; ++i) {
    mjvLight& l = scn->lights[i];
    if (!l.headlight) continue;
    std::copy(scn->camera[0].pos, scn->camera[0].pos + 3, l.pos);
    std::copy(scn->camera[0].forward, scn->camera[0].forward + 3, l.dir);
  }
}

}  // namespace

void CheckImageSize(int width, int height) {
  if (width < 1 || height < 1 || width > kMaxImageSide || height > kMaxImageSide) {
    throw SimError("render: image size " + std::to_string(width) + "x" + std::to_string(height) +
                   " outside 1.." + std::to_string(kMaxImageSide));
  }
}

void CheckCameraId(const World& world, int camera_id) {
  const int ncam = world.model()->ncam;
  if (camera_id < 0 || camera_id >= ncam) {
    throw SimError(world.source() + ": no camera with id " + std::to_string(camera_id) +
                   " (the model has " + std::to_string(ncam) + ")");
  }
}

ViewRequest ViewRequest::ModelCamera(const World& world, int camera_id) {
  CheckCameraId(world, camera_id);
  ViewRequest r;
  r.camera_id = camera_id;
  return r;
}

ViewRequest ViewRequest::Free(const CameraView& view) {
  ViewRequest r;
  r.free_view = view;
  return r;
}

bool GlScene::ModelKey::operator==(const ModelKey& o) const {
  return ptr == o.ptr && nbuffer == o.nbuffer && ngeom == o.ngeom && nmesh == o.nmesh &&
         ntex == o.ntex && nmat == o.nmat && nhfield == o.nhfield && nskin == o.nskin;
}

GlScene::ModelKey GlScene::KeyOf(const mjModel* m) {
  return {m, m->nbuffer, m->ngeom, m->nmesh, m->ntex, m->nmat, m->nhfield, m->nskin};
}

GlScene::GlScene(const RendererConfig& config) : config_(config) {
  mjr_defaultContext(&con_);
  mjv_defaultScene(&scn_);
}

GlScene::~GlScene() {
  // The owner calls Release() with its context current; this only catches a missed call.
  if (prepared_) Release();
}

void GlScene::RequiredSize(const mjModel* m, int width, int height, int* off_width,
                           int* off_height) const {
  const bool same = prepared_ && KeyOf(m) == key_;
  *off_width = same ? std::max(off_width_, width) : width;
  *off_height = same ? std::max(off_height_, height) : height;
}

void GlScene::Prepare(const mjModel* m, int off_width, int off_height) {
  if (prepared_ && KeyOf(m) == key_ && off_width <= off_width_ && off_height <= off_height_) return;
  Release();
  // A shallow copy carries the buffer size and quality settings into mjr_makeContext without
  // writing to the caller's model (mjr_makeContext only reads it and keeps no pointer).
  mjModel sized = *m;
  sized.vis.global.offwidth = off_width;
  sized.vis.global.offheight = off_height;
  if (config_.msaa_samples >= 0) sized.vis.quality.offsamples = config_.msaa_samples;
  if (config_.shadow_map_px > 0) sized.vis.quality.shadowsize = config_.shadow_map_px;
  mjr_defaultContext(&con_);
  mjr_makeContext(&sized, &con_, mjFONTSCALE_50);
  if (con_.offWidth < off_width || con_.offHeight < off_height) {
    mjr_freeContext(&con_);
    throw SimError("render: offscreen buffer " + std::to_string(off_width) + "x" +
                   std::to_string(off_height) + " not available");
  }
  // Room for every model geom plus decor (tendons, skins); sites are never drawn.
  mjv_defaultScene(&scn_);
  mjv_makeScene(m, &scn_, std::max(1000, 2 * m->ngeom + 500));
  bounds_.Build(m);
  key_ = KeyOf(m);
  off_width_ = off_width;
  off_height_ = off_height;
  prepared_ = true;
}

void GlScene::Release() {
  if (!prepared_) return;
  mjr_freeContext(&con_);
  mjv_freeScene(&scn_);
  mjr_defaultContext(&con_);
  mjv_defaultScene(&scn_);
  bounds_.Clear();
  prepared_ = false;
  key_ = {};
  off_width_ = off_height_ = 0;
}

void GlScene::UploadHeightField(const mjModel* m, int hfield_id) {
  if (hfield_id < 0 || hfield_id >= m->nhfield) {
    throw SimError("render: no height field with id " + std::to_string(hfield_id));
  }
  if (prepared_ && KeyOf(m) == key_) {
    mjr_uploadHField(m, &con_, hfield_id);
    bounds_.UpdateHeightField(m, hfield_id);
  }
  // Otherwise the next Prepare() uploads the current data anyway.
}

Frame GlScene::Draw(const World& world, const ViewRequest& view, int width, int height,
                    const RenderOptions& options) {
  const mjModel* m = world.model();
  // mjv_updateScene takes a non-const mjData but only reads the state (it may bump a warning
  // counter when the scene is full).
  mjData* d = const_cast<mjData*>(world.data());

  mjvCamera cam;
  mjv_defaultCamera(&cam);
  if (view.camera_id >= 0) {
    cam.type = mjCAMERA_FIXED;
    cam.fixedcamid = view.camera_id;
  }
  mjvOption opt;
  mjv_defaultOption(&opt);
  for (int g = 0; g < mjNGROUP; ++g) {
    opt.geomgroup[g] = options.geomgroup[static_cast<size_t>(g)] ? 1 : 0;
    opt.sitegroup[g] = 0;  // site markers are not part of a sensor image
  }
  mjvPerturb pert;
  mjv_defaultPerturb(&pert);
  mjv_updateScene(m, d, &opt, &pert, &cam, mjCAT_ALL, &scn_);
  if (view.camera_id < 0) {
    SetFreeCamera(view.free_view, NearClip_m(world), FarClip_m(world), width, height, &scn_);
  }
  scn_.stereo = mjSTEREO_NONE;
  scn_.flags[mjRND_SHADOW] = options.shadows ? 1 : 0;
  scn_.flags[mjRND_SKYBOX] = options.skybox ? 1 : 0;
  scn_.flags[mjRND_REFLECTION] = options.reflections ? 1 : 0;
  RenderStats stats;
  stats.geoms_in_scene = scn_.ngeom;
  if (options.frustum_culling) {
    CullContext cull;
    cull.aspect = static_cast<double>(width) / height;
    cull.shadows = scn_.flags[mjRND_SHADOW] && con_.shadowFBO;
    cull.shadow_clip_m = con_.shadowClip;
    cull.shadow_scale = con_.shadowScale;
    cull.shadow_size_px = con_.shadowSize;
    stats.geoms_culled = CullOutsideFrustum(m, bounds_, cull, &scn_);
  }

  const mjrRect viewport{0, 0, width, height};
  mjr_setBuffer(mjFB_OFFSCREEN, &con_);
  mjr_render(viewport, &scn_, &con_);
  const size_t n = static_cast<size_t>(width) * static_cast<size_t>(height);
  rgb_.resize(options.rgb ? 3 * n : 0);
  depth_.resize(options.depth ? n : 0);
  mjr_readPixels(options.rgb ? rgb_.data() : nullptr, options.depth ? depth_.data() : nullptr,
                 viewport, &con_);

  // GL rows run bottom-up and colour is RGB; OpenCV wants top-down BGR.
  Frame out;
  out.stats = stats;
  if (options.rgb) {
    const cv::Mat gl_rgb(height, width, CV_8UC3, rgb_.data());
    cv::Mat upright;
    cv::flip(gl_rgb, upright, 0);
    cv::cvtColor(upright, out.bgr, cv::COLOR_RGB2BGR);
  }
  if (options.depth) {
    const double near_m = NearClip_m(world), far_m = FarClip_m(world);
    const double horizon_m = HorizonRange_m(world);
    // Image-plane step per pixel at unit depth and the image centre's offset from the axis:
    // range = depth * sqrt(1 + x^2 + y^2).
    double px = 0, cx = 0, cy = 0;
    const std::optional<ImageWindow>& window = view.free_view.window;
    if (view.camera_id < 0 && window) {
      px = (window->top - window->bottom) / height;
      cx = 0.5 * (window->left + window->right);
      cy = 0.5 * (window->bottom + window->top);
    } else {
      const double fovy_deg =
          view.camera_id >= 0 ? m->cam_fovy[view.camera_id] : view.free_view.fovy_deg;
      px = 2.0 * std::tan(fovy_deg * mjPI / 360.0) / height;
    }
    const float inf = std::numeric_limits<float>::infinity();
    out.depth_m.create(height, width, CV_32FC1);
    // Each pixel on its own: rows in parallel on OpenCV's threads for a large picture (the lab's
    // 640x480), the same values in any order.
    const auto convert_rows = [&](const cv::Range& rows) {
      for (int r = rows.start; r < rows.end; ++r) {
        const float* src = depth_.data() + static_cast<size_t>(height - 1 - r) * width;
        float* dst = out.depth_m.ptr<float>(r);
        const double y = (0.5 * height - (r + 0.5)) * px + cy;
        for (int c = 0; c < width; ++c) {
          if (src[c] >= 1.0f) {
            dst[c] = inf;
            continue;
          }
          const double z = MetricDepth(src[c], near_m, far_m);
          const double x = (c + 0.5 - 0.5 * width) * px + cx;
          dst[c] = z * std::sqrt(1 + x * x + y * y) > horizon_m ? inf : static_cast<float>(z);
        }
      }
    };
    if (static_cast<size_t>(width) * height >= kParallelDepthPixels) {
      ParallelRows(cv::Range(0, height), convert_rows);
    } else {
      convert_rows(cv::Range(0, height));
    }
  }
  return out;
}

}  // namespace ratsim::sim::detail
