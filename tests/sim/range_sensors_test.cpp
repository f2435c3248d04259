#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "ratsim/sim/range_sensors.h"
#include "ratsim/sim/vehicles.h"

namespace ratsim::sim {
namespace {

constexpr double kDeg = mjPI / 180.0;

// A box room with inner faces at x = -2, x = 3, y = -1.5, y = 2.5; a robot at (0.3, -0.2)
// turned 30 deg, its chassis and a mast (a child body) in the vehicle group and in the way of
// the scan plane; the laser and sonar sites at 0.25 m height.
std::string BoxRoom(const std::string& extra = "") {
  return R"(
<mujoco model="box_room">
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    <geom name="wall_east" type="box" pos="3.1 0.5 0.5" size="0.1 2.2 0.5"/>
    <geom name="wall_west" type="box" pos="-2.1 0.5 0.5" size="0.1 2.2 0.5"/>
    <geom name="wall_north" type="box" pos="0.5 2.6 0.5" size="2.7 0.1 0.5"/>
    <geom name="wall_south" type="box" pos="0.5 -1.6 0.5" size="2.7 0.1 0.5"/>
    )" + extra + R"(
    <body name="robot" pos="0.3 -0.2 0.2" euler="0 0 30">
      <geom name="chassis" type="box" size="0.2 0.15 0.1" group="3"/>
      <site name="laser" pos="0 0 0.05"/>
      <body name="mast" pos="0.1 0 0.1">
        <geom name="mast" type="cylinder" size="0.02 0.2" group="3"/>
      </body>
    </body>
  </worldbody>
</mujoco>)";
}

// Distance from (x, y) along world heading theta to the room's walls.
double WallDistance(double x, double y, double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  double t = 1e9;
  if (c > 1e-12) t = std::min(t, (3 - x) / c);
  if (c < -1e-12) t = std::min(t, (-2 - x) / c);
  if (s > 1e-12) t = std::min(t, (2.5 - y) / s);
  if (s < -1e-12) t = std::min(t, (-1.5 - y) / s);
  return t;
}

TEST(Laser, MatchesAnalyticWallsOfABoxRoom) {
  World world = World::FromString(BoxRoom(), "room.xml");
  const Laser laser(world, SensorMount::Site(world, "laser"));
  const LaserScan scan = laser.Scan(world);
  ASSERT_EQ(scan.ranges_m.size(), 181u);
  EXPECT_NEAR(scan.angle_min_rad, -90 * kDeg, 1e-12);
  EXPECT_NEAR(scan.angle_increment_rad, 1 * kDeg, 1e-12);
  for (int i = 0; i < 181; ++i) {
    const double theta = 30 * kDeg + scan.angle_min_rad + i * scan.angle_increment_rad;
    EXPECT_EQ(scan.status[i], RangeStatus::kHit) << "beam " << i;
    EXPECT_NEAR(scan.ranges_m[i], WallDistance(0.3, -0.2, theta), 1e-3) << "beam " << i;
  }
}

TEST(Laser, ConfigurableFovBeamsAndBodyMount) {
  World world = World::FromString(BoxRoom(), "room.xml");
  LaserConfig config;
  config.fov_deg = 360;
  config.beams = 72;
  config.max_range_m = 30;
  // Mounted on the body frame (0.2 m up): still inside the chassis, excluded by group.
  const Laser laser(world, SensorMount::Body(world, "robot"), config);
  const LaserScan scan = laser.Scan(world);
  ASSERT_EQ(scan.ranges_m.size(), 72u);
  EXPECT_NEAR(scan.angle_increment_rad, 5 * kDeg, 1e-12);  // a full turn does not repeat a beam
  for (int i = 0; i < 72; ++i) {
    const double theta = 30 * kDeg + laser.BeamAngle_rad(i);
    EXPECT_NEAR(scan.ranges_m[i], WallDistance(0.3, -0.2, theta), 1e-3) << "beam " << i;
  }
}

TEST(Laser, ChildBodiesAreExcludedByGroupNotByBody) {
  World world = World::FromString(BoxRoom(), "room.xml");
  LaserConfig all_groups;
  all_groups.hit_groups.fill(true);
  // The mount's own body is skipped, but not its child: the mast 0.1 m ahead blocks beam 90.
  const LaserScan blocked = Laser(world, SensorMount::Site(world, "laser"), all_groups).Scan(world);
  EXPECT_EQ(blocked.status[90], RangeStatus::kHit);
  EXPECT_NEAR(blocked.ranges_m[90], 0.08, 1e-3);
  const LaserScan clear = Laser(world, SensorMount::Site(world, "laser")).Scan(world);
  EXPECT_NEAR(clear.ranges_m[90], WallDistance(0.3, -0.2, 30 * kDeg), 1e-3);
}

TEST(Laser, NoReturnIsMaxRangeAndTooCloseIsFlagged) {
  World open = World::FromString(R"(
<mujoco><worldbody>
  <geom type="plane" size="50 50 0.1"/>
  <geom name="near" type="box" pos="0.011 0 0.3" size="0.001 0.05 0.05"/>
  <site name="s" pos="0 0 0.3" euler="0 0 -90"/>
</worldbody></mujoco>)",
                                 "open.xml");
  const LaserScan scan = Laser(open, SensorMount::Site(open, "s")).Scan(open);
  int too_close = 0;
  for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
    if (scan.status[i] == RangeStatus::kTooClose) {
      ++too_close;
      EXPECT_EQ(scan.ranges_m[i], 0.02);
    } else if (scan.status[i] == RangeStatus::kHit) {
      EXPECT_LT(scan.ranges_m[i], 0.06);  // oblique beams reach the plate beyond 2 cm
    } else {
      EXPECT_EQ(scan.status[i], RangeStatus::kNoReturn) << "beam " << i;
      EXPECT_EQ(scan.ranges_m[i], 8.0);
    }
  }
  // The site faces -y; the plate 1 cm to its left (+x of the world) is beam 180's neighbourhood.
  EXPECT_GE(too_close, 1);
  EXPECT_EQ(scan.status[180], RangeStatus::kTooClose);
}

