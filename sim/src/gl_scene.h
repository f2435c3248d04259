// Backend-independent half of the renderers: MuJoCo's abstract scene, its GL context
// (mjrContext), drawing and read-back. Every call needs the backend's GL context current.
#pragma once

#include <mujoco/mujoco.h>

#include <functional>
#include <vector>

#include "frustum_cull.h"
#include "ratsim/sim/renderer.h"

namespace ratsim::sim::detail {

// Throws SimError unless 1 <= width, height <= kMaxImageSide.
void CheckImageSize(int width, int height);
// Throws SimError naming the world unless 0 <= camera_id < ncam.
void CheckCameraId(const World& world, int camera_id);

// The process-wide backend latch (renderer.cpp). The first claim takes the process for `backend`,
// running `first_claim` under the latch's lock (if it throws, the process stays unclaimed); later
// claims of the same backend return at once; a claim of the other backend throws SimError.
void ClaimRenderBackend(RenderBackend backend, const std::function<void()>& first_claim = {});

struct ViewRequest {
  int camera_id = -1;  // >= 0: a model camera; otherwise `free_view`
  CameraView free_view;

  // Model camera camera_id of world; throws SimError naming the world for a bad id.
  static ViewRequest ModelCamera(const World& world, int camera_id);
  static ViewRequest Free(const CameraView& view);
};

class GlScene {
 public:
  explicit GlScene(const RendererConfig& config);
  ~GlScene();
  GlScene(const GlScene&) = delete;
  GlScene& operator=(const GlScene&) = delete;

  // Offscreen buffer size the next Prepare() needs: the current one grown to the request, or the
  // request alone for a different model.
  void RequiredSize(const mjModel* m, int width, int height, int* off_width,
                    int* off_height) const;
  // Builds (or keeps) the mjrContext and scene for m with at least the given offscreen size.
  void Prepare(const mjModel* m, int off_width, int off_height);
  Frame Draw(const World& world, const ViewRequest& view, int width, int height,
             const RenderOptions& options);
  void UploadHeightField(const mjModel* m, int hfield_id);
  // Frees the GL objects (context current) or just forgets them (context already gone).
  void Release();
  bool prepared() const { return prepared_; }

 private:
  // What identifies "the same model": its address and sizes. A different model loaded at a freed
  // model's address with equal sizes is not detected (Renderer::ForgetModel covers that).
  struct ModelKey {
    const mjModel* ptr = nullptr;
    int nbuffer = 0, ngeom = 0, nmesh = 0, ntex = 0, nmat = 0, nhfield = 0, nskin = 0;
    bool operator==(const ModelKey& o) const;
  };
  static ModelKey KeyOf(const mjModel* m);

  RendererConfig config_;
  bool prepared_ = false;
  ModelKey key_;
  int off_width_ = 0, off_height_ = 0;
  mjrContext con_;
  mjvScene scn_;
  GeomBounds bounds_;  // of the prepared model, for frustum culling
  std::vector<unsigned char> rgb_;
  std::vector<float> depth_;
};

}  // namespace ratsim::sim::detail
