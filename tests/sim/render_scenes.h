// Test scenes shared by the renderer tests of both backends.
#pragma once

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

}  // namespace ratsim::sim::test
