#include "datasets/dataset_export.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <optional>
#include <set>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "datasets/optical_frames.h"
#include "datasets/rosbag_export.h"
#include "datasets/mcap_streams.h"
#include "common/errors.h"
#include "common/png_file.h"
#include "common/run_folder.h"
#include "ratslam/io/params_json.h"
#include "ratsim/text/number_text.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;
using geometry::Pose3;

// Depth PNGs (TUM's convention, used for every format that writes depth): 16-bit, 5000 = 1 m.
constexpr double kDepthUnitsPerM = 5000;

// TUM's timestamp style (and file names): seconds with microseconds.
std::string Stamp6(double t) { return fmt::format("{:.6f}", t == 0 ? 0.0 : t); }
std::int64_t Nanoseconds(double t) { return std::llround(t * 1e9); }

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string Join(const std::vector<std::string>& items, const char* sep) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : sep) + s;
  return out;
}

// A file name from a sensor name: letters, digits, '-', '_' and '.' kept, the rest '_'.
std::string SafeName(const std::string& name) {
  std::string out = name;
  for (char& c : out) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  }
  if (out.empty() || out[0] == '.') out = "_" + out;
  return out;
}

void CreateDir(const fs::path& p) {
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) throw std::runtime_error(p.string() + ": cannot create folder: " + ec.message());
}

// A text file written row by row; every failure names the file.
class TextFile {
 public:
  void Open(const fs::path& file) {
    path_ = file;
    out_.open(file, std::ios::binary);
    if (!out_) throw std::runtime_error(file.string() + ": cannot create");
  }
  bool is_open() const { return out_.is_open(); }
  void Write(const std::string& text) {
    out_ << text;
    if (!out_) throw std::runtime_error(path_.string() + ": write failed");
  }
  void Close() {
    if (!out_.is_open()) return;
    out_.close();
    if (!out_) throw std::runtime_error(path_.string() + ": write failed");
  }

 private:
  fs::path path_;
  std::ofstream out_;
};

// Metric depth -> 16-bit PNG values; 0 where nothing returned or the depth does not fit
// (above 65535 / 5000 = 13.1 m).
cv::Mat DepthImage(const cv::Mat& depth_m) {
  cv::Mat out(depth_m.size(), CV_16UC1, cv::Scalar(0));
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* in = depth_m.ptr<float>(r);
    std::uint16_t* o = out.ptr<std::uint16_t>(r);
    for (int c = 0; c < depth_m.cols; ++c) {
      const double d = in[c];
      if (!(d > 0) || !std::isfinite(d)) continue;
      const double v = std::round(d * kDepthUnitsPerM);
      if (v >= 1 && v <= 65535) o[c] = static_cast<std::uint16_t>(v);
    }
  }
  return out;
}

using dataset::CleanMount;

bool IsFisheye(const sim::CameraInfo& c) { return c.model == "equidistant"; }

// One exported camera.
struct Camera {
  size_t index = 0;  // in StreamInfo::cameras and SensorFrame::cameras
  sim::CameraInfo info;
  std::int64_t images = 0, dropped = 0;
};

// What every writer reads: the stream, the selection, and the rigid mounts taken from the first
// frame (sensors are fixed to the body).
struct Context {
  const sim::StreamInfo* info = nullptr;
  const ExportOptions* options = nullptr;
  fs::path root;
  std::vector<Camera> cameras;
  std::vector<Pose3> body_from_optical;  // per exported camera, optical axes
  std::vector<Pose3> body_from_range;    // per range sensor, its own axes
  double first_time_s = 0, last_time_s = 0;
  std::int64_t frames = 0;

  bool Delivered(const sim::SensorFrame& f, size_t k) const {
    const auto& c = f.cameras[cameras[k].index];
    return c.fault != sim::FrameFault::kDropped && !c.bgr.empty();
  }
  bool HasDepth(const sim::SensorFrame& f, size_t k) const {
    return cameras[k].info.depth && !f.cameras[cameras[k].index].depth_m.empty();
  }
  void Png(const std::string& relative, const cv::Mat& image) const {
    WritePng(root / relative, image, {options->png_compression});
  }
};

// 4x4 row-major matrix text of a rigid transform, EuRoC's T_BS layout.
std::string MatrixData(const Pose3& T, const char* indent) {
  std::string s = "[";
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      const double v = r == 3 ? (c == 3 ? 1.0 : 0.0) : (c == 3 ? T.t[r] : T.R(r, c));
      s += ExactNumberUnsignedZero(v);
      if (r < 3 || c < 3) s += c == 3 ? std::string(",\n") + indent : std::string(", ");
    }
  }
  return s + "]";
}

std::string DistortionModel(const sim::CameraInfo& c) {
  return IsFisheye(c) ? "equidistant" : "radial-tangential";
}

// camera.yaml for formats without a camera model of their own (TUM, KITTI, folder): one entry
// per image folder, in the EuRoC/Kalibr vocabulary.
std::string CameraYaml(const Context& ctx, const std::vector<std::string>& folders) {
  std::string s =
      "# Exported cameras, keyed by image folder. Intrinsics [fu, fv, cu, cv] in pixels, OpenCV\n"
      "# convention (pixel centres at integer coordinates). equidistant: r = f * theta (the\n"
      "# Kannala-Brandt / OpenCV fisheye model with all coefficients 0). T_BS: body-from-camera,\n"
      "# camera in optical axes (x right, y down, z forward), row-major 4x4, from the first frame.\n";
  for (size_t k = 0; k < ctx.cameras.size(); ++k) {
    const sim::CameraInfo& c = ctx.cameras[k].info;
    s += fmt::format("{}:\n", folders[k]);
    s += fmt::format("  name: {}\n", c.name);
    s += "  camera_model: pinhole\n";
    s += fmt::format("  distortion_model: {}\n", DistortionModel(c));
    s += "  distortion_coefficients: [0, 0, 0, 0]\n";
    s += fmt::format("  intrinsics: [{}, {}, {}, {}]\n", ExactNumberUnsignedZero(c.fx_px),
                     ExactNumberUnsignedZero(c.fy_px), ExactNumberUnsignedZero(c.cx_px),
                     ExactNumberUnsignedZero(c.cy_px));
    s += fmt::format("  resolution: [{}, {}]\n", c.width_px, c.height_px);
    s += fmt::format("  fov_deg: {}\n", ExactNumberUnsignedZero(c.fov_deg));
    s += fmt::format("  depth: {}\n", c.depth ? "true" : "false");
    if (c.depth) {
      s += fmt::format("  depth_units_per_m: {}\n", ExactNumberUnsignedZero(kDepthUnitsPerM));
      s += fmt::format("  depth_meaning: {}\n", IsFisheye(c) ? "range along the pixel ray" : "distance along the optical axis (z)");
      s += fmt::format("  depth_valid_m: [{}, {}]\n", ExactNumberUnsignedZero(c.depth_min_m),
                       ExactNumberUnsignedZero(c.depth_max_m));
    }
    s += fmt::format("  rate_hz: {}\n", ExactNumberUnsignedZero(ctx.info->frame_rate_hz));
    s += fmt::format("  T_BS: {}\n", MatrixData(ctx.body_from_optical[k], "         "));
  }
  return s;
}

// Writes one format's files; the files shared by every format are written by the exporter.
class FormatWriter {
 public:
  explicit FormatWriter(Context& ctx) : ctx_(ctx) {}
  virtual ~FormatWriter() = default;
  virtual void Begin() = 0;
  // Writes the frame; (*files)[k] receives camera k's image path relative to the root.
  virtual void Frame(const sim::SensorFrame& f, std::vector<std::string>* files) = 0;
  virtual void End() = 0;
  virtual std::string Readme() const = 0;  // the README section on this format's files
  // What `ratsim replay` is given to replay the export (DATASET: the export's folder).
  virtual std::string ReplayInput() const { return "DATASET"; }

 protected:
  Context& ctx_;
};

// Increasing frame times at the resolution a format names files by.
class TickCheck {
 public:
  TickCheck(const char* what, double per_s) : what_(what), per_s_(per_s) {}
  std::int64_t Next(const sim::SensorFrame& f) {
    const std::int64_t tick = std::llround(f.time_s * per_s_);
    if (have_ && tick <= last_) {
      throw InputError(
          fmt::format("stream: frame {}: time {} s is not after the previous frame at "
                      "the {} resolution of the file names",
                      f.index, ExactNumberUnsignedZero(f.time_s), what_));
    }
    have_ = true;
    last_ = tick;
    return tick;
  }

 private:
  const char* what_;
  double per_s_;
  bool have_ = false;
  std::int64_t last_ = 0;
};

// ---- TUM RGB-D ----------------------------------------------------------------------------

class TumWriter : public FormatWriter {
 public:
  using FormatWriter::FormatWriter;
  void Begin() override {
    const sim::StreamInfo& info = *ctx_.info;
    label_ = fmt::format("ratsim {} {} seed {}", info.world, info.vehicle, info.seed);
    depth_ = ctx_.cameras[0].info.depth;
    CreateDir(ctx_.root / "rgb");
    rgb_.Open(ctx_.root / "rgb.txt");
    rgb_.Write(fmt::format("# color images\n# file: '{}'\n# timestamp filename\n", label_));
    if (depth_) {
      CreateDir(ctx_.root / "depth");
      depth_file_.Open(ctx_.root / "depth.txt");
      depth_file_.Write(fmt::format("# depth maps\n# file: '{}'\n# timestamp filename\n", label_));
      assoc_.Open(ctx_.root / "associations.txt");
    }
    gt_.Open(ctx_.root / "groundtruth.txt");
    gt_.Write(fmt::format("# ground truth trajectory\n# file: '{}'\n# timestamp tx ty tz qx qy qz qw\n", label_));
  }

