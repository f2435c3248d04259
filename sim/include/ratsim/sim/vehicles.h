// Vehicles as MJCF generators: a quadrotor (park), a Pioneer-3DX-like differential-drive robot
// (lab) and a car (roads), each with named sensor-mount sites, plus embedding into a world's MJCF
// and ground-truth pose / velocity read-out for bodies and sites.
//
// Conventions: vehicle frames are x forward, y left, z up. Sensor sites use the same axes
// (x = viewing direction). Each camera-like site also has a MuJoCo <camera> of the same name
// (looking along the site's +x, image up = +z), so the renderer can use either. All geoms a
// vehicle owns are in geom group kVehicleGeomGroup: ray sensors exclude it with a geomgroup
// mask, and MuJoCo's default visual options do not draw group 3, so onboard cameras do not see
// the vehicle itself.
#pragma once

#include <array>
#include <string>

#include "ratsim/sim/world.h"

namespace ratsim::sim {

constexpr int kVehicleGeomGroup = 3;

struct Pose {
  double x_m = 0, y_m = 0, z_m = 0;
  double roll_rad = 0, pitch_rad = 0, yaw_rad = 0;  // Z-Y-X: yaw, then pitch, then roll
};

// Ground truth of a body or site frame: pose, and the velocity of the frame's origin (for a body
// its origin, not its centre of mass) with the angular velocity in the frame's own axes.
struct FrameState {
  Pose pose;
  std::array<double, 9> world_from_frame{};  // rotation, row-major
  // The same rotation as MuJoCo's quaternion (w, x, y, z), of which the matrix above is made.
  std::array<double, 4> world_from_frame_quat{1, 0, 0, 0};
  std::array<double, 3> linear_velocity_world_m_per_s{};
  std::array<double, 3> linear_velocity_local_m_per_s{};  // in the frame's own axes
  std::array<double, 3> angular_velocity_local_rad_per_s{};
};

// Read from MuJoCo's derived quantities (xpos, xmat, cvel). mj_step computes them at the start
// of a step, so after World::Step() they describe the state one step earlier; call
// RefreshKinematics first for the state after the step (it does not change what the next step
// computes, so determinism is unaffected).
FrameState BodyState(const World& world, int body_id);
FrameState SiteState(const World& world, int site_id);
void RefreshKinematics(World& world);

// Z-Y-X Euler angles of a row-major rotation matrix.
Pose PoseFromRotation(const double* xpos, const double* xmat);

// A vehicle's share of a model.
struct VehicleMjcf {
  std::string root_body;  // name of its top-level body
  std::string body;       // one <body> element for the <worldbody>
  std::string actuators;  // children of an <actuator> section
  std::string sensors;    // children of a <sensor> section (may be empty)
};

// Inserts the vehicle's body before the last </worldbody> of `world_mjcf` and its actuators and
// sensors in their own sections before </mujoco>. Throws SimError if either tag is missing.
std::string EmbedVehicle(const std::string& world_mjcf, const VehicleMjcf& vehicle);
// A flat floor (geom "floor", group 0) and a light: enough to drive or fly on in tests.
std::string MinimalWorldMjcf(double timestep_s = 0.002, double half_size_m = 100);

// --- Quadrotor -------------------------------------------------------------------------------
// Free body with four rotors in an X layout. Each rotor is a site actuator with first-order
// thrust dynamics (MuJoCo filter): force along the body z axis plus the rotor's reaction torque
// about z (alternating spin directions), so roll/pitch come from thrust differences and yaw from
// drag torque, as on a real airframe.
// Spawn z is the ground under the feet (the body origin is leg_height_m above it).
// Names: body "quadrotor" (joint "quadrotor_root"), sites "rotor0".."rotor3", actuators
// "thrust0".."thrust3", sites + cameras "camera_front", "camera_back", site "imu" (at the body
// origin).
struct QuadrotorSpec {
  double mass_kg = 0.8;
  std::array<double, 3> inertia_kg_m2{0.0060, 0.0060, 0.0110};
  double arm_m = 0.16;                  // centre to rotor axis
  double max_thrust_per_rotor_n = 4.0;  // thrust-to-weight about 2
  double yaw_torque_per_thrust_m = 0.016;
  double motor_time_constant_s = 0.02;
  double camera_pitch_down_rad = 0.0;  // both cameras, positive = looking down
  double leg_height_m = 0.08;          // body origin above the feet
};
VehicleMjcf QuadrotorMjcf(const QuadrotorSpec& spec = {}, const Pose& spawn = {});
// Rotor i: position in the body frame (x, y) and spin sign (+1: reaction torque +z).
std::array<double, 3> QuadrotorRotor(const QuadrotorSpec& spec, int i);

// --- Differential-drive robot (Pioneer-3DX-like) ---------------------------------------------
// Free body (9 kg, 0.455 x 0.38 m chassis), two driven wheels on hinge joints with armature (so
// the velocity servos stay stable at a 2 ms step) and a frictionless rear ball caster. The body
// origin is the middle of the wheel axle, at axle height: odometry refers to it. Spawn z is the
// ground under the robot.
// Names: body "robot" (joint "robot_root"), bodies "left_wheel"/"right_wheel", joints
// "left_wheel_joint"/"right_wheel_joint" (positive = rolling forward), actuators
// "left_wheel_motor"/"right_wheel_motor" (ctrl = wheel speed, rad/s), sites "laser",
// "sonar_ring", "kinect" (+ camera "kinect"), "imu" (at the body origin).
struct DiffDriveSpec {
  double mass_kg = 9.0;
  double wheel_radius_m = 0.0975;
  double axle_track_m = 0.33;
  double wheel_armature_kg_m2 = 0.05;
  double wheel_servo_gain_nm_s = 3.0;  // velocity actuator kv
  double max_wheel_speed_rad_per_s = 12.0;  // about 1.2 m/s
  double max_wheel_torque_nm = 5.0;
};
VehicleMjcf DiffDriveMjcf(const DiffDriveSpec& spec = {}, const Pose& spawn = {});

// --- Car --------------------------------------------------------------------------------------
// Kinematic bicycle driven through planar joints (slide x, slide y, hinge yaw) with stiff
// velocity servos: the driver turns speed and steering angle into the rear-axle velocity
// (v cos yaw, v sin yaw) and yaw rate v tan(steer) / wheelbase. Chosen over a wheeled,
// contact-driven car because at 10-15 m/s MuJoCo's soft tyre contacts creep sideways and
// bounce, which would need suspension and tyre tuning to gain nothing the SLAM tests use: the
// camera motion of a car on a flat road is planar with bicycle kinematics. The body stays at
// its spawn height (flat roads), roll and pitch are zero, geoms do not collide.
// Names: body "car", joints "car_x", "car_y", "car_yaw", actuators "car_vx", "car_vy",
// "car_yaw_rate", site + camera "windshield_camera", site "imu" (at the body origin). Body
// origin: rear-axle centre at ground level (spawn z).
struct CarSpec {
  double mass_kg = 1500;
  double yaw_inertia_kg_m2 = 2500;
  double wheelbase_m = 2.7;
  double length_m = 4.5;
  double width_m = 1.8;
  double height_m = 1.45;
  double rear_overhang_m = 0.9;
  double servo_time_constant_s = 0.05;  // velocity servo lag
};
VehicleMjcf CarMjcf(const CarSpec& spec = {}, const Pose& spawn = {});

}  // namespace ratsim::sim
