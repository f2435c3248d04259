// The Simulation's lighting part: each frame starts from the lights as loaded, applies the
// lighting events in force, and is put back afterwards, so nothing carries over a window's end.
#include "scene_lighting.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ratsim/sim/events.h"
#include "test_events.h"

namespace ratsim::sim {
namespace {

constexpr char kTwoLights[] = R"(
<mujoco>
  <visual><headlight ambient="0.3 0.3 0.3" diffuse="0.2 0.2 0.2" specular="0 0 0"/></visual>
  <worldbody>
    <light name="ceiling" pos="0 0 3" dir="0 0 -1" diffuse="0.8 0.6 0.4"/>
    <light name="sun" directional="true" pos="0 0 10" dir="0 0 -1" diffuse="0.5 0.5 0.5"/>
    <geom type="plane" size="5 5 0.1"/>
  </worldbody>
</mujoco>)";

using test::MakeEvent;

void ExpectSameLighting(const Lighting& a, const Lighting& b) {
  ASSERT_EQ(a.lights.size(), b.lights.size());
  for (size_t i = 0; i < a.lights.size(); ++i) {
    EXPECT_EQ(a.lights[i].on, b.lights[i].on) << i;
    EXPECT_EQ(a.lights[i].diffuse, b.lights[i].diffuse) << i;
    EXPECT_EQ(a.lights[i].ambient, b.lights[i].ambient) << i;
  }
  EXPECT_EQ(a.headlight.on, b.headlight.on);
  EXPECT_EQ(a.headlight.diffuse, b.headlight.diffuse);
  EXPECT_EQ(a.headlight.ambient, b.headlight.ambient);
}

TEST(SceneLighting, LightsOffWindowIsDarkOnlyInsideIt) {
  World w = World::FromString(kTwoLights, "lights.xml");
  const Lighting loaded = GetLighting(w);
  SceneLighting lighting(w);
  const EventSchedule schedule({MakeEvent(EventKind::kLightsOff, 1.0, 2.0)});
  // Frames at 0, 0.5, ..., 3 s: dark for 1.0 and 1.5 only.
  for (int i = 0; i <= 6; ++i) {
    const double t = 0.5 * i;
    const bool dark = t >= 1.0 && t < 2.0;
    const LightingEffect e = lighting.Apply(w, schedule.Active(t, 0));
    EXPECT_EQ(e.lights_on, !dark) << t;
    EXPECT_EQ(e.skybox, !dark) << t;
    EXPECT_EQ(e.light_gain, dark ? 0.0 : 1.0) << t;
    const Lighting now = GetLighting(w);
    for (const LightState& l : now.lights) EXPECT_EQ(l.on, !dark) << t;
    // Darkness keeps a black headlight on (MuJoCo adds ambient light when none is active).
    EXPECT_TRUE(now.headlight.on);
    EXPECT_EQ(now.headlight.ambient[0], dark ? 0.0f : 0.3f) << t;
    lighting.Restore(w);
    ExpectSameLighting(GetLighting(w), loaded);
  }
}

TEST(SceneLighting, GainsMultiplyAndStartFromTheLoadedColours) {
  World w = World::FromString(kTwoLights, "lights.xml");
  SceneLighting lighting(w);
  const EventSchedule schedule({MakeEvent(EventKind::kLightGain, 0, 10, 0.5),
                                MakeEvent(EventKind::kLightGain, 5, 10, 0.5)});
  for (double t : {1.0, 2.0, 6.0}) {  // the same colours every frame: no compounding
    const LightingEffect e = lighting.Apply(w, schedule.Active(t, 0));
    const double gain = t < 5 ? 0.5 : 0.25;
    EXPECT_EQ(e.light_gain, gain);
    EXPECT_TRUE(e.lights_on);
    EXPECT_FLOAT_EQ(GetLight(w, 0).diffuse[0], static_cast<float>(0.8 * gain)) << t;
    EXPECT_FLOAT_EQ(GetLight(w, 0).diffuse[2], static_cast<float>(0.4 * gain)) << t;
    EXPECT_FLOAT_EQ(GetHeadlight(w).ambient[1], static_cast<float>(0.3 * gain)) << t;
    lighting.Restore(w);
  }
  EXPECT_FLOAT_EQ(GetLight(w, 0).diffuse[0], 0.8f);
  // Lights off after a gain: still darkness, gain 0.
  const EventSchedule both({MakeEvent(EventKind::kLightGain, 0, 1, 0.5),
                            MakeEvent(EventKind::kLightsOff, 0, 1)});
  const LightingEffect e = lighting.Apply(w, both.Active(0.5, 0));
  EXPECT_FALSE(e.lights_on);
  EXPECT_EQ(e.light_gain, 0.0);
  lighting.Restore(w);
}

TEST(SceneLighting, SunTurnsOneLightAndComesBack) {
  World w = World::FromString(kTwoLights, "lights.xml");
  SceneLighting lighting(w);
  Event sun = MakeEvent(EventKind::kSun, 0, 1, 2.0, "sun");
  sun.vector = {3, 0, -4};  // normalised to (0.6, 0, -0.8)
  const EventSchedule schedule({sun});
  const int id = w.LightId("sun");
  lighting.Apply(w, schedule.Active(0.5, 0));
  EXPECT_NEAR(w.model()->light_dir[3 * id + 0], 0.6, 1e-12);
  EXPECT_NEAR(w.model()->light_dir[3 * id + 1], 0.0, 1e-12);
  EXPECT_NEAR(w.model()->light_dir[3 * id + 2], -0.8, 1e-12);
  EXPECT_FLOAT_EQ(GetLight(w, id).diffuse[0], 1.0f);  // 0.5 times value 2
  EXPECT_FLOAT_EQ(GetLight(w, 0).diffuse[0], 0.8f);   // the other light is untouched
  lighting.Restore(w);
  EXPECT_EQ(w.model()->light_dir[3 * id + 0], 0.0);
  EXPECT_EQ(w.model()->light_dir[3 * id + 2], -1.0);
  EXPECT_FLOAT_EQ(GetLight(w, id).diffuse[0], 0.5f);
  // Events of other kinds leave the light alone.
  const EventSchedule other({MakeEvent(EventKind::kInterference, 0, 1, 3.0),
                             MakeEvent(EventKind::kSilent, 0, 1, 0, "laser")});
  const LightingEffect e = lighting.Apply(w, other.Active(0.5, 0));
  EXPECT_TRUE(e.lights_on && e.skybox);
  EXPECT_EQ(e.light_gain, 1.0);
  EXPECT_FLOAT_EQ(GetLight(w, id).diffuse[0], 0.5f);
  lighting.Restore(w);
}

}  // namespace
}  // namespace ratsim::sim