  void Frame(const sim::SensorFrame& f, std::vector<std::string>* files) override {
    ticks_.Next(f);
    const std::string t = Stamp6(f.time_s);
    const sim::CameraSample& c = f.cameras[ctx_.cameras[0].index];
    // The pose of the camera's optical frame, TUM's ground truth.
    const Pose3 T = dataset::OpticalPose(c.pose);
    const geometry::Quaternion q = geometry::QuaternionFromRotation(T.R);
    gt_.Write(fmt::format("{} {} {} {} {} {} {} {}\n", t, ExactNumberUnsignedZero(T.t[0]), ExactNumberUnsignedZero(T.t[1]), ExactNumberUnsignedZero(T.t[2]),
                          ExactNumberUnsignedZero(q.x()), ExactNumberUnsignedZero(q.y()), ExactNumberUnsignedZero(q.z()), ExactNumberUnsignedZero(q.w())));
    if (!ctx_.Delivered(f, 0)) return;
    const std::string rgb = "rgb/" + t + ".png";
    ctx_.Png(rgb, c.bgr);
    rgb_.Write(t + " " + rgb + "\n");
    (*files)[0] = rgb;
    if (depth_ && ctx_.HasDepth(f, 0)) {
      const std::string depth = "depth/" + t + ".png";
      ctx_.Png(depth, DepthImage(c.depth_m));
      depth_file_.Write(t + " " + depth + "\n");
      assoc_.Write(t + " " + rgb + " " + t + " " + depth + "\n");
    }
  }

  void End() override {
    rgb_.Close();
    depth_file_.Close();
    assoc_.Close();
    gt_.Close();
    WriteTextFile(ctx_.root / "camera.yaml", CameraYaml(ctx_, {"rgb"}));
  }

  std::string Readme() const override {
    const sim::CameraInfo& c = ctx_.cameras[0].info;
    std::string s =
        "## TUM RGB-D files\n\n"
        "- `rgb/<timestamp>.png`: colour images (8-bit, 3 channels) of camera `" + c.name + "`.\n";
    if (c.depth) {
      s += "- `depth/<timestamp>.png`: depth, 16-bit, 5000 = 1 m, 0 = no return (also depths beyond\n"
           "  13.1 m, which 16 bits cannot hold). " +
           std::string(IsFisheye(c) ? "This camera is a fisheye: depth is the range along each pixel's ray.\n"
                                    : "Depth is the distance along the optical axis.\n") +
           "- `depth.txt`: `timestamp filename` per depth image.\n"
           "- `associations.txt`: `timestamp rgb/file timestamp depth/file` (colour and depth are\n"
           "  taken at the same instant).\n";
    } else {
      s += "- No depth: the camera has none (no depth/, depth.txt or associations.txt).\n";
    }
    s += "- `rgb.txt`: `timestamp filename` per colour image, after 3 comment lines.\n"
         "- `groundtruth.txt`: `timestamp tx ty tz qx qy qz qw`, the pose of the camera's optical\n"
         "  frame (x right, y down, z forward) in the world frame, one line per frame (dropped\n"
         "  frames included: the truth exists while the image does not).\n"
         "- `camera.yaml`: the camera model and mount (TUM's own files do not carry one).\n";
    if (IsFisheye(c)) {
      s += "- The camera is a fisheye (equidistant, r = f * theta): TUM's tools assume a pinhole,\n"
           "  so read the model from camera.yaml.\n";
    }
    return s + "\n";
  }

 private:
  std::string label_;
  bool depth_ = false;
  TickCheck ticks_{"microsecond", 1e6};
  TextFile rgb_, depth_file_, assoc_, gt_;
};

// ---- EuRoC / ASL --------------------------------------------------------------------------

class EurocWriter : public FormatWriter {
 public:
  using FormatWriter::FormatWriter;
  void Begin() override {
    const fs::path mav = ctx_.root / "mav0";
    cams_.resize(ctx_.cameras.size());
    for (size_t k = 0; k < ctx_.cameras.size(); ++k) {
      CreateDir(mav / fmt::format("cam{}", k) / "data");
      cams_[k].Open(mav / fmt::format("cam{}", k) / "data.csv");
      cams_[k].Write("#timestamp [ns],filename\n");
    }
    CreateDir(mav / "state_groundtruth_estimate0");
    gt_.Open(mav / "state_groundtruth_estimate0" / "data.csv");
    gt_.Write(
        "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
        "q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], "
        "b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], "
        "b_a_RS_S_z [m s^-2]\n");
  }

  void Frame(const sim::SensorFrame& f, std::vector<std::string>* files) override {
    const std::int64_t ns = ticks_.Next(f);
    for (size_t k = 0; k < ctx_.cameras.size(); ++k) {
      if (!ctx_.Delivered(f, k)) continue;
      const std::string name = fmt::format("{}.png", ns);
      const std::string rel = fmt::format("mav0/cam{}/data/{}", k, name);
      ctx_.Png(rel, f.cameras[ctx_.cameras[k].index].bgr);
      cams_[k].Write(fmt::format("{},{}\n", ns, name));
      (*files)[k] = rel;
    }
    // The body's exact state; the stream does not carry the IMU biases, so bw and ba are 0.
    const sim::TruthState& v = f.vehicle;
    const geometry::Quaternion q = geometry::QuaternionFromRotation(dataset::FromTruth(v).R);
    gt_.Write(fmt::format("{},{},{},{},{},{},{},{},{},{},{},0,0,0,0,0,0\n", ns, ExactNumberUnsignedZero(v.x_m), ExactNumberUnsignedZero(v.y_m),
                          ExactNumberUnsignedZero(v.z_m), ExactNumberUnsignedZero(q.w()), ExactNumberUnsignedZero(q.x()), ExactNumberUnsignedZero(q.y()), ExactNumberUnsignedZero(q.z()), ExactNumberUnsignedZero(v.vx_m_per_s),
                          ExactNumberUnsignedZero(v.vy_m_per_s), ExactNumberUnsignedZero(v.vz_m_per_s)));
    for (const sim::ImuSample& s : f.imu) {
      if (!imu_.is_open()) {
        CreateDir(ctx_.root / "mav0" / "imu0");
        imu_.Open(ctx_.root / "mav0" / "imu0" / "data.csv");
        imu_.Write("#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
                   "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n");
      }
      const std::int64_t t = Nanoseconds(s.time_s);
      if (imu_samples_ > 0 && t <= last_imu_ns_) {
        throw InputError(
            fmt::format("stream: frame {}: IMU sample at {} s is not after the previous "
                        "one at nanosecond resolution",
                        f.index, ExactNumberUnsignedZero(s.time_s)));
      }
      if (imu_samples_ == 0) first_imu_s_ = s.time_s;
      last_imu_s_ = s.time_s;
      last_imu_ns_ = t;
      ++imu_samples_;
      imu_.Write(fmt::format("{},{},{},{},{},{},{}\n", t,
                             ExactNumberUnsignedZero(s.gyro_rad_per_s[0]),
                             ExactNumberUnsignedZero(s.gyro_rad_per_s[1]),
                             ExactNumberUnsignedZero(s.gyro_rad_per_s[2]),
                             ExactNumberUnsignedZero(s.accel_m_per_s2[0]),
                             ExactNumberUnsignedZero(s.accel_m_per_s2[1]),
                             ExactNumberUnsignedZero(s.accel_m_per_s2[2])));
    }
  }

  void End() override {
    for (auto& c : cams_) c.Close();
    gt_.Close();
    imu_.Close();
    const fs::path mav = ctx_.root / "mav0";
    const char* indent = "         ";
    for (size_t k = 0; k < ctx_.cameras.size(); ++k) {
      const sim::CameraInfo& c = ctx_.cameras[k].info;
      WriteTextFile(
          mav / fmt::format("cam{}", k) / "sensor.yaml",
          fmt::format(
              "# General sensor definitions.\nsensor_type: camera\ncomment: 'ratsim camera {}'\n\n"
              "# Sensor extrinsics wrt. the body-frame.\nT_BS:\n  cols: 4\n  rows: 4\n  data: "
              "{}\n\n"
              "# Camera specific definitions.\nrate_hz: {}\nresolution: [{}, {}]\n"
              "camera_model: pinhole\nintrinsics: [{}, {}, {}, {}] #fu, fv, cu, cv\n"
              "distortion_model: {}\ndistortion_coefficients: [0, 0, 0, 0]\n",
              c.name, MatrixData(ctx_.body_from_optical[k], indent),
              ExactNumberUnsignedZero(ctx_.info->frame_rate_hz), c.width_px, c.height_px,
              ExactNumberUnsignedZero(c.fx_px), ExactNumberUnsignedZero(c.fy_px),
              ExactNumberUnsignedZero(c.cx_px), ExactNumberUnsignedZero(c.cy_px),
              DistortionModel(c)));
    }
    if (imu_samples_ > 0) {
      const sim::ImuNoiseConfig& n = ctx_.options->imu_noise;
      double rate = ctx_.info->imu_rate_hz;
      if (!(rate > 0) && imu_samples_ > 1) rate = (imu_samples_ - 1) / (last_imu_s_ - first_imu_s_);
      WriteTextFile(
          mav / "imu0" / "sensor.yaml",
          fmt::format("#Default imu sensor yaml file\nsensor_type: imu\ncomment: 'ratsim IMU at the "
                      "vehicle site imu'\n\n# Sensor extrinsics wrt. the body-frame.\nT_BS:\n  cols: 4\n"
                      "  rows: 4\n  data: {}\nrate_hz: {}\n\n# inertial sensor noise model parameters (static)\n"
                      "gyroscope_noise_density: {}     # [ rad / s / sqrt(Hz) ]   ( gyro \"white noise\" )\n"
                      "gyroscope_random_walk: {}       # [ rad / s^2 / sqrt(Hz) ] ( gyro bias diffusion )\n"
                      "accelerometer_noise_density: {}  # [ m / s^2 / sqrt(Hz) ]  ( accel \"white noise\" )\n"
                      "accelerometer_random_walk: {}    # [ m / s^3 / sqrt(Hz) ]  ( accel bias diffusion )\n",
                      MatrixData(Pose3{}, indent), ExactNumberUnsignedZero(rate), ExactNumberUnsignedZero(n.gyro_noise_density), ExactNumberUnsignedZero(n.gyro_random_walk),
                      ExactNumberUnsignedZero(n.accel_noise_density), ExactNumberUnsignedZero(n.accel_random_walk)));
    }
    WriteTextFile(mav / "state_groundtruth_estimate0" / "sensor.yaml",
                  fmt::format("# The exact simulated state of the body frame.\nsensor_type: "
                              "visual-inertial\ncomment: 'ratsim ground truth: exact body pose and "
                              "velocity; biases not carried by the stream (0)'\n\nT_BS:\n  cols: 4\n"
                              "  rows: 4\n  data: {}\n",
                              MatrixData(Pose3{}, indent)));
    WriteTextFile(mav / "body.yaml",
                  "# The body frame is the vehicle's: x forward, y left, z up, at the vehicle's\n"
                  "# origin. The IMU (site imu) has the body's axes and origin.\n"
                  "comment: 'ratsim vehicle body frame'\n");
  }

