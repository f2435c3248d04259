#include "ratsim/sim/world.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace ratsim::sim {
namespace {

constexpr char kBall[] = R"(
<mujoco>
  <option timestep="0.002"/>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    <body name="ball" pos="0 0 1">
      <freejoint/>
      <geom name="ball_geom" type="sphere" size="0.1" mass="1"/>
    </body>
  </worldbody>
</mujoco>)";

TEST(World, LoadsFromStringAndSteps) {
  World w = World::FromString(kBall);
  EXPECT_EQ(w.timestep_s(), 0.002);
  const int ball = w.BodyId("ball");
  for (int i = 0; i < 100; ++i) w.Step();
  EXPECT_NEAR(w.time_s(), 0.2, 1e-12);
  // Free fall: z = 1 - g t^2 / 2 (to within the integrator's error).
  EXPECT_NEAR(w.data()->xpos[3 * ball + 2], 1 - 0.5 * 9.81 * 0.2 * 0.2, 5e-3);
  w.Reset();
  EXPECT_EQ(w.time_s(), 0);
  EXPECT_NEAR(w.data()->xpos[3 * ball + 2], 1.0, 1e-12);
}

TEST(World, SameStepsGiveSameState) {
  World a = World::FromString(kBall), b = World::FromString(kBall);
  for (int i = 0; i < 500; ++i) {
    a.Step();
    b.Step();
  }
  for (int i = 0; i < a.model()->nq; ++i) EXPECT_EQ(a.data()->qpos[i], b.data()->qpos[i]);
}

TEST(World, MalformedModelNamesTheSourceAndProblem) {
  try {
    World::FromString("<mujoco><worldbody><geom type='sphere' size='x'/></worldbody></mujoco>",
                      "bad_world.xml");
    FAIL() << "no SimError";
  } catch (const SimError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad_world.xml"), std::string::npos) << msg;
    EXPECT_NE(msg.find("size"), std::string::npos) << msg;
  }
  EXPECT_THROW(World::FromString("<mujoco><worldbody>", "truncated.xml"), SimError);
  EXPECT_THROW(World::FromFile("/no/such/world.xml"), SimError);
}

TEST(World, MissingNamesAreErrors) {
  World w = World::FromString(kBall, "ball.xml");
  try {
    w.BodyId("wheel");
    FAIL();
  } catch (const SimError& e) {
    EXPECT_STREQ(e.what(), "ball.xml: no body named 'wheel'");
  }
  EXPECT_THROW(w.CameraId("front"), SimError);
}

TEST(World, MujocoErrorsBecomeExceptionsNotPrompts) {
  World w = World::FromString(kBall);
  // An invalid actuator index makes MuJoCo call its error handler; the default would wait on
  // stdin and write MUJOCO_LOG.TXT.
  EXPECT_THROW(mj_setLengthRange(w.model(), w.data(), 99, nullptr, nullptr, 0), SimError);
  EXPECT_FALSE(std::filesystem::exists("MUJOCO_LOG.TXT"));
}

TEST(World, LoadsFromFile) {
  const auto file = std::filesystem::temp_directory_path() / "ratsim_world_test_ball.xml";
  std::ofstream(file) << kBall;
  World w = World::FromFile(file);
  EXPECT_EQ(w.source(), file.string());
  EXPECT_GE(w.GeomId("floor"), 0);
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace ratsim::sim
