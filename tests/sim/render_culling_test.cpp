// Frustum culling (RenderOptions::frustum_culling) must not change a single byte of colour or
// depth, and must actually leave out what lies outside the view.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <sstream>
#include <string>

#include "ratsim/geometry/angles.h"
#include "ratsim/sim/fisheye.h"
#include "osmesa_renderer.h"
#include "ratsim/sim/renderer.h"

namespace ratsim::sim {
namespace {

// A 7 x 7 grid of every primitive type, meshes and a height field around the origin, a tall pole,
// a textured floor of finite planes (optionally mirrors) over an infinite-looking ground plane,
// two upright panels (planes), a sun and a spot light that both cast shadows.
std::string GridWorld(double floor_reflectance) {
  std::ostringstream x;
  x << R"(<mujoco model="culling_grid">
  <visual><quality shadowsize="1024"/><map znear="0.01" zfar="60"/></visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.6 0.8 1" rgb2="0.1 0.2 0.4"
             width="64" height="64"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.8 0.8 0.8" rgb2="0.3 0.3 0.3"
             width="64" height="64"/>
    <material name="floor" texture="grid" texrepeat="8 8" reflectance=")"
    << floor_reflectance << R"("/>
    <mesh name="pyramid" vertex="-0.6 -0.6 0  0.6 -0.6 0  0.6 0.6 0  -0.6 0.6 0  0.1 0 1.4"
          face="0 2 1  0 3 2  0 1 4  1 2 4  2 3 4  3 0 4"/>
    <hfield name="hill" nrow="9" ncol="9" size="3 3 1.5 0.2"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0 0 20" dir="0.6 0.3 -1" directional="true" castshadow="true"
           diffuse="0.7 0.7 0.7"/>
    <light name="spot" pos="4 3 6" dir="0 0 -1" cutoff="50" castshadow="true"
           diffuse="0.3 0.3 0.3"/>
    <geom name="ground" type="plane" size="60 60 1" pos="0 0 -0.05" rgba="0.3 0.4 0.3 1"/>
    <geom name="panel_a" type="plane" size="2 1 0.2" pos="12 -12 1" zaxis="-1 0.2 0"
          material="floor"/>
    <geom name="panel_b" type="plane" size="1.5 1.5 0.2" pos="-13 9 1.2" zaxis="0.6 -0.8 0.3"
          rgba="0.8 0.3 0.6 1"/>
    <geom name="pole" type="cylinder" pos="-3 0.4 4" size="0.1 4" rgba="0.9 0.9 0.2 1"/>
    <geom name="hill" type="hfield" hfield="hill" pos="0 22 0" rgba="0.4 0.7 0.3 1"/>
)";
  // The floor in 4 x 4 finite planes (with a mirror, only the first reflects: mjr_render's rule).
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      x << "    <geom type=\"plane\" size=\"5 5 0.5\" pos=\"" << -15 + 10 * i << " " << -15 + 10 * j
        << " 0\" material=\"floor\"/>\n";
    }
  }
  const char* types[] = {"box", "sphere", "capsule", "cylinder", "ellipsoid", "mesh"};
  int k = 0;
  for (int i = -3; i <= 3; ++i) {
    for (int j = -3; j <= 3; ++j, ++k) {
      if (i == 0 && j == 0) continue;  // the cameras stand here
      const std::string type = types[k % 6];
      x << "    <geom type=\"" << type << "\" pos=\"" << 5 * i << " " << 5 * j << " 0.8\" euler=\""
        << 0.3 * k << " " << 0.2 * k << " " << 0.1 * k << "\" rgba=\"" << 0.2 + 0.1 * (k % 7) << " "
        << 0.9 - 0.1 * (k % 5) << " " << 0.3 + 0.1 * (k % 4) << " 1\"";
      if (type == "mesh") {
        x << " mesh=\"pyramid\"";
      } else if (type == "box" || type == "ellipsoid") {
        x << " size=\"0.6 0.4 0.7\"";
      } else {
        x << " size=\"0.5 0.4\"";
      }
      x << "/>\n";
    }
  }
  x << R"(    <camera name="front" pos="0 0 1.5" xyaxes="0 -1 0 0.2 0 1" fovy="60"/>
  </worldbody>
</mujoco>)";
  return x.str();
}

World MakeGridWorld(double floor_reflectance) {
  World world = World::FromString(GridWorld(floor_reflectance), "culling_grid.xml");
  mjModel* m = world.model();
  const int id = mj_name2id(m, mjOBJ_HFIELD, "hill");
  for (int r = 0; r < 9; ++r) {
    for (int c = 0; c < 9; ++c) {
      m->hfield_data[m->hfield_adr[id] + r * 9 + c] =
          static_cast<float>(0.5 + 0.5 * std::sin(0.7 * r) * std::cos(0.9 * c));
    }
  }
  mj_forward(m, world.data());
  return world;
}