  std::string Readme() const override {
    std::string s =
        "## EuRoC / ASL files\n\n"
        "- `mav0/cam<k>/data/<timestamp ns>.png`: colour images (8-bit, 3 channels; EuRoC's own\n"
        "  are grey), `mav0/cam<k>/data.csv`: `#timestamp [ns],filename`.\n"
        "- `mav0/cam<k>/sensor.yaml`: intrinsics `[fu, fv, cu, cv]`, resolution, rate and `T_BS`,\n"
        "  the body-from-camera transform (camera in optical axes: x right, y down, z forward) from\n"
        "  the first frame's truth. Distortion: `radial-tangential` with zero coefficients for a\n"
        "  pinhole camera, `equidistant` (r = f * theta, zero coefficients) for a fisheye.\n";
    for (size_t k = 0; k < ctx_.cameras.size(); ++k) {
      s += fmt::format("  - cam{}: `{}` ({})\n", k, ctx_.cameras[k].info.name, ctx_.cameras[k].info.model);
    }
    s += imu_samples_ > 0
             ? "- `mav0/imu0/data.csv`: gyro (rad/s) and accelerometer (specific force, m/s^2) per sample,\n"
               "  body axes; `sensor.yaml` holds the rate and the noise model (continuous-time\n"
               "  densities and random walks, Kalibr's convention).\n"
             : "- No `mav0/imu0`: the stream carries no IMU samples.\n";
    s += "- `mav0/state_groundtruth_estimate0/data.csv`: per frame, the body's position, orientation\n"
         "  (quaternion w x y z, world-from-body) and velocity (world axes), exact; the bias columns are\n"
         "  0 (the stream does not carry the simulated biases).\n"
         "- `mav0/body.yaml`: the body frame is the vehicle's (x forward, y left, z up).\n"
         "- Depth images are not part of EuRoC: export `tum` or `folder` for depth.\n\n";
    return s;
  }

 private:
  TickCheck ticks_{"nanosecond", 1e9};
  std::vector<TextFile> cams_;
  TextFile gt_, imu_;
  std::int64_t imu_samples_ = 0, last_imu_ns_ = 0;
  double first_imu_s_ = 0, last_imu_s_ = 0;
};

// ---- KITTI odometry -------------------------------------------------------------------------

class KittiWriter : public FormatWriter {
 public:
  using FormatWriter::FormatWriter;
  void Begin() override {
    const size_t n = ctx_.cameras.size();
    poses_.resize(n);
    times_.resize(n);
    first_.resize(n);
    count_.assign(n, 0);
    for (size_t k = 0; k < n; ++k) {
      CreateDir(ctx_.root / fmt::format("image_{}", k));
      if (ctx_.cameras[k].info.depth) CreateDir(ctx_.root / fmt::format("depth_{}", k));
      poses_[k].Open(ctx_.root / (k == 0 ? std::string("poses.txt") : fmt::format("poses_{}.txt", k)));
      times_[k].Open(ctx_.root / (k == 0 ? std::string("times.txt") : fmt::format("times_{}.txt", k)));
    }
  }

  void Frame(const sim::SensorFrame& f, std::vector<std::string>* files) override {
    for (size_t k = 0; k < ctx_.cameras.size(); ++k) {
      if (!ctx_.Delivered(f, k)) continue;
      const sim::CameraSample& c = f.cameras[ctx_.cameras[k].index];
      const std::string name = fmt::format("{:06d}.png", count_[k]);
      const std::string rel = fmt::format("image_{}/{}", k, name);
      ctx_.Png(rel, c.bgr);
      if (ctx_.HasDepth(f, k)) ctx_.Png(fmt::format("depth_{}/{}", k, name), DepthImage(c.depth_m));
      (*files)[k] = rel;
      // Pose of this image's optical frame in the first image's optical frame (KITTI's axes).
      const Pose3 T = dataset::OpticalPose(c.pose);
      Pose3 rel_pose;  // identity, exactly, for the first image
      if (count_[k] == 0) {
        first_[k] = T;
      } else {
        rel_pose = geometry::Compose(geometry::Inverse(first_[k]), T);
      }
      std::vector<std::string> v;
      for (int r = 0; r < 3; ++r) {
        for (int col = 0; col < 3; ++col) v.push_back(fmt::format("{:.9e}", rel_pose.R(r, col) + 0.0));
        v.push_back(fmt::format("{:.9e}", rel_pose.t[r] + 0.0));
      }
      poses_[k].Write(Join(v, " ") + "\n");
      times_[k].Write(fmt::format("{:.6e}\n", f.time_s - ctx_.first_time_s + 0.0));
      ++count_[k];
    }
  }

  void End() override {
    for (auto& p : poses_) p.Close();
    for (auto& t : times_) t.Close();
    // P_k = K_k [R | t], with [R | t] taking points from camera 0's optical frame into camera k's.
    std::string calib;
    std::vector<std::string> folders;
    for (size_t k = 0; k < ctx_.cameras.size(); ++k) {
      const sim::CameraInfo& c = ctx_.cameras[k].info;
      const Pose3 k_from_0 =
          CleanMount(geometry::Compose(geometry::Inverse(ctx_.body_from_optical[k]), ctx_.body_from_optical[0]));
      const double K[3][3] = {{c.fx_px, 0, c.cx_px}, {0, c.fy_px, c.cy_px}, {0, 0, 1}};
      std::vector<std::string> v;
      for (int r = 0; r < 3; ++r) {
        for (int col = 0; col < 4; ++col) {
          double sum = 0;
          for (int i = 0; i < 3; ++i) sum += K[r][i] * (col < 3 ? (k == 0 ? (i == col ? 1.0 : 0.0) : k_from_0.R(i, col))
                                                                : (k == 0 ? 0.0 : k_from_0.t[i]));
          v.push_back(fmt::format("{:.12e}", sum + 0.0));
        }
      }
      calib += fmt::format("P{}: {}\n", k, Join(v, " "));
      folders.push_back(fmt::format("image_{}", k));
    }
    WriteTextFile(ctx_.root / "calib.txt", calib);
    WriteTextFile(ctx_.root / "camera.yaml", CameraYaml(ctx_, folders));
  }

  std::string Readme() const override {
    std::string s =
        "## KITTI odometry files\n\n"
        "- `image_<k>/NNNNNN.png`: colour images (8-bit, 3 channels), numbered consecutively over "
        "the\n"
        "  images written (dropped frames leave no gap in the numbering; timeline.csv maps frames\n"
        "  to files).\n"
        "- `poses.txt` (camera 0) and `poses_<k>.txt` (camera k > 0): per image, the 3x4 matrix\n"
        "  `r11 r12 r13 tx r21 r22 r23 ty r31 r32 r33 tz` (row-major) of the camera pose in the\n"
        "  frame of that camera's first image, KITTI's camera axes (x right, y down, z forward).\n"
        "  The first line is the identity.\n"
        "- `times.txt` / `times_<k>.txt`: per image, seconds since the stream's first frame (" +
        ExactNumberUnsignedZero(ctx_.first_time_s) +
        " s of simulated time).\n"
        "- `calib.txt`: `P<k>: ` the 3x4 projection K_k [R | t] taking points in camera 0's "
        "optical\n"
        "  frame into image k (P0 = K_0 [I | 0]). No `Tr` (there is no Velodyne).\n"
        "- `camera.yaml`: camera models and mounts.\n";
    bool depth = false, fisheye = false;
    for (const auto& c : ctx_.cameras) depth |= c.info.depth, fisheye |= IsFisheye(c.info);
    if (depth) {
      s += "- `depth_<k>/NNNNNN.png`: depth beside image_<k> (not a KITTI file): 16-bit, 5000 = 1 m,\n"
           "  0 = no return.\n";
    }
    if (fisheye) {
      s += "- A fisheye camera (equidistant, r = f * theta) is among them: its P matrix holds f and\n"
           "  the centre only; read the model from camera.yaml.\n";
    }
    for (size_t k = 0; k < ctx_.cameras.size(); ++k) {
      s += fmt::format("  - image_{}: `{}` ({})\n", k, ctx_.cameras[k].info.name, ctx_.cameras[k].info.model);
    }
    return s + "\n";
  }

