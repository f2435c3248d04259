#include "frustum_cull.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ratsim/geometry/vector.h"

namespace ratsim::sim::detail {
namespace {

using V3 = geometry::Vector3;
using geometry::Cross;
using geometry::Dot;
using geometry::Norm;
using geometry::Unit;

V3 Add(const V3& a, const V3& b, double k = 1) {
  return {a[0] + k * b[0], a[1] + k * b[1], a[2] + k * b[2]};
}
V3 Of(const float* f) { return {f[0], f[1], f[2]}; }

// Inside: n . p + d >= 0.
struct Plane {
  V3 n;
  double d = 0;
  double At(const V3& p) const { return Dot(n, p) + d; }
};

// A geom's convex bounds in world coordinates: a sphere and/or an oriented box, each containing
// everything mjr_render draws for it.
struct Bound {
  bool sphere = false;
  V3 sphere_centre = V3::Zero();
  double radius = 0;
  bool box = false;
  V3 box_centre = V3::Zero();
  std::array<V3, 3> axes{V3::Zero(), V3::Zero(), V3::Zero()};  // unit
  V3 half = V3::Zero();

  bool any() const { return sphere || box; }
  V3 centre() const { return box ? box_centre : sphere_centre; }
  double size() const { return box ? Norm(half) : radius; }

  // Largest value of plane.At over the bound: below zero, all of it is outside the plane.
  double MaxAlong(const Plane& p) const {
    double best = std::numeric_limits<double>::infinity();
    if (sphere) best = std::min(best, p.At(sphere_centre) + radius);
    if (box) {
      double r = 0;
      for (int i = 0; i < 3; ++i) r += half[i] * std::abs(Dot(p.n, axes[i]));
      best = std::min(best, p.At(box_centre) + r);
    }
    return best;
  }

