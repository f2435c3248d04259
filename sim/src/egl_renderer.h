// Renderer backend on Mesa's EGL surfaceless platform (llvmpipe, compatibility profile: MuJoCo
// 2.2.2 draws with fixed-function GL). No window or pbuffer: MuJoCo renders into its own FBO.
// libEGL is not linked but loaded when the first EglRenderer is made (see RenderBackend in
// renderer.h for why a process holds one backend only). Not thread-safe: use one renderer per
// thread; several renderers may live in one thread (each call makes its own context current).
#pragma once

#include <memory>

#include "ratsim/sim/renderer.h"

namespace ratsim::sim {

class EglRenderer final : public Renderer {
 public:
  // Throws SimError if libEGL or the surfaceless platform is missing, if EGL fails (with its
  // error code), or if an OSMesa renderer was made in this process.
  explicit EglRenderer(const RendererConfig& config = {});
  ~EglRenderer() override;

  Frame Render(const World& world, int camera_id, int width, int height,
               const RenderOptions& options = {}) override;
  Frame Render(const World& world, const CameraView& view, int width, int height,
               const RenderOptions& options = {}) override;
  using Renderer::Render;
  void UploadHeightField(const World& world, int hfield_id) override;
  void ForgetModel() override;
  std::string backend() const override { return "egl"; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ratsim::sim