 private:
  std::vector<TextFile> poses_, times_;
  std::vector<Pose3> first_;
  std::vector<std::int64_t> count_;
};

// ---- plain folders --------------------------------------------------------------------------

class FolderWriter : public FormatWriter {
 public:
  FolderWriter(Context& ctx, std::vector<std::string> names) : FormatWriter(ctx), names_(std::move(names)) {}
  void Begin() override {
    csv_.resize(ctx_.cameras.size());
    for (size_t k = 0; k < ctx_.cameras.size(); ++k) {
      CreateDir(ctx_.root / names_[k]);
      if (ctx_.cameras[k].info.depth) CreateDir(ctx_.root / (names_[k] + "_depth"));
      csv_[k].Open(ctx_.root / (names_[k] + ".csv"));
      csv_[k].Write("frame,timestamp_s,fault,image,depth_image,x_m,y_m,z_m,qw,qx,qy,qz\n");
    }
    vehicle_.Open(ctx_.root / "vehicle.csv");
    vehicle_.Write("frame,timestamp_s,lap,route_distance_m,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad,qw,qx,"
                   "qy,qz,vx_m_per_s,vy_m_per_s,vz_m_per_s,wx_rad_per_s,wy_rad_per_s,wz_rad_per_s\n");
  }

  void Frame(const sim::SensorFrame& f, std::vector<std::string>* files) override {
    ticks_.Next(f);
    const std::string t = Stamp6(f.time_s);
    for (size_t k = 0; k < ctx_.cameras.size(); ++k) {
      const sim::CameraSample& c = f.cameras[ctx_.cameras[k].index];
      std::string image, depth;
      if (ctx_.Delivered(f, k)) {
        image = names_[k] + "/" + t + ".png";
        ctx_.Png(image, c.bgr);
        if (ctx_.HasDepth(f, k)) {
          depth = names_[k] + "_depth/" + t + ".png";
          ctx_.Png(depth, DepthImage(c.depth_m));
        }
        (*files)[k] = image;
      }
      const sim::TruthState& p = c.pose;
      csv_[k].Write(fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}\n", f.index,
                                ExactNumberUnsignedZero(f.time_s), sim::FrameFaultName(c.fault),
                                image, depth, ExactNumberUnsignedZero(p.x_m),
                                ExactNumberUnsignedZero(p.y_m), ExactNumberUnsignedZero(p.z_m),
                                ExactNumberUnsignedZero(p.qw), ExactNumberUnsignedZero(p.qx),
                                ExactNumberUnsignedZero(p.qy), ExactNumberUnsignedZero(p.qz)));
    }
    const sim::TruthState& v = f.vehicle;
    const geometry::EulerZyx e = v.Euler();  // one derivation for the three angles
    vehicle_.Write(fmt::format(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", f.index,
        ExactNumberUnsignedZero(f.time_s), f.lap, ExactNumberUnsignedZero(f.route_distance_m),
        ExactNumberUnsignedZero(v.x_m), ExactNumberUnsignedZero(v.y_m),
        ExactNumberUnsignedZero(v.z_m), ExactNumberUnsignedZero(e.roll_rad),
        ExactNumberUnsignedZero(e.pitch_rad), ExactNumberUnsignedZero(e.yaw_rad),
        ExactNumberUnsignedZero(v.qw), ExactNumberUnsignedZero(v.qx), ExactNumberUnsignedZero(v.qy),
        ExactNumberUnsignedZero(v.qz), ExactNumberUnsignedZero(v.vx_m_per_s),
        ExactNumberUnsignedZero(v.vy_m_per_s), ExactNumberUnsignedZero(v.vz_m_per_s),
        ExactNumberUnsignedZero(v.wx_rad_per_s), ExactNumberUnsignedZero(v.wy_rad_per_s),
        ExactNumberUnsignedZero(v.wz_rad_per_s)));
  }

  void End() override {
    for (auto& c : csv_) c.Close();
    vehicle_.Close();
    WriteTextFile(ctx_.root / "camera.yaml", CameraYaml(ctx_, names_));
  }

  std::string Readme() const override {
    std::string s =
        "## Folder files\n\n"
        "- `<camera>/<timestamp>.png`: colour images (8-bit, 3 channels), named by their time in\n"
        "  seconds (`ratsim replay <camera>` reads the times from the names).\n"
        "- `<camera>_depth/<timestamp>.png` (depth cameras): 16-bit, 5000 = 1 m, 0 = no return;\n"
        "  pinhole depth is along the optical axis, fisheye depth the range along the pixel ray.\n"
        "- `<camera>.csv`: per frame `frame,timestamp_s,fault,image,depth_image` and the camera's\n"
        "  exact pose (position, quaternion world-from-camera in ratsim axes: x forward, y left,\n"
        "  z up); the image columns are empty for a dropped frame.\n"
        "- `vehicle.csv`: per frame the vehicle's exact state (position, Z-Y-X Euler angles,\n"
        "  quaternion world-from-body, linear velocity in world axes, angular velocity in body axes).\n"
        "- `camera.yaml`: camera models and mounts.\n";
    for (size_t k = 0; k < ctx_.cameras.size(); ++k) {
      s += fmt::format("  - `{}`: `{}` ({})\n", names_[k], ctx_.cameras[k].info.name, ctx_.cameras[k].info.model);
    }
    return s + "\n";
  }

 private:
  std::vector<std::string> names_;
  TickCheck ticks_{"microsecond", 1e6};
  std::vector<TextFile> csv_;
  TextFile vehicle_;
};

// ---- ROS 1 bag --------------------------------------------------------------------------------

// A ROS graph name from a sensor name: letters, digits and '_' kept, the rest '_'.
std::string RosName(const std::string& name) {
  std::string out = name;
  for (char& c : out) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') c = '_';
  }
  if (out.empty() || std::isdigit(static_cast<unsigned char>(out[0]))) out = "_" + out;
  return out;
}

class RosbagWriter : public FormatWriter {
 public:
  using FormatWriter::FormatWriter;
  void Begin() override {
    std::set<std::string> seen;
    for (const auto& c : ctx_.cameras) {
      names_.push_back(RosName(c.info.name));
      if (!seen.insert(names_.back()).second) {
        throw InputError("stream info: camera '" + c.info.name + "' has the ROS name of another camera");
      }
    }
    images_.assign(ctx_.cameras.size(), 0);
    bag_ = std::make_unique<BagWriter>(ctx_.root / "data.bag");
  }

  void Frame(const sim::SensorFrame& f, std::vector<std::string>* files) override {
    ticks_.Next(f);
    if (ctx_.frames == 0) StaticTransforms(f.time_s);
    for (size_t k = 0; k < ctx_.cameras.size(); ++k) CameraFrame(f, k, files);
    for (const sim::RangeSample& r : f.ranges) {
      if (!r.silent) bag_->Scan("/" + RosName(r.name), f.time_s, RosName(r.name), r);
    }
    for (const sim::ImuSample& s : f.imu) bag_->Imu("/imu", "base_link", s);
    if (f.odometry) OdometryFrame(f);
    bag_->Truth("/ground_truth", f.time_s, "world", "base_link", f.vehicle);
    bag_->Transforms("/tf", f.time_s, {{"world", "base_link", dataset::FromTruth(f.vehicle)}}, false);
    last_time_s_ = f.time_s;
  }

  void End() override { bag_->Close(); }

  std::string ReplayInput() const override {
    return "DATASET/data.bag --image-topic /" + names_[0] + "/image_raw";
  }

  std::string Readme() const override {
    std::string s =
        "## ROS bag files\n\n"
        "- `data.bag`: a ROS 1 bag (format 2.0, LZ4 chunks), stamps in simulated seconds (rounded to\n"
        "  the nanosecond; timeline.csv has them exact):\n\n"
        "| topic | type | content |\n|---|---|---|\n";
    for (size_t k = 0; k < ctx_.cameras.size(); ++k) {
      const sim::CameraInfo& c = ctx_.cameras[k].info;
      const std::string t = "/" + names_[k];
      s += fmt::format("| `{}/image_raw` | sensor_msgs/Image | camera `{}`, bgr8, frame `{}_optical` |\n", t, c.name,
                       names_[k]);
      s += fmt::format("| `{}/camera_info` | sensor_msgs/CameraInfo | {} |\n", t,
                       IsFisheye(c) ? "equidistant, D = 0 (r = f * theta)" : "plumb_bob, D = 0");
      if (c.depth) {
        s += fmt::format("| `{}/depth/image_raw` | sensor_msgs/Image | 32FC1 metres, NaN = no return ({}) |\n", t,
                         IsFisheye(c) ? "range along the ray" : "along the optical axis");
      }
    }
    for (const auto& r : ctx_.info->ranges) {
      s += fmt::format("| `/{}` | sensor_msgs/LaserScan | `{}`: +inf = no return; beams on an even grid, NaN where "
                       "the sensor has none |\n", RosName(r.name), r.name);
    }
    s += "| `/imu` | sensor_msgs/Imu | measured gyro and specific force, frame `base_link`, no orientation |\n"
         "| `/odom` | nav_msgs/Odometry | the wheel odometry integrated, `odom` to `base_link` |\n"
         "| `/ground_truth` | nav_msgs/Odometry | the body's exact pose, `world` to `base_link`, twist in body axes |\n"
         "| `/tf` | tf2_msgs/TFMessage | `world` to `base_link`, the truth, per frame |\n"
         "| `/tf_static` | tf2_msgs/TFMessage | latched: `base_link` to each sensor (the mounts below) |\n\n"
         "- `/odom` integrates odometry.csv's motion: translate along the heading, then turn. The exact\n"
         "  per-frame motion `ratsim replay --odometry` reads is odometry.csv.\n"
         "- timeline.csv's `<camera>_image` names each image `<topic>#<k>`, the k-th message on the topic.\n\n";
    return s;
  }