bool SameBytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int r = 0; r < a.rows; ++r) {
    if (std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()) != 0) return false;
  }
  return true;
}

CameraView Looking(std::array<double, 3> pos, double yaw_deg, double pitch_deg, double fovy_deg) {
  const double y = yaw_deg * geometry::kPi / 180, p = pitch_deg * geometry::kPi / 180;
  CameraView v;
  v.pos_m = pos;
  v.forward = {std::cos(p) * std::cos(y), std::cos(p) * std::sin(y), std::sin(p)};
  v.up = {-std::sin(p) * std::cos(y), -std::sin(p) * std::sin(y), std::cos(p)};
  v.fovy_deg = fovy_deg;
  return v;
}

// Renders every view with culling off and on and expects the same bytes; returns how many geoms
// culling left out over all views (so a caller can check it did something).
int ExpectCullingInvisible(OsmesaRenderer& renderer, const World& world, RenderOptions options,
                           const std::string& what) {
  int culled = 0;
  int n = 0;
  for (const auto& pos : {std::array<double, 3>{0, 0, 1.5}, std::array<double, 3>{9, -7, 3.5}}) {
    for (double yaw = 0; yaw < 360; yaw += 45) {
      for (double pitch : {-65.0, -10.0, 35.0}) {
        for (const auto& [w, h, fovy] : {std::array<int, 3>{96, 64, 60}, {48, 80, 90}}) {
          const CameraView v = Looking(pos, yaw + 7, pitch, fovy);
          options.frustum_culling = false;
          const Frame off = renderer.Render(world, v, w, h, options);
          options.frustum_culling = true;
          const Frame on = renderer.Render(world, v, w, h, options);
          EXPECT_EQ(off.stats.geoms_culled, 0);
          EXPECT_EQ(on.stats.geoms_in_scene, off.stats.geoms_in_scene);
          const std::string where = what + " view " + std::to_string(n) + " yaw " +
                                    std::to_string(yaw + 7) + " pitch " + std::to_string(pitch);
          EXPECT_TRUE(SameBytes(on.bgr, off.bgr)) << where;
          EXPECT_TRUE(SameBytes(on.depth_m, off.depth_m)) << where;
          culled += on.stats.geoms_culled;
          ++n;
        }
      }
    }
  }
  // The model camera too (its frustum comes from mjv_updateScene, not a free view).
  options.frustum_culling = false;
  const Frame off = renderer.Render(world, world.CameraId("front"), 120, 90, options);
  options.frustum_culling = true;
  const Frame on = renderer.Render(world, world.CameraId("front"), 120, 90, options);
  EXPECT_TRUE(SameBytes(on.bgr, off.bgr)) << what << " camera front";
  EXPECT_TRUE(SameBytes(on.depth_m, off.depth_m)) << what << " camera front";
  EXPECT_GT(on.stats.geoms_culled, 0) << what;
  return culled + on.stats.geoms_culled;
}

TEST(RenderCulling, SameBytesWithAndWithoutCulling) {
  const World world = MakeGridWorld(0);
  OsmesaRenderer renderer;
  RenderOptions plain;
  EXPECT_GT(ExpectCullingInvisible(renderer, world, plain, "plain"), 500);
  RenderOptions shadows;
  shadows.shadows = true;
  EXPECT_GT(ExpectCullingInvisible(renderer, world, shadows, "shadows"), 100);
}

TEST(RenderCulling, SameBytesWithAMirrorFloor) {
  const World world = MakeGridWorld(0.4);
  OsmesaRenderer renderer;
  RenderOptions mirror;
  const int with_mirror = ExpectCullingInvisible(renderer, world, mirror, "mirror");
  RenderOptions no_mirror;
  no_mirror.reflections = false;
  const int without = ExpectCullingInvisible(renderer, world, no_mirror, "mirror off");
  // Geoms seen only in the mirror are kept.
  EXPECT_LT(with_mirror, without);
  EXPECT_GT(with_mirror, 100);
}

TEST(RenderCulling, SameBytesForAFisheyeRig) {
  const World world = MakeGridWorld(0);
  OsmesaRenderer renderer;
  FisheyeModel model;
  model.width_px = 120;
  model.height_px = 100;
  const FisheyeRig rig(model);
  RenderOptions on, off;
  off.frustum_culling = false;
  for (double yaw : {0.0, 130.0, 250.0}) {
    const CameraView v = Looking({1, 1, 2}, yaw, -20, 90);
    const Frame a = rig.Render(renderer, world, v, off);
    const Frame b = rig.Render(renderer, world, v, on);
    EXPECT_TRUE(SameBytes(a.bgr, b.bgr)) << "yaw " << yaw;
    EXPECT_TRUE(SameBytes(a.depth_m, b.depth_m)) << "yaw " << yaw;
    EXPECT_EQ(a.stats.geoms_in_scene, b.stats.geoms_in_scene);
    EXPECT_GT(b.stats.geoms_culled, 0) << "yaw " << yaw;
  }
}