TEST(Laser, InvalidConfigIsASimError) {
  World world = World::FromString(BoxRoom(), "room.xml");
  const SensorMount mount = SensorMount::Site(world, "laser");
  LaserConfig c;
  c.beams = 0;
  EXPECT_THROW(Laser(world, mount, c), SimError);
  c = {};
  c.min_range_m = 9;
  EXPECT_THROW(Laser(world, mount, c), SimError);
  c = {};
  c.fov_deg = 400;
  EXPECT_THROW(Laser(world, mount, c), SimError);
  EXPECT_THROW(Laser(world, SensorMount{SensorMount::Kind::kSite, 42}), SimError);
  EXPECT_THROW(SensorMount::Site(world, "nope"), SimError);
}

// A single forward transducer at the origin, a wall 4 m ahead and a box whose face, 1.9 m away,
// is centred `angle_deg` off the transducer's axis and faces it.
std::string ConeWorld(double angle_deg) {
  const double a = angle_deg * kDeg;
  std::ostringstream xml;
  xml << R"(<mujoco><worldbody>
  <geom type="box" pos="4.1 0 0" size="0.1 5 1"/>
  <site name="sonar" pos="0 0 0"/>
  <geom name="obstacle" type="box" size="0.1 0.15 0.3" pos=")"
      << 2 * std::cos(a) << " " << 2 * std::sin(a) << R"( 0" euler="0 0 )" << angle_deg << R"("/>
</worldbody></mujoco>)";
  return xml.str();
}

SonarConfig OneTransducer() {
  SonarConfig c;
  c.transducers = {{0, 0, 0, 0}};
  return c;
}

TEST(Sonar, NearestReturnInsideTheConeOffAxis) {
  World world = World::FromString(ConeWorld(10), "cone.xml");
  const Sonar sonar(world, SensorMount::Site(world, "sonar"), OneTransducer());
  EXPECT_EQ(sonar.rays_per_transducer(), 9);
  const SonarReading r = sonar.Read(world);
  ASSERT_EQ(r.ranges_m.size(), 1u);
  EXPECT_EQ(r.status[0], RangeStatus::kHit);
  // The axis ray would see the wall at 4 m; the 9.375 deg ray hits the face at 1.9 / cos(0.625).
  EXPECT_NEAR(r.ranges_m[0], 1.9, 2e-3);
  // Mirrored: same distance.
  World mirrored = World::FromString(ConeWorld(-10), "cone.xml");
  EXPECT_NEAR(sonar.Read(mirrored).ranges_m[0], 1.9, 2e-3);
}

TEST(Sonar, ObstacleOutsideTheConeIsNotSeen) {
  // Spans 15.5-24.5 deg off axis: outside the 12.5 deg half-angle.
  World world = World::FromString(ConeWorld(20), "cone.xml");
  const SonarReading r = Sonar(world, SensorMount::Site(world, "sonar"), OneTransducer()).Read(world);
  EXPECT_NEAR(r.ranges_m[0], 4.0, 1e-6);
}

TEST(Sonar, NoReturnBeyondMaxRange) {
  World world = World::FromString(ConeWorld(10), "cone.xml");
  SonarConfig c = OneTransducer();
  c.transducers[0].yaw_deg = 180;  // facing away from everything
  const SonarReading r = Sonar(world, SensorMount::Site(world, "sonar"), c).Read(world);
  EXPECT_EQ(r.status[0], RangeStatus::kNoReturn);
  EXPECT_EQ(r.ranges_m[0], 5.0);
}