 private:
  void StaticTransforms(double time_s) {
    std::vector<BagTransform> mounts;
    for (size_t k = 0; k < ctx_.cameras.size(); ++k) {
      mounts.push_back({"base_link", names_[k] + "_optical", ctx_.body_from_optical[k]});
    }
    for (size_t i = 0; i < ctx_.info->ranges.size(); ++i) {
      mounts.push_back({"base_link", RosName(ctx_.info->ranges[i].name), ctx_.body_from_range[i]});
    }
    bag_->Transforms("/tf_static", time_s, mounts, true);
  }

  void CameraFrame(const sim::SensorFrame& f, size_t k, std::vector<std::string>* files) {
    if (!ctx_.Delivered(f, k)) return;
    const sim::CameraSample& c = f.cameras[ctx_.cameras[k].index];
    const std::string topic = "/" + names_[k], frame = names_[k] + "_optical";
    bag_->Image(topic + "/image_raw", f.time_s, frame, c.bgr);
    bag_->CameraInfo(topic + "/camera_info", f.time_s, frame, ctx_.cameras[k].info);
    if (ctx_.HasDepth(f, k)) bag_->Depth(topic + "/depth/image_raw", f.time_s, frame, c.depth_m);
    (*files)[k] = fmt::format("{}/image_raw#{}", topic, images_[k]++);
  }

  // Dead reckoning of the reported motion: along the heading, then the turn.
  void OdometryFrame(const sim::SensorFrame& f) {
    const double d = f.odometry->translation_m, a = f.odometry->rotation_rad;
    x_m_ += d * std::cos(yaw_rad_);
    y_m_ += d * std::sin(yaw_rad_);
    yaw_rad_ += a;
    const double dt = ctx_.frames > 0 ? f.time_s - last_time_s_ : 0;
    bag_->Odometry("/odom", f.time_s, "odom", "base_link", x_m_, y_m_, yaw_rad_, dt > 0 ? d / dt : 0,
                   dt > 0 ? a / dt : 0);
  }

  std::unique_ptr<BagWriter> bag_;
  std::vector<std::string> names_;
  std::vector<std::int64_t> images_;
  TickCheck ticks_{"nanosecond", 1e9};
  double x_m_ = 0, y_m_ = 0, yaw_rad_ = 0, last_time_s_ = 0;
};

// ---- MCAP (Foxglove) -----------------------------------------------------------------------

// data.mcap: every sensor as a Foxglove topic (mcap_streams.h); images PNG as in the other formats.
class McapFormatWriter : public FormatWriter {
 public:
  using FormatWriter::FormatWriter;
  std::string ReplayInput() const override { return ""; }  // replay reads no MCAP
  void Begin() override {
    writer_.emplace(ctx_.root / "data.mcap");
    topics_.emplace(*writer_);
    mcap::SensorStreamOptions o;
    o.png_compression = ctx_.options->png_compression;
    for (const Camera& c : ctx_.cameras) o.cameras.push_back(c.info.name);
    streams_.emplace(*topics_, o);
  }

  void Frame(const sim::SensorFrame& f, std::vector<std::string>* files) override {
    streams_->Frame(f, *ctx_.info);
    for (size_t k = 0; k < ctx_.cameras.size(); ++k) {
      if (ctx_.Delivered(f, k)) (*files)[k] = "data.mcap";
    }
  }

  void End() override {
    writer_->Close();
    messages_ = writer_->messages();
    bytes_ = writer_->bytes_written();
  }

  std::string Readme() const override {
    std::string s = fmt::format(
        "## MCAP file\n\n"
        "- `data.mcap`: {} messages, {} bytes; zstd chunks, indexed (a reader seeks from the footer).\n"
        "  JSON messages under Foxglove's well-known schemas: open it in Foxglove with no set-up.\n"
        "  Times are simulated nanoseconds (log time = publish time = the frame's time). Frames:\n"
        "  `world`, `base_link` (the vehicle body), `<camera>_optical` (x right, y down, z forward),\n"
        "  `laser`, `sonar`.\n\n"
        "| topic | schema | what |\n|---|---|---|\n",
        messages_, bytes_);
    for (const Camera& c : ctx_.cameras) {
      s += fmt::format("| /{}/image | foxglove.CompressedImage | PNG, when the frame arrived |\n", c.info.name);
      if (c.info.depth) s += fmt::format("| /{}/depth | foxglove.RawImage | 16UC1 millimetres, 0 = no return |\n", c.info.name);
    }
    for (const auto& r : ctx_.info->ranges) {
      s += fmt::format("| /{} | foxglove.LaserScan | ranges m, intensity 1 = return, 0 = none |\n", r.name);
    }
    s += "| /imu | ratsim.Imu | per IMU sample, measured and exact |\n"
         "| /odometry | ratsim.Odometry | per frame, reported and exact |\n"
         "| /tf | foxglove.FrameTransforms | world->base_link (truth), base_link->sensor mounts |\n"
         "| /truth/pose | foxglove.PoseInFrame | the vehicle in world |\n"
         "| /events | foxglove.Log | lights, scheduled events, camera faults, silent sensors |\n\n"
         "`timeline.csv` names `data.mcap` as the file of every image it holds.\n\n";
    return s;
  }

 private:
  std::optional<McapWriter> writer_;
  std::optional<mcap::McapTopics> topics_;
  std::optional<mcap::McapSensorStreams> streams_;
  std::uint64_t messages_ = 0, bytes_ = 0;
};

// ---- the files every format shares ----------------------------------------------------------

class CommonFiles {
 public:
  CommonFiles(Context& ctx, std::vector<std::string> range_files)
      : ctx_(ctx), range_files_(std::move(range_files)) {}

  void Begin() {
    std::string header = "frame,timestamp_s,lap,route_distance_m,lights_on,light_gain";
    for (const auto& c : ctx_.cameras) header += "," + CsvField(c.info.name + "_fault") + "," + CsvField(c.info.name + "_image");
    header += ",silent_sensors,events,odometry_translation_m,odometry_rotation_rad,true_translation_m,"
              "true_rotation_rad,vehicle_x_m,vehicle_y_m,vehicle_yaw_rad\n";
    timeline_.Open(ctx_.root / "timeline.csv");
    timeline_.Write(header);
    odometry_.Open(ctx_.root / "odometry.csv");
    odometry_.Write("timestamp_s,translation_m,rotation_rad\n");
    ranges_.resize(range_files_.size());
    for (size_t i = 0; i < range_files_.size(); ++i) {
      ranges_[i].Open(ctx_.root / range_files_[i]);
      ranges_[i].Write("frame,timestamp_s,beam,angle_rad,range_m,no_return\n");
    }
  }

