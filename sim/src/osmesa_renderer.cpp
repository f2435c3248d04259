#include "osmesa_renderer.h"

#include <GL/osmesa.h>
#include <dlfcn.h>

#include <vector>

#include "gl_scene.h"

namespace ratsim::sim {

struct OsmesaRenderer::Impl {
  explicit Impl(const RendererConfig& config) : scene(config) {}

  // The window buffer OSMesa draws into is unused (MuJoCo renders into its own FBO) but must
  // exist; it is kept as large as the offscreen buffer, as in the measured setup.
  void MakeCurrent(int width, int height) {
    const size_t need = 4 * static_cast<size_t>(width) * static_cast<size_t>(height);
    if (need > buffer.size() || width != buffer_width || height != buffer_height) {
      buffer.assign(need, 0);
      buffer_width = width;
      buffer_height = height;
    }
    if (!OSMesaMakeCurrent(context, buffer.data(), GL_UNSIGNED_BYTE, width, height)) {
      throw SimError("render: OSMesaMakeCurrent failed");
    }
  }

  Frame Render(const World& world, const detail::ViewRequest& view, int width, int height,
               const RenderOptions& options) {
    detail::CheckImageSize(width, height);
    int off_w = 0, off_h = 0;
    scene.RequiredSize(world.model(), width, height, &off_w, &off_h);
    MakeCurrent(std::max(off_w, buffer_width), std::max(off_h, buffer_height));
    scene.Prepare(world.model(), off_w, off_h);
    return scene.Draw(world, view, width, height, options);
  }

  OSMesaContext context = nullptr;
  std::vector<unsigned char> buffer;
  int buffer_width = 0, buffer_height = 0;
  detail::GlScene scene;
};

OsmesaRenderer::OsmesaRenderer(const RendererConfig& config)
    : impl_(std::make_unique<Impl>(config)) {
  InstallMujocoHandlers();
  detail::ClaimRenderBackend(RenderBackend::kOsmesa, [] {
    // MuJoCo's GL loader prefers eglGetProcAddress wherever it is found in the process; libEGL
    // loaded by some other library would make mjr_makeContext fail with a bare "gladLoadGL error".
    if (dlsym(RTLD_DEFAULT, "eglGetProcAddress")) {
      throw SimError("render: libEGL is loaded in this process; OSMesa cannot be used beside it "
                     "(use the EGL backend: RATSIM_RENDER_BACKEND=egl)");
    }
  });
  // Compatibility profile: MuJoCo 2.2.2's renderer is fixed-function GL.
  impl_->context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (!impl_->context) throw SimError("render: OSMesaCreateContextExt failed");
}

OsmesaRenderer::~OsmesaRenderer() {
  if (impl_->scene.prepared()) {
    try {
      impl_->MakeCurrent(impl_->buffer_width, impl_->buffer_height);
    } catch (const SimError&) {
      // Nothing more to do: the context goes away below with its objects.
    }
    impl_->scene.Release();
  }
  OSMesaDestroyContext(impl_->context);
}

Frame OsmesaRenderer::Render(const World& world, int camera_id, int width, int height,
                             const RenderOptions& options) {
  return impl_->Render(world, detail::ViewRequest::ModelCamera(world, camera_id), width, height,
                       options);
}

Frame OsmesaRenderer::Render(const World& world, const CameraView& camera, int width, int height,
                             const RenderOptions& options) {
  return impl_->Render(world, detail::ViewRequest::Free(camera), width, height, options);
}

void OsmesaRenderer::UploadHeightField(const World& world, int hfield_id) {
  if (impl_->scene.prepared()) impl_->MakeCurrent(impl_->buffer_width, impl_->buffer_height);
  impl_->scene.UploadHeightField(world.model(), hfield_id);
}

void OsmesaRenderer::ForgetModel() {
  if (!impl_->scene.prepared()) return;
  impl_->MakeCurrent(impl_->buffer_width, impl_->buffer_height);
  impl_->scene.Release();
}

}  // namespace ratsim::sim