TEST(Sonar, PioneerRingInABoxRoom) {
  // The robot turned back to heading 0 so the side sonars face the north and south walls.
  std::string xml = BoxRoom();
  xml.replace(xml.find("euler=\"0 0 30\""), 14, "euler=\"0 0 0\" ");
  World world = World::FromString(xml, "room.xml");
  const Sonar sonar(world, SensorMount::Site(world, "laser"));
  const SonarReading r = sonar.Read(world);
  ASSERT_EQ(r.ranges_m.size(), 8u);
  for (size_t i = 0; i < 8; ++i) EXPECT_EQ(r.status[i], RangeStatus::kHit) << i;
  // -90 deg at y = -0.136 faces the south wall at y = -1.5 from y = -0.2: perpendicular ray.
  EXPECT_NEAR(r.ranges_m[0], -0.2 - 0.136 + 1.5, 1e-6);
  EXPECT_NEAR(r.ranges_m[7], 2.5 - (-0.2 + 0.136), 1e-6);
  // +-10 deg: the nearest ray is within 1.6 deg (half the ray spacing) of the east wall's normal.
  const double ahead = 3 - (0.3 + 0.166);
  for (size_t i : {3u, 4u}) {
    EXPECT_GE(r.ranges_m[i], ahead - 1e-9);
    EXPECT_LE(r.ranges_m[i], ahead / std::cos(1.6 * kDeg));
  }
  SonarConfig bad;
  bad.cone_half_angle_deg = 95;
  EXPECT_THROW(Sonar(world, SensorMount::Site(world, "laser"), bad), SimError);
}

TEST(Sonar, VerticalConeSeesAnObstacleBelowTheAxis) {
  // A low box under the axis: invisible to the default fan, found by a 3-D cone.
  World world = World::FromString(R"(<mujoco><worldbody>
  <site name="sonar" pos="0 0 0.5"/>
  <geom type="box" pos="1.6 0 0.1" size="0.1 0.5 0.1"/>
</worldbody></mujoco>)",
                                  "low.xml");
  SonarConfig fan = OneTransducer();
  EXPECT_EQ(Sonar(world, SensorMount::Site(world, "sonar"), fan).Read(world).status[0],
            RangeStatus::kNoReturn);
  SonarConfig cone = fan;
  cone.cone_vertical_half_angle_deg = 12.5;
  cone.rays_vertical = 5;
  const Sonar sonar3d(world, SensorMount::Site(world, "sonar"), cone);
  EXPECT_GT(sonar3d.rays_per_transducer(), 9);
  const SonarReading r = sonar3d.Read(world);
  EXPECT_EQ(r.status[0], RangeStatus::kHit);
  // Top face at z = 0.2 is 0.3 m below; the lowest ray (12.5 deg down) reaches it at x ~ 1.35,
  // short of the box (1.5 - 1.7), so the hit is the front face x = 1.5 along that ray.
  EXPECT_NEAR(r.ranges_m[0], 1.5 / std::cos(12.5 * kDeg), 1e-6);
}

TEST(Laser, OnTheDiffDriveRobotSeesWallsNotItself) {
  // The vehicles' robot in a 6 x 6 m room: its chassis, wheels (child bodies) and caster are in
  // kVehicleGeomGroup, so every beam of the laser and every sonar reaches a wall.
  std::string room = MinimalWorldMjcf(0.002, 10);
  const std::string walls = R"(
    <geom type="box" pos="3.1 0 0.5" size="0.1 3.2 0.5"/>
    <geom type="box" pos="-3.1 0 0.5" size="0.1 3.2 0.5"/>
    <geom type="box" pos="0 3.1 0.5" size="3.2 0.1 0.5"/>
    <geom type="box" pos="0 -3.1 0.5" size="3.2 0.1 0.5"/>
  </worldbody>)";
  room.replace(room.rfind("</worldbody>"), 12, walls);
  Pose spawn;
  spawn.x_m = 0.4;
  spawn.y_m = -0.7;
  spawn.yaw_rad = 0.5;
  World world = World::FromString(EmbedVehicle(room, DiffDriveMjcf({}, spawn)), "lab.xml");
  const SensorMount mount = SensorMount::Site(world, "laser");
  const MountPose pose = PoseOf(world, mount);
  const double heading = std::atan2(pose.xmat[3], pose.xmat[0]);
  LaserConfig config;
  config.fov_deg = 360;
  config.beams = 360;  // the full circle passes over the robot's own body behind the laser
  const Laser laser(world, mount, config);
  const LaserScan scan = laser.Scan(world);
  auto wall = [](double x, double y, double theta) {
    const double c = std::cos(theta), s = std::sin(theta);
    double t = 1e9;
    if (std::abs(c) > 1e-12) t = std::min(t, ((c > 0 ? 3 : -3) - x) / c);
    if (std::abs(s) > 1e-12) t = std::min(t, ((s > 0 ? 3 : -3) - y) / s);
    return t;
  };
  for (int i = 0; i < config.beams; ++i) {
    ASSERT_EQ(scan.status[i], RangeStatus::kHit) << "beam " << i;
    EXPECT_NEAR(scan.ranges_m[i], wall(pose.pos_m[0], pose.pos_m[1], heading + laser.BeamAngle_rad(i)),
                1e-3)
        << "beam " << i;
  }
  const SonarReading sonar = Sonar(world, SensorMount::Site(world, "sonar_ring")).Read(world);
  for (size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(sonar.status[i], RangeStatus::kHit) << i;
    EXPECT_GT(sonar.ranges_m[i], 1.0) << i;  // nothing of the robot itself
  }
}

}  // namespace
}  // namespace ratsim::sim
