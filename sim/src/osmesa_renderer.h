// Renderer backend on OSMesa (software llvmpipe, compatibility profile: MuJoCo 2.2.2 draws with
// fixed-function GL). Not thread-safe: use one renderer per thread; several renderers may live in
// one thread (each call makes its own context current).
#pragma once

#include <memory>

#include "ratsim/sim/renderer.h"

namespace ratsim::sim {

class OsmesaRenderer final : public Renderer {
 public:
  explicit OsmesaRenderer(const RendererConfig& config = {});
  ~OsmesaRenderer() override;

  Frame Render(const World& world, int camera_id, int width, int height,
               const RenderOptions& options = {}) override;
  Frame Render(const World& world, const CameraView& view, int width, int height,
               const RenderOptions& options = {}) override;
  using Renderer::Render;
  void UploadHeightField(const World& world, int hfield_id) override;
  void ForgetModel() override;
  std::string backend() const override { return "osmesa"; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ratsim::sim
