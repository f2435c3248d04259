// View-frustum culling of MuJoCo's abstract scene: after mjv_updateScene and before mjr_render,
// drop every geom that cannot put a pixel into this render. On llvmpipe a render costs in
// proportion to the geometry submitted, so a camera that sees a corner of a large world should
// not pay for all of it. Only geoms provably outside are removed and the order of the rest is
// kept, so the image is the same bytes as without culling.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <vector>

namespace ratsim::sim::detail {

// An axis-aligned box in a geom's own frame: centre and half extents.
struct LocalBox {
  std::array<double, 3> centre = {0, 0, 0};
  std::array<double, 3> half = {-1, -1, -1};  // negative: no box known
  bool known() const { return half[0] >= 0; }
};

// Boxes of the model's meshes (from their compiled vertices) and height fields (from their
// sizes and elevation data, sides and base included) in the frame they are drawn in. Kept per
// model; a height field's box is refreshed whenever its data is pushed to the GL context.
class GeomBounds {
 public:
  void Build(const mjModel* m);
  void UpdateHeightField(const mjModel* m, int hfield_id);
  void Clear();
  const LocalBox& Mesh(int mesh_id) const;
  const LocalBox& HeightField(int hfield_id) const;

 private:
  std::vector<LocalBox> mesh_, hfield_;
  LocalBox unknown_;
};

// What the culling needs of the GL context and viewport.
struct CullContext {
  double aspect = 1;         // viewport width / height (mjr_render widens the frustum to it)
  bool shadows = false;      // the shadow pass runs (flag on and a shadow buffer exists)
  double shadow_clip_m = 0;  // mjrContext::shadowClip: half size of a directional shadow map
  double shadow_scale = 0;   // mjrContext::shadowScale: spot shadow field of view / cutoff
  int shadow_size_px = 0;    // mjrContext::shadowSize
};

// Removes from `scn` (in place, order kept) every geom that lies entirely outside the view
// frustum of scn->camera (averaged, as mjr_render does without stereo), is not seen in the
// scene's planar reflection, and with shadows on casts no shadow into the frustum. Bounds: the
// model's geom_rbound sphere and a box in the geom frame (meshes, height fields, primitives),
// whichever is tighter (a finite plane: its grid's rectangle). Kept whatever they are: infinite
// planes and planes seen from behind, transparent geoms (mjr_render sorts them), the reflecting
// geom, labelled geoms, and anything without a bound (decor other than primitives, skins, lines).
// Lights and the skybox are not geoms and stay. Returns the number removed.
int CullOutsideFrustum(const mjModel* m, const GeomBounds& bounds, const CullContext& ctx,
                       mjvScene* scn);

}  // namespace ratsim::sim::detail