  void Frame(const sim::SensorFrame& f, const std::vector<std::string>& files) {
    // Timeline: one row per frame, whatever arrived.
    std::string row = fmt::format("{},{},{},{},{:d},{}", f.index, ExactNumberUnsignedZero(f.time_s),
                                  f.lap, ExactNumberUnsignedZero(f.route_distance_m), f.lights_on,
                                  ExactNumberUnsignedZero(f.light_gain));
    for (size_t k = 0; k < ctx_.cameras.size(); ++k) {
      row += fmt::format(",{},{}", sim::FrameFaultName(f.cameras[ctx_.cameras[k].index].fault), files[k]);
    }
    std::vector<std::string> silent;
    for (const auto& r : f.ranges) if (r.silent) silent.push_back(r.name);
    const auto odo = [](const std::optional<sim::OdometrySample>& o) {
      return o ? fmt::format("{},{}", ExactNumberUnsignedZero(o->translation_m),
                             ExactNumberUnsignedZero(o->rotation_rad))
               : std::string(",");
    };
    // The body's exact planar pose, what `ratsim run` scores: replay of any format scores it too,
    // where the format's own truth is the camera's or rounded.
    row +=
        fmt::format(",{},{},{},{},{},{},{}\n", CsvField(Join(silent, ";")),
                    CsvField(Join(f.active_events, ";")), odo(f.odometry), odo(f.true_odometry),
                    ExactNumberUnsignedZero(f.vehicle.x_m), ExactNumberUnsignedZero(f.vehicle.y_m),
                    ExactNumberUnsignedZero(f.vehicle.yaw_rad()));
    timeline_.Write(row);

    // Odometry aligned with the primary camera's images: the motion of frames without an image is
    // carried into the next image's row, as a robot's log would hold it.
    if (f.odometry) {
      any_odometry_ = true;
      pending_translation_m_ += f.odometry->translation_m;
      pending_rotation_rad_ += f.odometry->rotation_rad;
    }
    if (ctx_.cameras.empty() || !files[0].empty()) {
      odometry_.Write(fmt::format("{},{},{}\n", ExactNumberUnsignedZero(f.time_s),
                                  ExactNumberUnsignedZero(pending_translation_m_),
                                  ExactNumberUnsignedZero(pending_rotation_rad_)));
      pending_translation_m_ = pending_rotation_rad_ = 0;
    }

    for (size_t i = 0; i < f.ranges.size(); ++i) {
      const sim::RangeSample& r = f.ranges[i];
      if (r.silent) {
        ++silent_scans_;
        continue;
      }
      ++scans_;
      std::string rows;
      for (size_t b = 0; b < r.ranges_m.size(); ++b) {
        rows += fmt::format("{},{},{},{},{},{:d}\n", f.index, ExactNumberUnsignedZero(f.time_s), b,
                            ExactNumberUnsignedZero(r.angles_rad[b]),
                            ExactNumberUnsignedZero(r.ranges_m[b]), r.no_return[b] != 0);
      }
      ranges_[i].Write(rows);
    }

    for (const sim::ImuSample& s : f.imu) {
      if (!imu_.is_open()) {
        imu_.Open(ctx_.root / "imu.csv");
        imu_.Write("timestamp_s,gyro_x_rad_per_s,gyro_y_rad_per_s,gyro_z_rad_per_s,accel_x_m_per_s2,"
                   "accel_y_m_per_s2,accel_z_m_per_s2,true_gyro_x_rad_per_s,true_gyro_y_rad_per_s,"
                   "true_gyro_z_rad_per_s,true_accel_x_m_per_s2,true_accel_y_m_per_s2,true_accel_z_m_per_s2\n");
      }
      ++imu_samples_;
      std::string line = ExactNumberUnsignedZero(s.time_s);
      for (const auto* a : {&s.gyro_rad_per_s, &s.accel_m_per_s2, &s.true_gyro_rad_per_s, &s.true_accel_m_per_s2}) {
        for (double v : *a) line += "," + ExactNumberUnsignedZero(v);
      }
      imu_.Write(line + "\n");
    }
    if (!f.lights_on) ++lights_off_frames_;
    if (!f.active_events.empty()) ++event_frames_;
  }

  void End() {
    timeline_.Close();
    odometry_.Close();
    for (auto& r : ranges_) r.Close();
    imu_.Close();
    if (!any_odometry_) {
      std::error_code ec;
      fs::remove(ctx_.root / "odometry.csv", ec);
    }
  }

  std::string Readme() const {
    std::string s =
        "## Files in every format\n\n"
        "- `timeline.csv`: one row per frame, images or not: `frame,timestamp_s,lap,route_distance_m,\n"
        "  lights_on,light_gain`, per camera `<camera>_fault` (none, dropped, noise_bands, tearing,\n"
        "  frozen, colour_shift, snow) and `<camera>_image` (the file written, empty when dropped),\n"
        "  `silent_sensors` and `events` (names in force, `;`-separated), the reported odometry and\n"
        "  the exact odometry of the frame (motion since the previous frame: metres along the\n"
        "  heading, radians counter-clockwise), and the vehicle's exact planar pose\n"
        "  (`vehicle_x_m,vehicle_y_m,vehicle_yaw_rad`, world axes), the truth `ratsim run` scores.\n";
    if (any_odometry_) {
      s += "- `odometry.csv`: `timestamp_s,translation_m,rotation_rad`, the file `ratsim replay\n"
           "  --odometry` reads: " +
           std::string(ctx_.cameras.empty() ? "one row per frame.\n"
                                            : "one row per image of the primary camera `" + ctx_.cameras[0].info.name +
                                                  "`, with\n  the motion since the previous image (that of frames "
                                                  "without an image carried over).\n");
    } else {
      s += "- No `odometry.csv`: the stream carries no odometry.\n";
    }
    for (size_t i = 0; i < range_files_.size(); ++i) {
      s += fmt::format(
          "- `{}`: `frame,timestamp_s,beam,angle_rad,range_m,no_return`, one row per beam\n"
          "  ({} in the sensor frame, counter-clockwise from +x; range = {} m and no_return = 1\n"
          "  where nothing returned); a scan the sensor did not deliver (silent) has no rows.\n",
          range_files_[i], ctx_.info->ranges[i].name,
          ExactNumberUnsignedZero(ctx_.info->ranges[i].max_range_m));
    }
    s += imu_samples_ > 0
             ? "- `imu.csv`: per IMU sample the gyro (rad/s) and accelerometer (specific force, m/s^2,\n"
               "  +9.81 on z at rest) as measured and exact, body axes (x forward, y left, z up).\n"
             : "- No `imu.csv`: the stream carries no IMU samples.\n";
    return s + "\n";
  }

  std::int64_t scans() const { return scans_; }
  std::int64_t silent_scans() const { return silent_scans_; }
  std::int64_t imu_samples() const { return imu_samples_; }
  std::int64_t lights_off_frames() const { return lights_off_frames_; }
  std::int64_t event_frames() const { return event_frames_; }

 private:
  Context& ctx_;
  std::vector<std::string> range_files_;
  TextFile timeline_, odometry_, imu_;
  std::vector<TextFile> ranges_;
  bool any_odometry_ = false;
  double pending_translation_m_ = 0, pending_rotation_rad_ = 0;
  std::int64_t scans_ = 0, silent_scans_ = 0, imu_samples_ = 0, lights_off_frames_ = 0, event_frames_ = 0;
};

// ---- checks on the stream ----------------------------------------------------------------

void CheckPose(const sim::TruthState& s, std::int64_t frame, const std::string& what) {
  const double v[] = {s.x_m, s.y_m, s.z_m, s.qw, s.qx, s.qy, s.qz, s.vx_m_per_s, s.vy_m_per_s, s.vz_m_per_s};
  for (double x : v) {
    if (!std::isfinite(x)) throw InputError(fmt::format("stream: frame {}: {} pose is not finite", frame, what));
  }
  const double n = std::sqrt(s.qw * s.qw + s.qx * s.qx + s.qy * s.qy + s.qz * s.qz);
  if (std::fabs(n - 1) > 1e-6) {
    throw InputError(fmt::format("stream: frame {}: {} quaternion norm {} is not 1", frame, what,
                                 ExactNumberUnsignedZero(n)));
  }
}

// Everything the writers rely on, checked before anything of the frame is written.
void CheckFrame(const sim::SensorFrame& f, const Context& ctx, bool first, double previous_time_s,
                double* last_imu_s) {
  const auto err = [&](const std::string& what) {
    return InputError(fmt::format("stream: frame {}: {}", f.index, what));
  };
  if (!std::isfinite(f.time_s)) throw err("time is not finite");
  if (!first && !(f.time_s > previous_time_s)) {
    throw err(fmt::format("time {} s does not increase (previous frame at {} s)",
                          ExactNumberUnsignedZero(f.time_s),
                          ExactNumberUnsignedZero(previous_time_s)));
  }
  CheckPose(f.vehicle, f.index, "vehicle");
  const sim::StreamInfo& info = *ctx.info;
  if (f.cameras.size() != info.cameras.size()) {
    throw err(fmt::format("{} cameras but the stream info lists {}", f.cameras.size(), info.cameras.size()));
  }
  for (size_t i = 0; i < f.cameras.size(); ++i) {
    if (f.cameras[i].name != info.cameras[i].name) {
      throw err(fmt::format("camera {} is '{}' but the stream info says '{}'", i, f.cameras[i].name, info.cameras[i].name));
    }
  }
  for (size_t k = 0; k < ctx.cameras.size(); ++k) {
    const sim::CameraInfo& ci = ctx.cameras[k].info;
    const sim::CameraSample& c = f.cameras[ctx.cameras[k].index];
    CheckPose(c.pose, f.index, "camera " + ci.name);
    if (!ctx.Delivered(f, k)) continue;
    if (c.bgr.type() != CV_8UC3 || c.bgr.cols != ci.width_px || c.bgr.rows != ci.height_px) {
      throw err(fmt::format("camera {}: image is {}x{} with {} channels, the stream info says {}x{} BGR", ci.name,
                            c.bgr.cols, c.bgr.rows, c.bgr.channels(), ci.width_px, ci.height_px));
    }
    if (ci.depth && !c.depth_m.empty() &&
        (c.depth_m.type() != CV_32FC1 || c.depth_m.size() != c.bgr.size())) {
      throw err(fmt::format("camera {}: depth is not a {}x{} float image", ci.name, ci.width_px, ci.height_px));
    }
  }
  if (f.ranges.size() != info.ranges.size()) {
    throw err(fmt::format("{} range sensors but the stream info lists {}", f.ranges.size(), info.ranges.size()));
  }
  for (size_t i = 0; i < f.ranges.size(); ++i) {
    const sim::RangeSample& r = f.ranges[i];
    if (r.name != info.ranges[i].name) {
      throw err(fmt::format("range sensor {} is '{}' but the stream info says '{}'", i, r.name, info.ranges[i].name));
    }
    CheckPose(r.pose, f.index, r.name);
    if (r.silent) continue;
    if (r.ranges_m.size() != r.angles_rad.size() || r.no_return.size() != r.ranges_m.size()) {
      throw err(fmt::format("{}: {} ranges, {} angles and {} no-return flags differ", r.name, r.ranges_m.size(),
                            r.angles_rad.size(), r.no_return.size()));
    }
    for (size_t b = 0; b < r.ranges_m.size(); ++b) {
      if (!std::isfinite(r.ranges_m[b]) || !std::isfinite(r.angles_rad[b])) {
        throw err(fmt::format("{}: beam {} is not finite", r.name, b));
      }
    }
  }
  for (const sim::ImuSample& s : f.imu) {
    bool finite = std::isfinite(s.time_s);
    for (const auto* a : {&s.gyro_rad_per_s, &s.accel_m_per_s2, &s.true_gyro_rad_per_s, &s.true_accel_m_per_s2}) {
      for (double v : *a) finite = finite && std::isfinite(v);
    }
    if (!finite) throw err("an IMU sample is not finite");
    if (!std::isnan(*last_imu_s) && !(s.time_s > *last_imu_s)) {
      throw err(
          fmt::format("IMU sample at {} s does not increase", ExactNumberUnsignedZero(s.time_s)));
    }
    *last_imu_s = s.time_s;
  }
}

