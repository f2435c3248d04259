// Dataset export: a FrameSource (live simulation or recorded log) written frame by frame in the
// layout of a public dataset, so other SLAM systems and their tools can read a ratsim stream.
// Formats (docs/datasets.md):
//   tum     TUM RGB-D: rgb/, depth/ (16-bit, 5000 = 1 m), rgb.txt, depth.txt, groundtruth.txt,
//           associations.txt; one camera
//   euroc   EuRoC/ASL: mav0/cam<k>/, mav0/imu0/, mav0/state_groundtruth_estimate0/, body.yaml
//   kitti   KITTI odometry: image_<k>/, poses.txt, times.txt, calib.txt
//   folder  PNGs per camera, one CSV per stream
//   rosbag  ROS 1 bag data.bag: images, camera info, scans, IMU, odometry, truth, tf (rosbag_export.h)
//   mcap    data.mcap: every sensor as a Foxglove topic (mcap_streams.h), PNG images
// Every format also gets odometry.csv (the columns `ratsim replay --odometry` reads), timeline.csv
// (per frame: faults, lights, events, odometry), <laser|sonar>.csv, imu.csv and README.md.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/run_folder.h"
#include "ratsim/scenarios/evaluation.h"
#include "ratsim/scenarios/scenario.h"
#include "ratsim/sim/faults.h"
#include "ratsim/sim/frame_source.h"

namespace ratsim {

enum class DatasetFormat { kTumRgbd, kEuroc, kKitti, kFolder, kRosbag, kMcap };

// "tum", "euroc", "kitti", "folder", "rosbag", "mcap"; throws InputError naming the known formats otherwise.
DatasetFormat ParseDatasetFormat(const std::string& name);
const char* DatasetFormatName(DatasetFormat format);

struct ExportOptions {
  DatasetFormat format = DatasetFormat::kFolder;
  std::filesystem::path out;  // replaced as a whole on success (an earlier export or empty)
  OutputRules output;         // the inputs out must not hold; whether another kind may be replaced
  // Cameras to write, by name, in this order (the first is the primary: TUM's rgb/, EuRoC's
  // cam0, KITTI's image_0). Empty: every camera; for TUM the first depth camera, else the first.
  std::vector<std::string> cameras;
  std::string command_line;  // the exact command that regenerates the export, for the README
  // Noise model for EuRoC's imu0/sensor.yaml: the stream's SimulationConfig::imu_noise.
  sim::ImuNoiseConfig imu_noise;
  std::int64_t max_frames = -1;  // stop after this many frames (-1: the whole stream)
  const std::atomic<bool>* stop = nullptr;  // set: end after the current frame, keep what was done
  // zlib level 0..9; PNG is lossless at every level. 1: a noisy 640x480 frame encodes ~35 % faster
  // than at 3 for 3 % more bytes.
  int png_compression = 1;
  // The scenario's evaluation rule, written as evaluation.json for replay (none: not written).
  std::optional<scenarios::EvaluationConfig> evaluation;
  // How the scenario's SLAM ran live (camera, odometry, parameters): written as slam_params.json
  // with the README's replay command that gives the live run's metrics.json (none: not written).
  std::optional<scenarios::SlamSetup> slam;
  std::function<void(std::int64_t frames)> on_frame;  // progress, after each frame
};

struct ExportResult {
  std::filesystem::path out;
  std::int64_t frames = 0;                           // frames read from the source
  std::map<std::string, std::int64_t> images;        // per camera: images written
  std::map<std::string, std::int64_t> dropped;       // per camera: frames without an image
  std::int64_t imu_samples = 0;
  bool interrupted = false;                          // options.stop ended the export early
};

// Reads the source to its end (or max_frames / stop) and writes the dataset. Memory does not
// grow with the stream's length; the same stream gives the same bytes. Throws InputError for
// bad options or a stream that contradicts its StreamInfo (naming the frame and field), and
// std::runtime_error when writing fails; either way the target folder is left as it was.
ExportResult ExportDataset(sim::FrameSource& source, const ExportOptions& options);

}  // namespace ratsim