  // Mirror image through the plane through `point` with unit normal `normal`.
  Bound Mirrored(const V3& point, const V3& normal) const {
    auto reflect_point = [&](const V3& c) {
      return Add(c, normal, -2 * Dot(Add(c, point, -1), normal));
    };
    Bound b = *this;
    b.sphere_centre = reflect_point(sphere_centre);
    b.box_centre = reflect_point(box_centre);
    for (V3& a : b.axes) a = Add(a, normal, -2 * Dot(a, normal));
    return b;
  }
};

// Half extents of the builtin shapes as mjr_render scales them by mjvGeom::size.
bool PrimitiveHalf(int type, const float* size, V3* half) {
  switch (type) {
    case mjGEOM_SPHERE:
    case mjGEOM_ELLIPSOID:
    case mjGEOM_BOX:
    case mjGEOM_CYLINDER:
      *half = {size[0], size[1], size[2]};
      return true;
    case mjGEOM_CAPSULE:  // a cylinder of half length size[2] with caps of radius size[0]
      *half = {size[0], size[1], static_cast<double>(size[2]) + size[0]};
      return true;
    default:
      return false;
  }
}

Bound BoundOf(const mjModel* m, const GeomBounds& bounds, const mjvGeom& g) {
  Bound b;
  const V3 pos = Of(g.pos);
  std::array<V3, 3> axes;
  for (int i = 0; i < 3; ++i) axes[i] = Unit({g.mat[i], g.mat[3 + i], g.mat[6 + i]});
  auto set_box = [&](const V3& local_centre, const V3& half) {
    b.box = true;
    b.axes = axes;
    b.half = half;
    b.box_centre = pos;
    for (int i = 0; i < 3; ++i) b.box_centre = Add(b.box_centre, axes[i], local_centre[i]);
  };
  const bool model_geom = g.objtype == mjOBJ_GEOM && g.objid >= 0 && g.objid < m->ngeom &&
                          m->geom_type[g.objid] == g.type;
  if (model_geom) {
    const int id = g.objid;
    if (m->geom_rbound[id] > 0) {
      b.sphere = true;
      b.sphere_centre = pos;
      b.radius = m->geom_rbound[id];
    }
    const int data = m->geom_dataid[id];
    if (g.type == mjGEOM_MESH || g.type == mjGEOM_HFIELD) {
      const LocalBox& lb = g.type == mjGEOM_MESH ? bounds.Mesh(data) : bounds.HeightField(data);
      if (lb.known()) set_box(geometry::ToVector3(lb.centre), geometry::ToVector3(lb.half));
      return b;
    }
  } else if (g.type == mjGEOM_MESH || g.type == mjGEOM_HFIELD) {
    return b;  // decor meshes: no bound taken
  }
  V3 half;
  if (PrimitiveHalf(g.type, g.size, &half)) {
    set_box({0, 0, 0}, half);
  } else if (g.type == mjGEOM_PLANE && g.size[0] > 0 && g.size[1] > 0) {
    set_box({0, 0, 0}, {g.size[0], g.size[1], 0});  // a finite plane's grid spans +-size
  }
  return b;
}

// mjr_render's isBehind, in its float arithmetic.
bool IsBehind(const float* headpos, const float* pos, const float* mat) {
  return (headpos[0] - pos[0]) * mat[2] + (headpos[1] - pos[1]) * mat[5] +
             (headpos[2] - pos[2]) * mat[8] <
         0.0f;
}

// The six planes of the frustum mjr_render sets up (setView, mono) for a viewport of `aspect`.
std::array<Plane, 6> FrustumPlanes(const mjvGLCamera& cam, double aspect) {
  const V3 f = Unit(Of(cam.forward));
  const V3 s = Unit(Cross(f, Of(cam.up)));
  const V3 u = Unit(Cross(s, f));
  const V3 eye = Of(cam.pos);
  const double n = cam.frustum_near, far = cam.frustum_far;
  const double halfwidth = 0.5 * aspect * (cam.frustum_top - cam.frustum_bottom);
  const double left = cam.frustum_center - halfwidth, right = cam.frustum_center + halfwidth;
  const double bottom = cam.frustum_bottom, top = cam.frustum_top;
  // Camera coordinates (x along s, y along u, z along f): inside is n x >= left z etc.
  auto plane = [&](double cx, double cy, double cz, double cd) {
    const double len = std::sqrt(cx * cx + cy * cy + cz * cz);
    Plane p;
    for (int i = 0; i < 3; ++i) p.n[i] = (cx * s[i] + cy * u[i] + cz * f[i]) / len;
    p.d = cd / len - Dot(p.n, eye);
    return p;
  };
  return {plane(n, 0, -left, 0), plane(-n, 0, right, 0), plane(0, n, -bottom, 0),
          plane(0, -n, top, 0),  plane(0, 0, 1, -n),     plane(0, 0, -1, far)};
}

}  // namespace

void GeomBounds::Build(const mjModel* m) {
  mesh_.assign(static_cast<size_t>(m->nmesh), LocalBox{});
  for (int i = 0; i < m->nmesh; ++i) {
    const int n = m->mesh_vertnum[i];
    if (n <= 0) continue;
    V3 lo, hi;
    lo.fill(std::numeric_limits<double>::infinity());
    hi.fill(-std::numeric_limits<double>::infinity());
    const float* v = m->mesh_vert + 3 * static_cast<size_t>(m->mesh_vertadr[i]);
    for (int k = 0; k < n; ++k) {
      for (int j = 0; j < 3; ++j) {
        lo[j] = std::min(lo[j], static_cast<double>(v[3 * k + j]));
        hi[j] = std::max(hi[j], static_cast<double>(v[3 * k + j]));
      }
    }
    LocalBox& b = mesh_[static_cast<size_t>(i)];
    for (int j = 0; j < 3; ++j) {
      b.centre[j] = 0.5 * (lo[j] + hi[j]);
      b.half[j] = 0.5 * (hi[j] - lo[j]);
    }
  }
  hfield_.assign(static_cast<size_t>(m->nhfield), LocalBox{});
  for (int i = 0; i < m->nhfield; ++i) UpdateHeightField(m, i);
}

void GeomBounds::UpdateHeightField(const mjModel* m, int hfield_id) {
  if (hfield_id < 0 || hfield_id >= m->nhfield) return;
  if (hfield_.size() != static_cast<size_t>(m->nhfield)) hfield_.assign(m->nhfield, LocalBox{});
  const mjtNum* size = m->hfield_size + 4 * hfield_id;
  const float* data = m->hfield_data + m->hfield_adr[hfield_id];
  const int n = m->hfield_nrow[hfield_id] * m->hfield_ncol[hfield_id];
  // mjr_uploadHField draws the surface at data * size[2] and sides and base down to -size[3].
  double lo = -size[3], hi = -size[3];
  for (int k = 0; k < n; ++k) {
    lo = std::min(lo, data[k] * size[2]);
    hi = std::max(hi, data[k] * size[2]);
  }
  LocalBox& b = hfield_[static_cast<size_t>(hfield_id)];
  b.centre = {0, 0, 0.5 * (lo + hi)};
  b.half = {size[0], size[1], 0.5 * (hi - lo)};
}

void GeomBounds::Clear() {
  mesh_.clear();
  hfield_.clear();
}

const LocalBox& GeomBounds::Mesh(int mesh_id) const {
  return mesh_id >= 0 && static_cast<size_t>(mesh_id) < mesh_.size() ? mesh_[mesh_id] : unknown_;
}

const LocalBox& GeomBounds::HeightField(int hfield_id) const {
  return hfield_id >= 0 && static_cast<size_t>(hfield_id) < hfield_.size() ? hfield_[hfield_id]
                                                                           : unknown_;
}

int CullOutsideFrustum(const mjModel* m, const GeomBounds& bounds, const CullContext& ctx,
                       mjvScene* scn) {
  if (scn->ngeom == 0 || scn->enabletransform || !(ctx.aspect > 0)) return 0;
  const mjvGLCamera cam = mjv_averageCamera(scn->camera, scn->camera + 1);
  if (!(cam.frustum_near > 0) || !(cam.frustum_far > cam.frustum_near)) return 0;
  const std::array<Plane, 6> frustum = FrustumPlanes(cam, ctx.aspect);
  const V3 eye = Of(cam.pos);
  mjtNum hpos[3], hfwd[3];
  mjv_cameraInModel(hpos, hfwd, nullptr, scn);
  const float headpos[3] = {static_cast<float>(hpos[0]), static_cast<float>(hpos[1]),
                            static_cast<float>(hpos[2])};

  // The one reflecting geom mjr_render will use (the first reflective one, with its own
  // transparency rule); it stays, else the next reflective geom would take its place.
  int reflector = -1;
  for (int i = 0; i < scn->ngeom && reflector < 0; ++i) {
    const mjvGeom& g = scn->geoms[i];
    const bool transparent =
        g.rgba[3] < 0.995f || (g.type == mjGEOM_PLANE && IsBehind(headpos, g.pos, g.mat));
    if ((g.type == mjGEOM_PLANE || g.type == mjGEOM_BOX) && !transparent && g.reflectance > 0) {
      reflector = i;
    }
  }
  // Its mirror: geoms whose image lies in the frustum are drawn in the reflection pass.
  bool mirror = false;
  V3 mirror_point = V3::Zero(), mirror_normal = V3::Zero();
  if (reflector >= 0 && scn->flags[mjRND_REFLECTION]) {
    mjvGeom r = scn->geoms[reflector];
    if (r.type == mjGEOM_BOX) {
      for (int k = 0; k < 3; ++k) r.pos[k] += r.size[2] * r.mat[3 * k + 2];
    }
    if (!IsBehind(headpos, r.pos, r.mat)) {
      mirror = true;
      mirror_point = Of(r.pos);
      mirror_normal = Unit({r.mat[2], r.mat[5], r.mat[8]});
    }
  }
  // Shadow-casting lights mjr_render uses, with the blur of their shadow maps in metres (a
  // caster must stay this far outside so that no filtered texel near the frustum sees it).
  struct Caster {
    const mjvLight* light;
    double blur_m;
  };
  std::vector<Caster> casters;
  if (ctx.shadows) {
    const int nlight = std::min(mjMAXLIGHT, scn->nlight);
    const double texels = std::max(1, ctx.shadow_size_px - 2);
    for (int i = 0; i < nlight; ++i) {
      const mjvLight& l = scn->lights[i];
      if (!l.castshadow) continue;
      double blur_m;
      if (l.directional) {
        blur_m = 4 * 2 * ctx.shadow_clip_m / texels;
      } else {
        const double fov_rad = std::min(2.0 * l.cutoff * ctx.shadow_scale, 160.0) * mjPI / 180;
        blur_m = 4 * fov_rad / texels * (Norm(Add(Of(l.pos), eye, -1)) + cam.frustum_far);
      }
      casters.push_back({&l, blur_m});
    }
  }

  auto outside = [&](const Bound& b, double margin) {
    for (const Plane& p : frustum) {
      if (b.MaxAlong(p) < -margin) return true;
    }
    return false;
  };
  // No point of the shadow volume (the bound swept away from the light) is within the frustum:
  // some frustum plane has the bound outside and the light not pulling it inwards.
  auto shadow_outside = [&](const Bound& b, const Caster& c, double margin) {
    const mjvLight& l = *c.light;
    for (const Plane& p : frustum) {
      if (!(b.MaxAlong(p) < -(margin + c.blur_m))) continue;
      if (l.directional ? Dot(p.n, Unit(Of(l.dir))) <= 0 : p.At(Of(l.pos)) >= 0) return true;
    }
    return false;
  };

  int kept = 0;
  const int n = scn->ngeom;
  for (int i = 0; i < n; ++i) {
    const mjvGeom& g = scn->geoms[i];
    bool drop = false;
    // Planes seen from behind are transparent to mjr_render; infinite ones follow the camera.
    const bool plane_kept = g.type == mjGEOM_PLANE && (g.size[0] <= 0 || g.size[1] <= 0 ||
                                                       IsBehind(headpos, g.pos, g.mat));
    if (i != reflector && !plane_kept && !(g.rgba[3] < 0.995f) && g.label[0] == 0) {
      const Bound b = BoundOf(m, bounds, g);
      if (b.any()) {
        // Float positions and matrices in GL: keep anything within a hair of the frustum.
        const double margin = 1e-4 * (1 + Norm(Add(b.centre(), eye, -1)) + b.size());
        drop = outside(b, margin);
        if (drop && mirror) {
          const Bound image = b.Mirrored(mirror_point, mirror_normal);
          drop = outside(image, margin);
        }
        for (size_t k = 0; drop && k < casters.size(); ++k) {
          drop = shadow_outside(b, casters[k], margin);
        }
      }
    }
    if (drop) continue;
    if (kept != i) scn->geoms[kept] = scn->geoms[i];
    ++kept;
  }
  scn->ngeom = kept;
  return n - kept;
}

}  // namespace ratsim::sim::detail