std::string LongName(DatasetFormat f) {
  switch (f) {
    case DatasetFormat::kTumRgbd: return "TUM RGB-D";
    case DatasetFormat::kEuroc: return "EuRoC / ASL";
    case DatasetFormat::kKitti: return "KITTI odometry";
    case DatasetFormat::kFolder: return "plain folders";
    case DatasetFormat::kRosbag: return "ROS 1 bag";
    case DatasetFormat::kMcap: return "MCAP (Foxglove)";
  }
  return "";
}

// Where a sensor sits on the body, for the README.
std::string MountLine(const std::string& what, const Pose3& T) {
  const geometry::Quaternion q = geometry::QuaternionFromRotation(T.R);
  return fmt::format("| {} | {} {} {} | {} {} {} {} |\n", what, ExactNumberUnsignedZero(T.t[0]), ExactNumberUnsignedZero(T.t[1]), ExactNumberUnsignedZero(T.t[2]),
                     ExactNumberUnsignedZero(q.w()), ExactNumberUnsignedZero(q.x()), ExactNumberUnsignedZero(q.y()), ExactNumberUnsignedZero(q.z()));
}

}  // namespace

DatasetFormat ParseDatasetFormat(const std::string& name) {
  if (name == "tum") return DatasetFormat::kTumRgbd;
  if (name == "euroc") return DatasetFormat::kEuroc;
  if (name == "kitti") return DatasetFormat::kKitti;
  if (name == "folder") return DatasetFormat::kFolder;
  if (name == "rosbag") return DatasetFormat::kRosbag;
  if (name == "mcap") return DatasetFormat::kMcap;
  throw InputError("--format " + name + ": unknown; formats are tum, euroc, kitti, folder, rosbag, mcap");
}

const char* DatasetFormatName(DatasetFormat f) {
  switch (f) {
    case DatasetFormat::kTumRgbd: return "tum";
    case DatasetFormat::kEuroc: return "euroc";
    case DatasetFormat::kKitti: return "kitti";
    case DatasetFormat::kFolder: return "folder";
    case DatasetFormat::kRosbag: return "rosbag";
    case DatasetFormat::kMcap: return "mcap";
  }
  return "unknown";
}

// slam_params.json and the README's command that replays the export as `ratsim run` ran it live:
// the same parameters, odometry and camera give its metrics.json byte for byte (ctest
// roundtrip.*). DATASET stands for the export's path: the bytes do not depend on it.
std::string ReplayReadme(const scenarios::SlamSetup& slam, const Context& ctx, const RunFolder& folder,
                         const std::string& input) {
  WriteTextFile(folder / "slam_params.json", ratslam::ToJson(slam.params).dump(2) + "\n");
  const bool wheel = slam.odometry == "wheel";
  std::string s = fmt::format(
      "## Replaying as the live run\n\n"
      "- `slam_params.json`: the scenario's RatSLAM parameters, as `ratsim run` writes them in\n"
      "  params.json. The live run used {}. With DATASET this folder, this\n"
      "  command gives the live run's metrics.json byte for byte (scored by evaluation.json and by\n"
      "  timeline.csv's laps, exact times and vehicle poses, not by this format's own truth):\n\n"
      "      ratsim replay {} --params DATASET/slam_params.json{}\n\n"
      "  {}\n\n",
      wheel ? "wheel odometry (odometry.csv)" : "visual odometry (from the images)", input,
      wheel ? " --odometry DATASET/odometry.csv" : "",
      wheel ? "Without `--odometry` replay runs visual odometry, as `ratsim run` would without wheel odometry."
            : "With `--odometry DATASET/odometry.csv` replay uses the wheel odometry instead, as `ratsim run\n"
              "  --wheel-odometry` does: that command gives the metrics of a live run with `--wheel-odometry`.");
  const std::string primary = ctx.cameras.empty() ? std::string() : ctx.cameras[0].info.name;
  if (slam.camera != primary) {
    s += fmt::format("  The live run's SLAM camera is `{}`, not this export's primary `{}`: export with\n"
                     "  `--camera {}` first to replay it.\n\n", slam.camera, primary, slam.camera);
  }
  if (slam.params.fusion.enabled) {
    s += "  The live run fused depth, laser and sonar templates; replay runs on the camera alone, so\n"
         "  its metrics differ from the live run's.\n\n";
  }
  return s;
}