// Counted by hand: a camera at the origin looking along +x with a 60 degree square view.
constexpr char kCountWorld[] = R"(
<mujoco model="culling_count">
  <visual><quality shadowsize="1024"/><map znear="0.01" zfar="60"/></visual>
  <asset>
    <mesh name="tet" vertex="0 0 0  1 0 0  0 1 0  0 0 1"/>
    <hfield name="bump" nrow="5" ncol="5" size="2 2 1 0.1"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0 0 20" dir="1 0 -0.6" directional="true" castshadow="true"/>
    <geom name="floor" type="plane" size="30 30 0.1" rgba="0.5 0.5 0.5 1"/>
    <!-- in view -->
    <geom name="ahead1" type="sphere" pos="6 0 1" size="0.5" rgba="1 0 0 1"/>
    <geom name="ahead2" type="box" pos="9 2 1" size="0.5 0.5 0.5" rgba="0 1 0 1"/>
    <!-- straddling the left edge of the view: partly visible -->
    <geom name="edge" type="box" pos="6 3.5 1" size="0.3 0.3 0.3" rgba="0 0 1 1"/>
    <!-- behind the camera -->
    <geom name="behind_sphere" type="sphere" pos="-4 0 1" size="0.5"/>
    <geom name="behind_capsule" type="capsule" pos="-6 2 1" size="0.3 0.5"/>
    <geom name="behind_mesh" type="mesh" mesh="tet" pos="-5 -3 0.5"/>
    <geom name="behind_hfield" type="hfield" hfield="bump" pos="-12 0 0"/>
    <!-- far off to the side -->
    <geom name="side_box" type="box" pos="2 20 1" size="0.5 0.5 0.5"/>
    <geom name="side_ellipsoid" type="ellipsoid" pos="2 -20 1" size="0.5 0.3 0.2"/>
    <!-- behind the camera, but the sun throws its shadow far into the view -->
    <geom name="pole" type="cylinder" pos="-3 0 4" size="0.1 4"/>
    <!-- planes: one behind the camera facing it (culled), one in view facing away (the camera
         sees its back: mjr_render draws it as transparent, so it stays) -->
    <geom name="rear_panel" type="plane" pos="-5 0 1" zaxis="1 0 0" size="1 1 0.2"/>
    <geom name="back_panel" type="plane" pos="5 -1 1" zaxis="1 0 0" size="1 1 0.2"/>
    <!-- seen through a translucent glass: never culled (mjr_render sorts transparent geoms) -->
    <geom name="glass" type="box" pos="-8 0 1" size="0.5 0.5 0.5" rgba="1 1 1 0.5"/>
    <camera name="ahead" pos="0 0 1" xyaxes="0 -1 0 0 0 1" fovy="60"/>
  </worldbody>
</mujoco>)";

TEST(RenderCulling, LeavesOutWhatIsOutsideTheView) {
  World world = World::FromString(kCountWorld, "culling_count.xml");
  OsmesaRenderer renderer;
  const int cam = world.CameraId("ahead");
  RenderOptions o;
  const Frame f = renderer.Render(world, cam, 64, 64, o);
  EXPECT_EQ(f.stats.geoms_in_scene, 14);
  // Out: the five behind (sphere, capsule, mesh, height field, rear panel), the two to the side,
  // the pole.
  EXPECT_EQ(f.stats.geoms_culled, 8);

  // With shadows: the five behind still go (below the frustum's bottom plane, the sun sinking
  // away from it); the pole stays (its shadow runs into the view), and so do the two to the side
  // (no single frustum plane separates their shadows, sweeping along the sun, from the view).
  o.shadows = true;
  const Frame s = renderer.Render(world, cam, 64, 64, o);
  EXPECT_EQ(s.stats.geoms_culled, 5);
  o.frustum_culling = false;
  const Frame s_off = renderer.Render(world, cam, 64, 64, o);
  EXPECT_EQ(s_off.stats.geoms_culled, 0);
  EXPECT_TRUE(SameBytes(s.bgr, s_off.bgr));
  EXPECT_TRUE(SameBytes(s.depth_m, s_off.depth_m));

  // Turned round, the camera sees what was behind it and loses what was ahead.
  CameraView back = FixedCameraView(world, cam);
  back.forward = {-1, 0, 0};
  o = RenderOptions{};
  const Frame b = renderer.Render(world, back, 64, 64, o);
  // In view now: the five that were behind, the pole and the glass; out: ahead1, ahead2, edge and
  // the two to the side (the back panel is behind the camera now, but the camera is behind it
  // too: kept).
  EXPECT_EQ(b.stats.geoms_culled, 5);
}

}  // namespace
}  // namespace ratsim::sim
