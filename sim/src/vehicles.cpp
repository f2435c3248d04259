#include "ratsim/sim/vehicles.h"

#include "ratsim/geometry/angles.h"
#include "ratsim/geometry/rotation.h"
#include "ratsim/sim/simulation.h"

#include <cmath>
#include <locale>
#include <sstream>

namespace ratsim::sim {
// Camera names of the vehicle models; VehicleCameraNames lists them for scenario checks.
constexpr char kQuadrotorFrontCamera[] = "camera_front";
constexpr char kQuadrotorBackCamera[] = "camera_back";
constexpr char kDiffDriveCamera[] = "kinect";
constexpr char kCarCamera[] = "windshield_camera";

std::vector<std::string> VehicleCameraNames(VehicleKind kind) {
  switch (kind) {
    case VehicleKind::kQuadrotor: return {kQuadrotorFrontCamera, kQuadrotorBackCamera};
    case VehicleKind::kDiffDrive: return {kDiffDriveCamera};
    case VehicleKind::kCar: return {kCarCamera};
  }
  return {};
}

namespace {

using geometry::kPi;

// Numbers in MJCF: C locale, enough digits to round-trip the spec.
struct Xml {
  std::ostringstream os;
  Xml() {
    os.imbue(std::locale::classic());
    os.precision(12);
  }
  template <class T>
  Xml& operator<<(const T& v) {
    os << v;
    return *this;
  }
  std::string str() const { return os.str(); }
};

// MJCF's quaternion order is w, x, y, z.
std::string Quat(const geometry::Quaternion& q) {
  Xml x;
  x << q.w() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z();
  return x.str();
}

// A sensor mount: site with vehicle axes and, if asked, a camera looking along the site's +x
// with image up along its +z (MuJoCo cameras look along their -z with +y up).
std::string Mount(const std::string& name, double x, double y, double z, double roll, double pitch,
                  double yaw, bool camera, const char* indent) {
  Xml s;
  s << indent << "<site name=\"" << name << "\" pos=\"" << x << ' ' << y << ' ' << z
    << "\" quat=\"" << Quat(geometry::QuaternionFromEuler(roll, pitch, yaw))
    << "\" size=\"0.01\" group=\"" << kVehicleGeomGroup << "\"/>\n";
  if (camera) {
    const geometry::Matrix3 r = geometry::RotationFromEuler(roll, pitch, yaw);
    s << indent << "<camera name=\"" << name << "\" pos=\"" << x << ' ' << y << ' ' << z
      << "\" xyaxes=\"" << -r(0, 1) << ' ' << -r(1, 1) << ' ' << -r(2, 1) << ' ' << r(0, 2) << ' '
      << r(1, 2) << ' ' << r(2, 2) << "\" fovy=\"60\"/>\n";
  }
  return s.str();
}

std::string Pos(const Pose& p) {
  Xml x;
  x << "pos=\"" << p.x_m << ' ' << p.y_m << ' ' << p.z_m << "\" quat=\""
    << Quat(geometry::QuaternionFromEuler(p.roll_rad, p.pitch_rad, p.yaw_rad)) << "\"";
  return x.str();
}

constexpr char kGroup[] = "group=\"3\"";

// For bodies, type mjOBJ_XBODY: the body frame (origin and axes). mjOBJ_BODY would give the
// centre of mass and the principal axes of inertia, which for the robot are turned away from its
// x forward / z up (its yaw rate would show up on another axis).
void FillVelocities(const World& world, int type, int id, FrameState& out) {
  double v[6];
  mj_objectVelocity(world.model(), world.data(), type, id, v, 1);  // local: [angular, linear]
  double w[6];
  mj_objectVelocity(world.model(), world.data(), type, id, w, 0);
  for (int i = 0; i < 3; ++i) {
    out.angular_velocity_local_rad_per_s[i] = v[i];
    out.linear_velocity_local_m_per_s[i] = v[3 + i];
    out.linear_velocity_world_m_per_s[i] = w[3 + i];
  }
}

}  // namespace

Pose PoseFromRotation(const double* xpos, const double* r) {
  Pose p;
  p.x_m = xpos[0];
  p.y_m = xpos[1];
  p.z_m = xpos[2];
  const geometry::Matrix3 m{{r[0], r[1], r[2]}, {r[3], r[4], r[5]}, {r[6], r[7], r[8]}};
  const geometry::EulerZyx e = geometry::EulerFromRotation(m);
  p.roll_rad = e.roll_rad;
  p.pitch_rad = e.pitch_rad;
  p.yaw_rad = e.yaw_rad;
  return p;
}

FrameState BodyState(const World& world, int body_id) {
  const mjData* d = world.data();
  FrameState s;
  s.pose = PoseFromRotation(d->xpos + 3 * body_id, d->xmat + 9 * body_id);
  for (int i = 0; i < 9; ++i) s.world_from_frame[i] = d->xmat[9 * body_id + i];
  for (int i = 0; i < 4; ++i) s.world_from_frame_quat[i] = d->xquat[4 * body_id + i];
  FillVelocities(world, mjOBJ_XBODY, body_id, s);
  return s;
}

FrameState SiteState(const World& world, int site_id) {
  const mjData* d = world.data();
  FrameState s;
  s.pose = PoseFromRotation(d->site_xpos + 3 * site_id, d->site_xmat + 9 * site_id);
  for (int i = 0; i < 9; ++i) s.world_from_frame[i] = d->site_xmat[9 * site_id + i];
  // MuJoCo keeps no site quaternion; its site_xmat is made from this product (mj_kinematics).
  const mjModel* m = world.model();
  mju_mulQuat(s.world_from_frame_quat.data(), d->xquat + 4 * m->site_bodyid[site_id],
              m->site_quat + 4 * site_id);
  FillVelocities(world, mjOBJ_SITE, site_id, s);
  return s;
}

void RefreshKinematics(World& world) {
  mj_kinematics(world.model(), world.data());
  mj_comPos(world.model(), world.data());
  mj_comVel(world.model(), world.data());
}

std::string EmbedVehicle(const std::string& world_mjcf, const VehicleMjcf& vehicle) {
  const size_t wb = world_mjcf.rfind("</worldbody>");
  const size_t end = world_mjcf.rfind("</mujoco>");
  if (wb == std::string::npos || end == std::string::npos || end < wb) {
    throw SimError("EmbedVehicle: the world MJCF needs a <worldbody> and a closing </mujoco>");
  }
  std::string out = world_mjcf.substr(0, wb);
  out += vehicle.body;
  out += world_mjcf.substr(wb, end - wb);
  if (!vehicle.actuators.empty()) out += "  <actuator>\n" + vehicle.actuators + "  </actuator>\n";
  if (!vehicle.sensors.empty()) out += "  <sensor>\n" + vehicle.sensors + "  </sensor>\n";
  out += world_mjcf.substr(end);
  return out;
}

std::string MinimalWorldMjcf(double timestep_s, double half_size_m) {
  Xml x;
  x << "<mujoco model=\"minimal\">\n"
    << "  <option timestep=\"" << timestep_s << "\"/>\n"
    << "  <worldbody>\n"
    << "    <light name=\"sun\" directional=\"true\" pos=\"0 0 10\" dir=\"0 0 -1\"/>\n"
    << "    <geom name=\"floor\" type=\"plane\" size=\"" << half_size_m << ' ' << half_size_m
    << " 0.1\" friction=\"1 0.005 0.0001\"/>\n"
    << "  </worldbody>\n"
    << "</mujoco>\n";
  return x.str();
}

std::array<double, 3> QuadrotorRotor(const QuadrotorSpec& spec, int i) {
  // X layout: front-left, back-left, back-right, front-right; diagonal rotors spin alike.
  const double a = spec.arm_m / std::sqrt(2.0);
  static constexpr double kX[4] = {1, -1, -1, 1}, kY[4] = {1, 1, -1, -1}, kSpin[4] = {1, -1, 1, -1};
  return {kX[i] * a, kY[i] * a, kSpin[i]};
}

VehicleMjcf QuadrotorMjcf(const QuadrotorSpec& s, const Pose& spawn_in) {
  Pose spawn = spawn_in;
  spawn.z_m += s.leg_height_m;  // spawn z is the floor under the feet
  Xml b;
  const double h = s.leg_height_m;
  b << "    <body name=\"quadrotor\" " << Pos(spawn) << ">\n"
    << "      <freejoint name=\"quadrotor_root\"/>\n"
    // Explicit inertia: the airframe's geoms are for looks and contact, not mass.
    << "      <inertial pos=\"0 0 0\" mass=\"" << s.mass_kg << "\" diaginertia=\""
    << s.inertia_kg_m2[0] << ' ' << s.inertia_kg_m2[1] << ' ' << s.inertia_kg_m2[2] << "\"/>\n"
    << "      <geom name=\"quadrotor_hull\" type=\"box\" size=\"0.06 0.05 0.025\" " << kGroup
    << " rgba=\"0.2 0.2 0.25 1\"/>\n";
  for (int i = 0; i < 4; ++i) {
    const auto r = QuadrotorRotor(s, i);
    b << "      <geom name=\"quadrotor_arm" << i << "\" type=\"capsule\" fromto=\"0 0 0.01 " << r[0]
      << ' ' << r[1] << " 0.01\" size=\"0.008\" " << kGroup << " rgba=\"0.3 0.3 0.3 1\"/>\n"
      << "      <geom name=\"quadrotor_prop" << i << "\" type=\"cylinder\" pos=\"" << r[0] << ' '
      << r[1] << " 0.03\" size=\"0.06 0.004\" contype=\"0\" conaffinity=\"0\" " << kGroup
      << " rgba=\"0.8 0.8 0.8 0.5\"/>\n"
      << "      <geom name=\"quadrotor_foot" << i << "\" type=\"sphere\" pos=\"" << 0.5 * r[0]
      << ' ' << 0.5 * r[1] << ' ' << -(h - 0.01) << "\" size=\"0.01\" " << kGroup << "/>\n"
      << "      <site name=\"rotor" << i << "\" pos=\"" << r[0] << ' ' << r[1]
      << " 0.03\" size=\"0.01\" " << kGroup << "/>\n";
  }
  b << "      <site name=\"imu\" pos=\"0 0 0\" size=\"0.01\" " << kGroup << "/>\n"
    << Mount(kQuadrotorFrontCamera, 0.07, 0, 0, 0, s.camera_pitch_down_rad, 0, true, "      ")
    << Mount(kQuadrotorBackCamera, -0.07, 0, 0, 0, s.camera_pitch_down_rad, kPi, true, "      ")
    << "    </body>\n";
  Xml a;
  for (int i = 0; i < 4; ++i) {
    const auto r = QuadrotorRotor(s, i);
    a << "    <general name=\"thrust" << i << "\" site=\"rotor" << i << "\" gear=\"0 0 1 0 0 "
      << r[2] * s.yaw_torque_per_thrust_m << "\" dyntype=\"filter\" dynprm=\""
      << s.motor_time_constant_s << "\" ctrllimited=\"true\" ctrlrange=\"0 "
      << s.max_thrust_per_rotor_n << "\"/>\n";
  }
  Xml sensors;
  sensors << "    <gyro name=\"quadrotor_gyro\" site=\"imu\"/>\n"
          << "    <accelerometer name=\"quadrotor_accel\" site=\"imu\"/>\n";
  return {"quadrotor", b.str(), a.str(), sensors.str()};
}

VehicleMjcf DiffDriveMjcf(const DiffDriveSpec& s, const Pose& spawn_in) {
  Pose spawn = spawn_in;
  spawn.z_m += s.wheel_radius_m;  // spawn z is the floor under the robot
  const double r = s.wheel_radius_m, caster_r = 0.03;
  const double wheel_mass = 0.6, caster_mass = 0.2;
  Xml b;
  b << "    <body name=\"robot\" " << Pos(spawn) << ">\n"
    << "      <freejoint name=\"robot_root\"/>\n"
    << "      <geom name=\"robot_chassis\" type=\"box\" pos=\"-0.04 0 0.08\" size=\"0.2275 0.19 0.09\" mass=\""
    << s.mass_kg - 2 * wheel_mass - caster_mass << "\" " << kGroup
    << " rgba=\"0.7 0.1 0.1 1\"/>\n"
    // Frictionless ball caster: priority makes its condim 1 win over the floor's.
    << "      <geom name=\"robot_caster\" type=\"sphere\" pos=\"-0.2 0 " << -(r - caster_r)
    << "\" size=\"" << caster_r << "\" mass=\"" << caster_mass
    << "\" condim=\"1\" priority=\"1\" " << kGroup << "/>\n";
  for (int side = 0; side < 2; ++side) {
    const char* name = side == 0 ? "left" : "right";
    const double y = (side == 0 ? 0.5 : -0.5) * s.axle_track_m;
    b << "      <body name=\"" << name << "_wheel\" pos=\"0 " << y << " 0\">\n"
      << "        <joint name=\"" << name << "_wheel_joint\" type=\"hinge\" axis=\"0 1 0\" armature=\""
      << s.wheel_armature_kg_m2 << "\"/>\n"
      // Contact through a sphere: one contact point straight under the axle, so the rolling
      // radius and the track are exact. A cylinder's two rim contacts scrub in turns (about 1%
      // heading error per revolution of the robot). The cylinder is for looks only.
      << "        <geom name=\"" << name << "_wheel_geom\" type=\"sphere\" size=\"" << r
      << "\" mass=\"" << wheel_mass << "\" friction=\"1.2 0.005 0.0001\" rgba=\"0 0 0 0\" "
      << kGroup << "/>\n"
      << "        <geom name=\"" << name << "_wheel_visual\" type=\"cylinder\" size=\"" << r
      << " 0.02\" quat=\"0.707106781187 0.707106781187 0 0\" mass=\"0\" contype=\"0\" "
      << "conaffinity=\"0\" " << kGroup << " rgba=\"0.1 0.1 0.1 1\"/>\n"
      << "      </body>\n";
  }
  b << Mount("laser", 0.12, 0, 0.2, 0, 0, 0, false, "      ")
    // ARIA's sonar positions (Pioneer3dxFrontSonars) are relative to the centre of rotation,
    // the axle middle: the ring's frame sits there, at transducer height.
    << Mount("sonar_ring", 0, 0, 0.09, 0, 0, 0, false, "      ")
    << Mount(kDiffDriveCamera, 0.05, 0, 0.65, 0, 0, 0, true, "      ")
    << Mount("imu", 0, 0, 0, 0, 0, 0, false, "      ") << "    </body>\n";
  Xml a;
  for (const char* name : {"left", "right"}) {
    a << "    <velocity name=\"" << name << "_wheel_motor\" joint=\"" << name << "_wheel_joint\" kv=\""
      << s.wheel_servo_gain_nm_s << "\" ctrllimited=\"true\" ctrlrange=\""
      << -s.max_wheel_speed_rad_per_s << ' ' << s.max_wheel_speed_rad_per_s
      << "\" forcelimited=\"true\" forcerange=\"" << -s.max_wheel_torque_nm << ' '
      << s.max_wheel_torque_nm << "\"/>\n";
  }
  return {"robot", b.str(), a.str(), ""};
}

VehicleMjcf CarMjcf(const CarSpec& s, const Pose& spawn) {
  // The body frame carries the spawn yaw; slide axes are given in it so that they point along
  // world x and y, and the hinge adds to the spawn yaw.
  const double c = std::cos(spawn.yaw_rad), sn = std::sin(spawn.yaw_rad);
  Pose flat = spawn;
  flat.roll_rad = flat.pitch_rad = 0;
  const double cx = 0.5 * s.length_m - s.rear_overhang_m;  // box centre ahead of the rear axle
  const double wheel_r = 0.32;
  Xml b;
  b << "    <body name=\"car\" " << Pos(flat) << ">\n"
    << "      <joint name=\"car_x\" type=\"slide\" axis=\"" << c << ' ' << -sn << " 0\"/>\n"
    << "      <joint name=\"car_y\" type=\"slide\" axis=\"" << sn << ' ' << c << " 0\"/>\n"
    << "      <joint name=\"car_yaw\" type=\"hinge\" axis=\"0 0 1\"/>\n"
    // Centre of mass on the yaw axis: no coupling between the planar joints.
    << "      <inertial pos=\"0 0 0.5\" mass=\"" << s.mass_kg << "\" diaginertia=\""
    << 0.4 * s.yaw_inertia_kg_m2 << ' ' << s.yaw_inertia_kg_m2 << ' ' << s.yaw_inertia_kg_m2
    << "\"/>\n"
    << "      <geom name=\"car_body\" type=\"box\" pos=\"" << cx << " 0 " << 0.25 + 0.5 * 0.55
    << "\" size=\"" << 0.5 * s.length_m << ' ' << 0.5 * s.width_m
    << " 0.275\" contype=\"0\" conaffinity=\"0\" " << kGroup << " rgba=\"0.2 0.3 0.7 1\"/>\n"
    << "      <geom name=\"car_cabin\" type=\"box\" pos=\"" << cx - 0.2 << " 0 "
    << 0.8 + 0.5 * (s.height_m - 0.8) << "\" size=\"" << 0.28 * s.length_m << ' '
    << 0.45 * s.width_m << ' ' << 0.5 * (s.height_m - 0.8)
    << "\" contype=\"0\" conaffinity=\"0\" " << kGroup << " rgba=\"0.6 0.7 0.8 0.6\"/>\n";
  for (int i = 0; i < 4; ++i) {
    const double x = i < 2 ? s.wheelbase_m : 0.0, y = (i % 2 ? -0.5 : 0.5) * (s.width_m - 0.2);
    b << "      <geom name=\"car_wheel" << i << "\" type=\"cylinder\" pos=\"" << x << ' ' << y << ' '
      << wheel_r << "\" size=\"" << wheel_r
      << " 0.1\" quat=\"0.707106781187 0.707106781187 0 0\" contype=\"0\" conaffinity=\"0\" "
      << kGroup << " rgba=\"0.05 0.05 0.05 1\"/>\n";
  }
  b << Mount(kCarCamera, 0.55 * s.wheelbase_m, 0, 1.25, 0, 0, 0, true, "      ")
    << Mount("imu", 0, 0, 0, 0, 0, 0, false, "      ") << "    </body>\n";
  const double kv_lin = s.mass_kg / s.servo_time_constant_s;
  const double kv_yaw = s.yaw_inertia_kg_m2 / s.servo_time_constant_s;
  Xml a;
  a << "    <velocity name=\"car_vx\" joint=\"car_x\" kv=\"" << kv_lin << "\"/>\n"
    << "    <velocity name=\"car_vy\" joint=\"car_y\" kv=\"" << kv_lin << "\"/>\n"
    << "    <velocity name=\"car_yaw_rate\" joint=\"car_yaw\" kv=\"" << kv_yaw << "\"/>\n";
  return {"car", b.str(), a.str(), ""};
}

}  // namespace ratsim::sim