namespace {

// The export's steps, in the order ExportDataset takes them.

void CheckOptions(const ExportOptions& o) {
  if (o.png_compression < 0 || o.png_compression > 9) throw InputError("png compression: must be 0..9");
  if (o.out.empty()) throw InputError("--out: no output folder given");
}

// 1. The cameras to export: those asked for (TUM: the first depth camera, else the first camera;
// the other formats: all), each known to the stream, given once and with usable intrinsics.
void SelectCameras(const sim::StreamInfo& info, const ExportOptions& o, Context* ctx) {
  const auto known = [&] {
    std::vector<std::string> names;
    for (const auto& c : info.cameras) names.push_back(c.name);
    return names.empty() ? std::string("none") : Join(names, ", ");
  };
  std::vector<std::string> wanted = o.cameras;
  if (wanted.empty() && o.format == DatasetFormat::kTumRgbd && !info.cameras.empty()) {
    auto it = std::find_if(info.cameras.begin(), info.cameras.end(), [](const auto& c) { return c.depth; });
    wanted.push_back((it != info.cameras.end() ? *it : info.cameras.front()).name);
  } else if (wanted.empty()) {
    for (const auto& c : info.cameras) wanted.push_back(c.name);
  }
  std::set<std::string> seen;
  for (const auto& name : wanted) {
    size_t i = 0;
    while (i < info.cameras.size() && info.cameras[i].name != name) ++i;
    if (i == info.cameras.size()) throw InputError("--camera " + name + ": the stream's cameras are " + known());
    if (!seen.insert(name).second) throw InputError("--camera " + name + ": given twice");
    const sim::CameraInfo& c = info.cameras[i];
    if (c.width_px <= 0 || c.height_px <= 0 || !(c.fx_px > 0) || !(c.fy_px > 0)) {
      throw InputError(fmt::format(
          "stream info: camera {}: intrinsics missing ({}x{}, fx {}, fy {})", name, c.width_px,
          c.height_px, ExactNumberUnsignedZero(c.fx_px), ExactNumberUnsignedZero(c.fy_px)));
    }
    if (c.model != "pinhole" && c.model != "equidistant") {
      throw InputError("stream info: camera " + name + ": model '" + c.model + "' is neither pinhole nor equidistant");
    }
    ctx->cameras.push_back({i, c});
  }
  if (o.format == DatasetFormat::kTumRgbd && ctx->cameras.size() != 1) {
    throw InputError(fmt::format("--format tum holds one camera, {} given", ctx->cameras.size()));
  }
  if (o.format != DatasetFormat::kFolder && o.format != DatasetFormat::kMcap &&
      ctx->cameras.empty()) {
    throw InputError(fmt::format("--format {}: the stream has no camera", DatasetFormatName(o.format)));
  }
}

// The files in the export's root named after sensors.
struct RootNames {
  std::vector<std::string> range_files;     // one CSV per range sensor
  std::vector<std::string> camera_folders;  // folder format: one folder per camera
};

// 2. Root file names: the shared files, range sensors and (folder format) camera folders must
// not collide (compared without case: exports are copied to case-insensitive file systems).
RootNames ClaimRootNames(const sim::StreamInfo& info, const ExportOptions& o, const Context& ctx) {
  std::set<std::string> used = {"timeline", "odometry", "imu", "vehicle", "camera.yaml", "readme.md", "evaluation"};
  const auto claim = [&](const std::string& name, const std::string& what) {
    std::string lower = name;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
    if (!used.insert(lower).second) {
      throw InputError(fmt::format("stream info: {} '{}' would collide with another file of the export", what, name));
    }
  };
  RootNames names;
  for (const auto& r : info.ranges) {
    claim(SafeName(r.name), "range sensor");
    names.range_files.push_back(SafeName(r.name) + ".csv");
  }
  if (o.format == DatasetFormat::kFolder) {
    for (const auto& c : ctx.cameras) {
      names.camera_folders.push_back(SafeName(c.info.name));
      claim(names.camera_folders.back(), "camera");
      claim(names.camera_folders.back() + "_depth", "camera");
    }
  }
  return names;
}

std::unique_ptr<FormatWriter> MakeFormatWriter(DatasetFormat format, Context& ctx,
                                               const RootNames& names) {
  switch (format) {
    case DatasetFormat::kTumRgbd:
      return std::make_unique<TumWriter>(ctx);
    case DatasetFormat::kEuroc:
      return std::make_unique<EurocWriter>(ctx);
    case DatasetFormat::kKitti:
      return std::make_unique<KittiWriter>(ctx);
    case DatasetFormat::kFolder:
      return std::make_unique<FolderWriter>(ctx, names.camera_folders);
    case DatasetFormat::kRosbag:
      return std::make_unique<RosbagWriter>(ctx);
    case DatasetFormat::kMcap:
      return std::make_unique<McapFormatWriter>(ctx);
  }
  return nullptr;
}

// Sensors are rigidly mounted: their place on the body is read once, from the first frame.
void ReadMounts(const sim::SensorFrame& f, Context* ctx) {
  const Pose3 world_from_body = dataset::FromTruth(f.vehicle);
  const Pose3 body_from_world = geometry::Inverse(world_from_body);
  for (const auto& c : ctx->cameras) {
    ctx->body_from_optical.push_back(CleanMount(
        geometry::Compose(body_from_world, dataset::OpticalPose(f.cameras[c.index].pose))));
  }
  for (const auto& r : f.ranges) {
    ctx->body_from_range.push_back(
        CleanMount(geometry::Compose(body_from_world, dataset::FromTruth(r.pose))));
  }
}

// 3. Streams the frames through the format's writer and the common files, counting each camera's
// images and dropped frames, until the source ends, max_frames or a stop request.
void StreamFrames(sim::FrameSource& source, const ExportOptions& o, FormatWriter& writer,
                  CommonFiles& common, Context* ctx, ExportResult* result) {
  writer.Begin();
  common.Begin();
  double last_imu_s = std::nan("");
  std::vector<std::string> files(ctx->cameras.size());
  while (o.max_frames < 0 || ctx->frames < o.max_frames) {
    if (o.stop && o.stop->load()) {
      result->interrupted = true;
      break;
    }
    std::optional<sim::SensorFrame> f = source.Next();
    if (!f) break;
    CheckFrame(*f, *ctx, ctx->frames == 0, ctx->last_time_s, &last_imu_s);
    if (ctx->frames == 0) {
      ctx->first_time_s = f->time_s;
      ReadMounts(*f, ctx);
    }
    ctx->last_time_s = f->time_s;
    std::fill(files.begin(), files.end(), std::string());
    writer.Frame(*f, &files);
    common.Frame(*f, files);
    for (size_t k = 0; k < ctx->cameras.size(); ++k) {
      if (files[k].empty()) {
        ++ctx->cameras[k].dropped;
      } else {
        ++ctx->cameras[k].images;
      }
    }
    ++ctx->frames;
    if (o.on_frame) o.on_frame(ctx->frames);
  }
  if (ctx->frames == 0) throw InputError("stream: no frames");
  writer.End();
  common.End();
}

// The README's opening: the stream, its provenance, the command that makes it again, what was
// written.
std::string ReadmeSummary(const sim::StreamInfo& info, const ExportOptions& o, const Context& ctx,
                          const CommonFiles& common, bool interrupted) {
  std::string readme = fmt::format("# ratsim dataset export: {}\n\n", LongName(o.format));
  readme += fmt::format(
      "Stream: world `{}`, vehicle `{}`, seed {}, {} Hz frames{}.\n\n", info.world, info.vehicle,
      info.seed, ExactNumberUnsignedZero(info.frame_rate_hz),
      info.imu_rate_hz > 0 ? fmt::format(", {} Hz IMU", ExactNumberUnsignedZero(info.imu_rate_hz))
                           : "");
  readme += "Provenance:\n\n";
  std::string prov = info.provenance.empty() ? "(not given)" : info.provenance;
  for (size_t start = 0; start <= prov.size();) {
    const size_t end = std::min(prov.find('\n', start), prov.size());
    readme += "    " + prov.substr(start, end - start) + "\n";
    start = end + 1;
  }
  readme += "\nRegenerate with:\n\n    " + (o.command_line.empty() ? std::string("(not given)") : o.command_line) + "\n\n";
  readme += fmt::format("Frames: {}, simulated time {} s to {} s{}.\n", ctx.frames,
                        ExactNumberUnsignedZero(ctx.first_time_s),
                        ExactNumberUnsignedZero(ctx.last_time_s),
                        interrupted ? " (interrupted before the end of the stream)" : "");
  readme += fmt::format("Frames with the lights off: {}; with scheduled events in force: {}. Range scans: {} "
                        "written, {} silent. IMU samples: {}.\n\n",
                        common.lights_off_frames(), common.event_frames(), common.scans(), common.silent_scans(),
                        common.imu_samples());
  return readme;
}

// The README's table of the exported cameras: model, size, intrinsics, images written.
std::string ReadmeCameraTable(const Context& ctx) {
  std::string s =
      "| camera | model | size px | fx fy cx cy px | fov deg | depth | images | dropped |\n"
      "|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : ctx.cameras) {
    s += fmt::format("| {} | {} | {}x{} | {} {} {} {} | {} | {} | {} | {} |\n", c.info.name,
                     c.info.model, c.info.width_px, c.info.height_px,
                     ExactNumberUnsignedZero(c.info.fx_px), ExactNumberUnsignedZero(c.info.fy_px),
                     ExactNumberUnsignedZero(c.info.cx_px), ExactNumberUnsignedZero(c.info.cy_px),
                     ExactNumberUnsignedZero(c.info.fov_deg), c.info.depth ? "yes" : "no", c.images,
                     c.dropped);
  }
  return s;
}

constexpr const char* kReadmeConventions =
    "\n## Conventions\n\n"
    "- Units: metres, seconds, radians; timestamps are simulated seconds (EuRoC: nanoseconds).\n"
    "- World axes: x east, y north, z up. Body (vehicle) axes: x forward, y left, z up.\n"
    "- Camera poses in ratsim's own files (timeline, folder CSVs) use ratsim's camera axes\n"
    "  (x = viewing direction, y left, z up); the dataset files use the optical axes (x right,\n"
    "  y down, z forward) as each format expects. Quaternions are unit, world-from-frame.\n"
    "- Intrinsics follow OpenCV (pixel centres at integer coordinates). Pinhole cameras have no\n"
    "  distortion; fisheye cameras are equidistant, r = f * theta about (cx, cy).\n"
    "- Dropped frames (a lost radio frame, a silent camera) have no image: they are listed in\n"
    "  timeline.csv with fault `dropped` and an empty file name. Other faults (noise bands,\n"
    "  tearing, frozen, colour shift, snow) are in the images as delivered.\n\n";

// The README's table of where each sensor sits on the body (first frame).
std::string ReadmeMountTable(const sim::StreamInfo& info, const Context& ctx) {
  std::string s =
      "## Sensor mounts (body-from-sensor, first frame)\n\n| sensor | position m | quaternion w x "
      "y z |\n|---|---|---|\n";
  for (size_t k = 0; k < ctx.cameras.size(); ++k) {
    s += MountLine(ctx.cameras[k].info.name + " (optical axes)", ctx.body_from_optical[k]);
  }
  for (size_t i = 0; i < info.ranges.size(); ++i)
    s += MountLine(info.ranges[i].name, ctx.body_from_range[i]);
  return s;
}

// 4. README: what is where, in which units, and how to make it again; with the evaluation and
// the SLAM setup, also evaluation.json and slam_params.json for `ratsim replay`.
void WriteReadme(const sim::StreamInfo& info, const ExportOptions& o, const Context& ctx,
                 const FormatWriter& writer, const CommonFiles& common, bool interrupted,
                 const RunFolder& folder) {
  std::string readme = ReadmeSummary(info, o, ctx, common, interrupted);
  readme += ReadmeCameraTable(ctx);
  readme += kReadmeConventions;
  readme += ReadmeMountTable(info, ctx);
  readme += "\n" + writer.Readme() + common.Readme();
  if (o.evaluation) {
    // ratsim's own evaluation rule for this stream, so `ratsim replay` of the export scores it as
    // the live run did (with timeline.csv's laps as the passes).
    WriteTextFile(folder / "evaluation.json", scenarios::ToJson(*o.evaluation).dump(2) + "\n");
    readme +=
        "- `evaluation.json`: the scenario's evaluation tolerances (scenarios/evaluation.h): `ratsim\n"
        "  replay` of this folder scores its recalls with them and with timeline.csv's laps as the\n"
        "  passes, as `ratsim run` scored the live stream.\n\n";
  }
  if (o.slam && !writer.ReplayInput().empty())
    readme += ReplayReadme(*o.slam, ctx, folder, writer.ReplayInput());
  WriteTextFile(folder / "README.md", readme);
}

}  // namespace

ExportResult ExportDataset(sim::FrameSource& source, const ExportOptions& o) {
  const sim::StreamInfo& info = source.info();
  CheckOptions(o);
  Context ctx;
  ctx.info = &info;
  ctx.options = &o;
  SelectCameras(info, o, &ctx);
  const RootNames names = ClaimRootNames(info, o, ctx);

  // Written into a temporary folder that becomes the target only when complete.
  RunFolder folder(o.out, FolderKind::kDataset, o.output);
  ctx.root = folder.dir();
  std::unique_ptr<FormatWriter> writer = MakeFormatWriter(o.format, ctx, names);
  CommonFiles common(ctx, names.range_files);
  ExportResult result;
  result.out = folder.target();
  StreamFrames(source, o, *writer, common, &ctx, &result);
  WriteReadme(info, o, ctx, *writer, common, result.interrupted, folder);
  folder.Commit();

  result.frames = ctx.frames;
  for (const auto& c : ctx.cameras) {
    result.images[c.info.name] = c.images;
    result.dropped[c.info.name] = c.dropped;
  }
  result.imu_samples = common.imu_samples();
  return result;
}

}  // namespace ratsim
