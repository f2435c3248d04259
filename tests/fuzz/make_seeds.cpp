// Writes the seeds of the fuzz corpora that the project's own writers make, so they follow the
// formats as they change:  make_seeds OUT  ->  OUT/map_state/*.bin, OUT/frame_log/*.rlog,
// OUT/params_json/*.json (every field), OUT/image_sequence/* (encoded images, fuzz_files.h).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "ratslam/io/params_json.h"
#include "ratslam/pipeline.h"
#include "ratsim/sim/frame_log.h"

namespace fs = std::filesystem;

namespace {

// A small map: a blurred random texture seen through a window that circles its centre, with
// odometry given, so templates, experiences and links are all made.
void WriteMapState(const ratslam::PipelineParams& params, int frames, const fs::path& file) {
  cv::Mat world(240, 320, CV_8U);
  cv::RNG rng(7);
  rng.fill(world, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(world, world, cv::Size(0, 0), 6);
  cv::normalize(world, world, 0, 255, cv::NORM_MINMAX);
  ratslam::Pipeline p(params);
  for (int i = 0; i < frames; ++i) {
    const double a = 2 * 3.14159265358979 * (i % 12) / 12;
    const int x = 60 + static_cast<int>(40 * std::cos(a)), y = 60 + static_cast<int>(40 * std::sin(a));
    ratslam::FrameInput in;
    in.timestamp_s = 0.1 * i;
    in.image = world(cv::Rect(x, y, 160, 120)).clone();
    in.odometry = ratslam::Odometry{0.5, 2 * 3.14159265358979 / 12};
    for (const ratslam::SensorSpec& s : params.fusion.sensors) {
      std::vector<float> reading(static_cast<size_t>(s.length));
      for (size_t k = 0; k < reading.size(); ++k) reading[k] = static_cast<float>((i % 12 + k) % 5) / 5.0f;
      in.sensors[s.name] = reading;
    }
    p.Process(in);
  }
  std::ofstream out(file, std::ios::binary);
  p.Save(out);
}

ratsim::sim::TruthState Truth(double k) {
  ratsim::sim::TruthState t;
  t.x_m = k;
  t.y_m = -k;
  t.SetEuler(0, 0, 0.1 * k);
  return t;
}

// Two frames of a stream with an RGB-D camera, a camera without depth, a laser and IMU samples.
void WriteFrameLog(ratsim::sim::ImageCodec colour, ratsim::sim::ImageCodec depth, const fs::path& file) {
  using namespace ratsim::sim;
  StreamInfo info;
  info.world = "seed.xml";
  info.vehicle = "diff_drive";
  info.frame_rate_hz = 10;
  info.imu_rate_hz = 100;
  CameraInfo rgbd;
  rgbd.name = "kinect";
  rgbd.width_px = 6;
  rgbd.height_px = 4;
  rgbd.depth = true;
  rgbd.depth_max_m = 4.5;
  CameraInfo front = rgbd;
  front.name = "front";
  front.depth = false;
  info.cameras = {rgbd, front};
  info.ranges = {{"laser", {-0.5, 0, 0.5}, 8}};
  FrameLogOptions options;
  options.colour_codec = colour;
  options.depth_codec = depth;
  FrameLogWriter w(file, info, R"({"seed": true})", options);
  for (int i = 0; i < 2; ++i) {
    SensorFrame f;
    f.index = i;
    f.time_s = 0.1 * i;
    f.vehicle = Truth(i);
    CameraSample a;
    a.name = "kinect";
    a.bgr = cv::Mat(4, 6, CV_8UC3);
    cv::randu(a.bgr, 0, 256);
    a.depth_m = cv::Mat(4, 6, CV_32F, cv::Scalar(1.5f + i));
    a.pose = Truth(i + 1);
    CameraSample b;
    b.name = "front";
    b.fault = i == 1 ? FrameFault::kDropped : FrameFault::kNone;
    if (i == 0) b.bgr = cv::Mat(4, 6, CV_8UC3, cv::Scalar(10, 20, 30));
    f.cameras = {a, b};
    RangeSample laser;
    laser.name = "laser";
    laser.angles_rad = i == 0 ? std::vector<double>{-0.5, 0, 0.5} : std::vector<double>{-0.4, 0, 0.4};
    laser.ranges_m = {1, 2, 8};
    laser.no_return = {0, 0, 1};
    laser.max_range_m = 8;
    f.ranges = {laser};
    f.odometry = OdometrySample{0.1, 0.01};
    ImuSample s;
    s.time_s = 0.1 * i;
    s.accel_m_per_s2 = {0, 0, 9.81};
    f.imu = {s};
    f.active_events = {"lights_off"};
    w.Write(f);
  }
  w.Close();
}

// Two frames in one image format, as fuzz_files.h lays them out; `gray`/`deep`: 1 channel, 16 bit.
void WriteImages(const std::string& ext, int type, const fs::path& file) {
  std::string text;
  for (int i = 0; i < 2; ++i) {
    cv::Mat m(6, 8, type);
    cv::randu(m, 0, CV_MAT_DEPTH(type) == CV_16U ? 65536 : 256);
    std::vector<std::uint8_t> bytes;
    cv::imencode(ext, m, bytes);
    text += "==> 10." + std::to_string(i) + ext + "\n" + std::string(bytes.begin(), bytes.end()) + "\n";
  }
  std::ofstream(file, std::ios::binary) << text;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds OUT\n");
    return 2;
  }
  const fs::path out = argv[1];
  fs::create_directories(out / "map_state");
  fs::create_directories(out / "frame_log");
  fs::create_directories(out / "params_json");
  fs::create_directories(out / "image_sequence");

  for (const std::string& preset : ratslam::PresetNames()) {
    std::ofstream(out / "params_json" / (preset + ".json")) << ratslam::ToJson(ratslam::PresetByName(preset)).dump(2);
  }
  WriteImages(".png", CV_8UC3, out / "image_sequence" / "png.txt");
  WriteImages(".png", CV_16UC1, out / "image_sequence" / "png16.txt");
  WriteImages(".jpg", CV_8UC3, out / "image_sequence" / "jpg.txt");
  WriteImages(".bmp", CV_8UC1, out / "image_sequence" / "bmp.txt");
  WriteImages(".tiff", CV_8UC3, out / "image_sequence" / "tiff.txt");

  // The real sizes (tens of kB of pose cells and templates), and small ones for cheap mutations.
  WriteMapState(ratslam::AerialPreset(), 30, out / "map_state" / "aerial.bin");
  ratslam::PipelineParams small = ratslam::AerialPreset();
  small.odometry.image_width_px = 32;
  small.odometry.image_height_px = 24;
  small.odometry.patch_size_px = 8;
  small.odometry.offset_range_px = 2;
  small.templates.template_size_px = 8;
  small.templates.subframe_px = 4;
  small.templates.offset_range_px = 2;
  small.pose_cells.dim_xy = 7;
  small.pose_cells.dim_th = 7;
  small.pose_cells.decode_radius_cells = 2;
  small.pose_cells.inject_min_template_age = 1;
  WriteMapState(small, 30, out / "map_state" / "small.bin");
  ratslam::PipelineParams budget = small;  // saved with a relaxation pass cut mid-way
  budget.experience_map.max_link_updates = 2;
  budget.experience_map.loops = 3;
  budget.experience_map.settle_tolerance = 0;  // bitwise: the circling map's loop never settles
  WriteMapState(budget, 30, out / "map_state" / "mid_pass.bin");
  ratslam::PipelineParams fused = small;
  fused.fusion.enabled = true;
  fused.fusion.recency_frames = 2;
  fused.fusion.sensors = {{"laser", 5, 0.1, 1}, {"sonar", 3, 0.2, 1}};
  WriteMapState(fused, 30, out / "map_state" / "fusion.bin");

  using ratsim::sim::ImageCodec;
  WriteFrameLog(ImageCodec::kPng, ImageCodec::kPlanesZlib, out / "frame_log" / "png_planes.rlog");
  WriteFrameLog(ImageCodec::kRaw, ImageCodec::kZlib, out / "frame_log" / "raw_zlib.rlog");
  WriteFrameLog(ImageCodec::kZlib, ImageCodec::kRaw, out / "frame_log" / "zlib_raw.rlog");
  return 0;
}
