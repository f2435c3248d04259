#include "ratsim/geometry/pose.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ratsim::geometry {
namespace {

void ExpectNear(const Vector3& a, const Vector3& b, double tol) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], tol) << "component " << i;
}

TEST(Quaternion, YawOfHandValues) {
  // A turn of theta about z is (cos theta/2, 0, 0, sin theta/2).
  EXPECT_NEAR(YawOfQuaternion(Quaternion(1, 0, 0, 0)), 0, 1e-15);
  EXPECT_NEAR(YawOfQuaternion(Quaternion(std::sqrt(0.5), 0, 0, std::sqrt(0.5))), kPi / 2, 1e-15);
  EXPECT_NEAR(YawOfQuaternion(Quaternion(std::sqrt(0.5), 0, 0, -std::sqrt(0.5))), -kPi / 2, 1e-15);
  EXPECT_NEAR(YawOfQuaternion(Quaternion(0, 0, 0, 1)), kPi, 1e-15);
  EXPECT_NEAR(YawOfQuaternion(Quaternion(std::cos(0.15), 0, 0, std::sin(0.15))), 0.3, 1e-15);
  // A pure roll of 0.5 rad has no heading.
  EXPECT_NEAR(YawOfQuaternion(Quaternion(std::cos(0.25), std::sin(0.25), 0, 0)), 0, 1e-15);
}

TEST(Quaternion, EulerRoundTripThroughTheRotation) {
  const Quaternion q = QuaternionFromEuler(0.1, -0.2, 2.5);
  const EulerZyx e = EulerFromRotation(RotationFromQuaternion(q));
  EXPECT_NEAR(e.roll_rad, 0.1, 1e-12);
  EXPECT_NEAR(e.pitch_rad, -0.2, 1e-12);
  EXPECT_NEAR(e.yaw_rad, 2.5, 1e-12);
  EXPECT_NEAR(YawOfQuaternion(q), 2.5, 1e-12);
}

TEST(Quaternion, FromRotationHasNonNegativeWAndSurvivesHalfTurns) {
  for (const Quaternion& q :
       {Quaternion(0.5, 0.5, 0.5, 0.5), Quaternion(-0.5, 0.5, -0.5, 0.5), Quaternion(0, 1, 0, 0),
        Quaternion(0, 0, 1, 0), Quaternion(0, 0, 0, 1), Quaternion(0.1, 0.7, 0.1, 0.7)}) {
    const Quaternion back = QuaternionFromRotation(RotationFromQuaternion(q));
    EXPECT_GE(back.w(), 0);
    const double n = q.norm(), sign = q.w() < 0 ? -1 : 1;
    EXPECT_NEAR(back.w(), sign * q.w() / n, 1e-12);
    EXPECT_NEAR(back.x(), sign * q.x() / n, 1e-12);
    EXPECT_NEAR(back.y(), sign * q.y() / n, 1e-12);
    EXPECT_NEAR(back.z(), sign * q.z() / n, 1e-12);
  }
}

TEST(Multiply, SumOfZeroProductsIsPositiveZero) {
  Matrix3 a = Matrix3::Zero(), b = Matrix3::Zero();
  a(0, 0) = -1;  // -1 * +0 = -0 in every product of row 0
  const Matrix3 m = Multiply(a, b);
  EXPECT_FALSE(std::signbit(m(0, 0)));
}

TEST(Pose3, ComposeAppliesTheInnerPoseFirst) {
  // body 2 m ahead of the world origin, turned left; camera 1 m ahead of the body.
  const Pose3 world_from_body = PlanarPose3(2, 0, 0, kPi / 2);
  const Pose3 body_from_camera{Matrix3::Identity(), Vector3{1, 0, 0.5}};
  const Pose3 world_from_camera = Compose(world_from_body, body_from_camera);
  ExpectNear(world_from_camera.t, {2, 1, 0.5}, 1e-15);
  ExpectNear(Apply(world_from_camera, {1, 0, 0}), {2, 2, 0.5}, 1e-15);  // forward is world +y
}

TEST(Pose3, InverseUndoesThePose) {
  const Pose3 a_from_b = PoseFromQuaternion(QuaternionFromEuler(0.3, -0.4, 1.9), Vector3{1, -2, 3});
  const Pose3 id = Compose(a_from_b, Inverse(a_from_b));
  EXPECT_TRUE(id.R.isApprox(Matrix3::Identity(), 1e-14));
  ExpectNear(id.t, {0, 0, 0}, 1e-14);
  const Vector3 p_b{0.5, 4, -1};
  ExpectNear(Apply(Inverse(a_from_b), Apply(a_from_b, p_b)), p_b, 1e-14);
}

TEST(Pose2, ComposeByHand) {
  // b is at (1, 0) in a, facing +y; c is 2 m ahead of b: (1, 2) in a, facing +y then turned back.
  const Pose2 a_from_b{1, 0, kPi / 2}, b_from_c{2, 0, -kPi / 2};
  const Pose2 a_from_c = Compose(a_from_b, b_from_c);
  EXPECT_NEAR(a_from_c.x_m, 1, 1e-15);
  EXPECT_NEAR(a_from_c.y_m, 2, 1e-15);
  EXPECT_EQ(a_from_c.yaw_rad, 0);
}

TEST(Pose2, HeadingsWrapToTheConvention) {
  const Pose2 c = Compose(Pose2{0, 0, 3}, Pose2{0, 0, 3});
  EXPECT_NEAR(c.yaw_rad, 6 - kTwoPi, 1e-15);
  EXPECT_EQ(Inverse(Pose2{0, 0, -kPi}).yaw_rad, kPi);
}

TEST(Pose2, InverseUndoesThePoseAndMatchesPose3) {
  const Pose2 a_from_b{3, -1, 2.2};
  const Pose2 id = Compose(a_from_b, Inverse(a_from_b));
  EXPECT_NEAR(id.x_m, 0, 1e-15);
  EXPECT_NEAR(id.y_m, 0, 1e-15);
  EXPECT_NEAR(id.yaw_rad, 0, 1e-15);
  const Vector2 p = Apply(a_from_b, Vector2{0.5, 2});
  const Vector3 q = Apply(PlanarPose3(3, -1, 0, 2.2), Vector3{0.5, 2, 0});
  EXPECT_NEAR(p[0], q[0], 1e-15);
  EXPECT_NEAR(p[1], q[1], 1e-15);
}

}  // namespace
}  // namespace ratsim::geometry
