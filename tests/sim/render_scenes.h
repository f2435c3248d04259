// Test scenes and checks shared by the renderer tests of both backends.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <iostream>

#include <opencv2/core.hpp>

#include "ratsim/sim/range_sensors.h"
#include "ratsim/sim/renderer.h"

namespace ratsim::sim::test {

// A small lit room: textured floor, a back wall, three coloured objects, a sun that casts
// shadows, a skybox, a forward camera and a top-down camera.
inline constexpr char kScene[] = R"(
<mujoco model="render_scene">
  <!-- Fine tessellation: with MuJoCo's 28 x 16 the rendered ball lies up to 6 mm inside the
       sphere the rays see. -->
  <visual><quality shadowsize="1024" numslices="64" numstacks="64"/>
          <map znear="0.01" zfar="50"/></visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.6 0.8 1" rgb2="0.1 0.2 0.4"
             width="64" height="64"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.8 0.8 0.8" rgb2="0.3 0.3 0.3"
             width="64" height="64"/>
    <material name="floor" texture="grid" texrepeat="4 4"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0 0 5" dir="0.3 0.2 -1" directional="true" castshadow="true"
           diffuse="0.8 0.8 0.8"/>
    <light name="lamp" pos="1 1 2" dir="0 0 -1" diffuse="0.3 0.3 0.3" castshadow="false"/>
    <geom name="floor" type="plane" size="6 6 0.1" material="floor"/>
    <geom name="wall" type="box" pos="4 0 1" size="0.1 4 1" rgba="0.7 0.6 0.5 1"/>
    <geom name="red_box" type="box" pos="2 0.6 0.4" size="0.3 0.3 0.4" rgba="0.9 0.1 0.1 1"/>
    <geom name="blue_ball" type="sphere" pos="2.5 -0.9 0.5" size="0.5" rgba="0.1 0.2 0.9 1"/>
    <geom name="pole" type="cylinder" pos="1.2 -0.1 0.6" size="0.05 0.6" rgba="0.2 0.8 0.2 1"/>
    <camera name="front" pos="-0.5 0 0.8" xyaxes="0 -1 0 0.2 0 1" fovy="60"/>
    <camera name="top" pos="1.5 0 5" xyaxes="1 0 0 0 1 0" fovy="70"/>
  </worldbody>
</mujoco>)";


// A 9 x 9 height field (flat until a test edits it) under a downward camera 3 m up.
inline constexpr char kTerrainScene[] = R"(
<mujoco><asset><hfield name="terrain" nrow="9" ncol="9" size="2 2 1 0.1"/></asset>
<worldbody><light pos="0 0 5"/>
  <geom name="ground" type="hfield" hfield="terrain"/>
  <camera name="down" pos="0 0 3" xyaxes="1 0 0 0 1 0" fovy="30"/>
</worldbody></mujoco>)";

inline constexpr GeomGroups kDrawnGroups = {true, true, true, false, false, false};

inline std::array<double, 3> Unit(const std::array<double, 3>& v) {
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  return {v[0] / n, v[1] / n, v[2] / n};
}

inline double Norm(const std::array<double, 3>& v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

inline bool SameBytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int r = 0; r < a.rows; ++r) {
    if (std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()) != 0) return false;
  }
  return true;
}

// Compares rendered depth with mj_ray along pixel rays on a grid. Pixels whose corners see a
// different geom than their centre are silhouette edges (anti-aliasing and sub-pixel coverage
// decide them) and are skipped.
inline void ExpectDepthMatchesRays(const World& world, const CameraView& view, const Frame& frame) {
  const int w = frame.depth_m.cols, h = frame.depth_m.rows;
  int checked = 0, sky = 0, skipped = 0;
  double worst_m = 0;
  for (int r = 2; r < h; r += h / 12) {
    for (int c = 2; c < w; c += w / 14) {
      int centre_geom = -1;
      const auto dir = PixelDirection(view, w, h, c + 0.5, r + 0.5);
      const double range = CastRay(world, view.pos_m, Unit(dir), kDrawnGroups, -1, &centre_geom);
      bool edge = false;
      for (double dc : {0.0, 1.0}) {
        for (double dr : {0.0, 1.0}) {
          int g = -1;
          CastRay(world, view.pos_m, Unit(PixelDirection(view, w, h, c + dc, r + dr)),
                  kDrawnGroups, -1, &g);
          edge = edge || g != centre_geom;
        }
      }
      if (edge) {
        ++skipped;
        continue;
      }
      const float z = frame.depth_m.at<float>(r, c);
      if (range < 0 || range > HorizonRange_m(world)) {
        EXPECT_TRUE(std::isinf(z)) << "pixel " << c << "," << r << " depth " << z;
        ++sky;
        continue;
      }
      const double expected = range / Norm(dir);  // range along the ray -> depth along forward
      EXPECT_NEAR(z, expected, 2e-3 + 1e-3 * expected) << "pixel " << c << "," << r;
      worst_m = std::max(worst_m, std::abs(z - expected));
      ++checked;
    }
  }
  EXPECT_GT(checked, 100) << "sky " << sky << " skipped " << skipped;
  std::cout << "depth vs mj_ray: " << checked << " pixels, worst " << worst_m * 1e3 << " mm\n";
}

}  // namespace ratsim::sim::test
