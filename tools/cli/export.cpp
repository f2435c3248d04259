#include "cli/export.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>

#include <fmt/format.h>

#include "datasets/dataset_export.h"
#include "datasets/rosbag_export.h"
#include "common/errors.h"
#include "common/progress.h"
#include "cli/run.h"
#include "common/run_folder.h"
#include "ratsim/scenarios/runner.h"
#include "ratsim/scenarios/scenario_source.h"
#include "ratsim/sim/frame_log.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A scratch folder for the generated world's textures, removed afterwards.
class ScratchAssets {
 public:
  explicit ScratchAssets(const fs::path& out)
      : dir_(fs::absolute(out).parent_path() / ("." + out.filename().string() + ".world-" + std::to_string(::getpid()))) {}
  ~ScratchAssets() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
};

// What the export reads from, and what the summary calls it.
struct OpenedSource {
  std::unique_ptr<sim::FrameSource> source;
  std::unique_ptr<ScratchAssets> assets;  // a live scenario's world; removed before the source
  int64_t expected = 0;                   // frames, for the progress bar (0: unknown)
  std::string what;
};

// What the export states of the scenario: IMU noise (EuRoC's imu0/sensor.yaml), the evaluation
// rule and how its SLAM ran (slam_params.json and the replay command), the camera by name.
void SetScenarioFields(const scenarios::Scenario& s, ExportOptions* e) {
  e->imu_noise = s.simulation.imu_noise;
  e->evaluation = s.evaluation;
  e->slam = s.slam;
  e->slam->camera = s.simulation.cameras.at(scenarios::CameraIndex(s, s.slam.camera)).name;
}

// The frames of a recording's frames.rlog, for the progress bar's total and ETA: recording.json's
// count (0, unknown, when it is missing or unreadable: the log itself is checked as it is read).
int64_t RecordedFrames(const fs::path& recording) {
  std::ifstream in(recording / "recording.json");
  if (!in) return 0;
  const json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
  const auto frames = j.is_object() ? j.find("frames") : j.end();
  return j.is_object() && frames != j.end() && frames->is_number_integer() ? frames->get<int64_t>() : 0;
}

OpenedSource OpenRecording(const ExportCommandOptions& o, ExportOptions* e) {
  OpenedSource r;
  const fs::path log = o.source / "frames.rlog";
  if (!fs::exists(log)) throw InputError(o.source.string() + ": not a recording folder (no frames.rlog)");
  try {
    r.source = std::make_unique<sim::FrameLogReader>(log);
  } catch (const sim::SimError& err) {
    throw InputError(err.what());
  }
  // The IMU noise the recording was made with, for the formats that state it.
  RunOptions ro;
  ro.replay = o.source;
  const scenarios::Scenario s = ResolveScenario(ro);
  SetScenarioFields(s, e);
  r.expected = RecordedFrames(o.source);
  r.what = "recording " + o.source.string();
  return r;
}

// Camera names are checked before the world is generated.
void CheckCameraNames(const scenarios::Scenario& s, const std::vector<std::string>& cameras) {
  std::string known;
  for (const auto& c : s.simulation.cameras) known += (known.empty() ? "" : ", ") + c.name;
  for (const std::string& name : cameras) {
    if (std::none_of(s.simulation.cameras.begin(), s.simulation.cameras.end(),
                     [&](const sim::CameraSpec& c) { return c.name == name; })) {
      throw InputError("--camera " + name + ": the scenario's cameras are " + known);
    }
  }
}

OpenedSource OpenScenario(const ExportCommandOptions& o, ExportOptions* e) {
  OpenedSource r;
  RunOptions ro;
  ro.scenario = o.source;
  const scenarios::Scenario s = ResolveScenario(ro);
  if (!s.after.empty()) {
    std::fprintf(stderr, "ratsim export: note: exporting %s only, not the scenario it runs after\n",
                 s.name.c_str());
  }
  CheckCameraNames(s, o.cameras);
  r.assets = std::make_unique<ScratchAssets>(o.out);
  try {
    auto live = std::make_unique<scenarios::SimulatedSource>(s, r.assets->dir());
    r.expected = live->expected_frames();
    r.source = std::move(live);
  } catch (const scenarios::ScenarioError& err) {
    throw InputError(err.what());
  }
  SetScenarioFields(s, e);
  r.what = "scenario " + s.name;
  return r;
}

json ExportSummary(const ExportResult& r, const std::string& what, DatasetFormat format,
                   double elapsed_s) {
  json out;
  out["frames"] = r.frames;
  out["imu_samples"] = r.imu_samples;
  out["interrupted"] = r.interrupted;
  std::string images;
  for (const auto& [cam, n] : r.images) {
    const auto dropped = r.dropped.find(cam);  // none recorded: none dropped
    images += fmt::format("{}{} {} images ({} dropped)", images.empty() ? "" : ", ", cam, n,
                          dropped == r.dropped.end() ? std::int64_t{0} : dropped->second);
  }
  out["text"] = fmt::format("{}{} as {}: {} frames, {}; {:.1f} frames/s\n", r.interrupted ? "interrupted: " : "",
                            what, DatasetFormatName(format), r.frames, images,
                            elapsed_s > 0 ? double(r.frames) / elapsed_s : 0.0);
  return out;
}

// A run folder's TUM-format trajectory without its comment lines; InputError if it is missing.
std::string TrajectoryLines(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": missing (a run with ground truth writes it)");
  std::string out, line;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != '#') out += line + "\n";
  }
  return out;
}

// rpg_trajectory_evaluation's layout from a run folder: the estimate of the final (relaxed) map
// against the truth, aligned by a similarity (RatSLAM's map scale comes from its odometry).
json ExportRpg(const ExportCommandOptions& o) {
  if (o.source.empty() || MarkedKind(o.source) != FolderKind::kRun) {
    throw InputError("--format rpg: " + (o.source.empty() ? std::string("(no source)") : o.source.string()) +
                     " is not a run folder (ratsim run or replay writes one)");
  }
  const std::string header = "# timestamp tx ty tz qx qy qz qw\n";
  const std::string truth = TrajectoryLines(o.source / "groundtruth.txt");
  const std::string estimate = TrajectoryLines(o.source / "trajectory_final.txt");
  RunFolder folder(o.out, FolderKind::kDataset, {{o.source}, o.force});
  WriteTextFile(folder / "stamped_groundtruth.txt", header + truth);
  WriteTextFile(folder / "stamped_traj_estimate.txt", header + estimate);
  WriteTextFile(folder / "eval_cfg.yaml", "align_type: sim3\nalign_num_frames: -1\n");
  WriteTextFile(folder / "README.md",
                "# ratsim run for rpg_trajectory_evaluation\n\n"
                "From the run folder `" + o.source.string() + "` (`" + o.command_line + "`).\n\n"
                "- `stamped_groundtruth.txt`: the run's groundtruth.txt (the vehicle's planar pose).\n"
                "- `stamped_traj_estimate.txt`: its trajectory_final.txt, every frame's pose in the final\n"
                "  experience map (after loop closures and relaxation).\n"
                "- `eval_cfg.yaml`: `align_type: sim3` over all frames.\n\n"
                "Evaluate with `rosrun rpg_trajectory_evaluation analyze_trajectory_single.py <this folder>`.\n");
  folder.Commit();
  json out;
  out["text"] = fmt::format("run {} as rpg: {} estimated poses, {} truth poses\n", o.source.string(),
                            std::count(estimate.begin(), estimate.end(), '\n'),
                            std::count(truth.begin(), truth.end(), '\n'));
  return out;
}

}  // namespace

json RunExport(const ExportCommandOptions& o) {
  if (o.format == "rpg") return ExportRpg(o);
  ExportOptions e;
  e.format = ParseDatasetFormat(o.format);
  // Before the world is generated, not after.
  if (e.format == DatasetFormat::kRosbag && !RosbagSupported()) {
    throw InputError(std::string("--format rosbag: ") + kNoRosbagSupport);
  }
  e.out = o.out;
  e.cameras = o.cameras;
  e.command_line = o.command_line;
  e.stop = o.stop;
  e.output = {{o.source}, o.force};
  CheckOutputFolder(o.out, FolderKind::kDataset, e.output);  // before anything is simulated

  const OpenedSource in =
      !o.source.empty() && fs::is_directory(o.source) ? OpenRecording(o, &e) : OpenScenario(o, &e);
  Progress progress("export " + o.format, in.expected, o.quiet);
  e.on_frame = [&](int64_t n) { progress.Update(n); };
  const auto start = std::chrono::steady_clock::now();
  ExportResult r;
  try {
    r = ExportDataset(*in.source, e);
  } catch (const sim::SimError& err) {
    throw InputError(err.what());
  }
  progress.Finish();
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return ExportSummary(r, in.what, e.format, elapsed);
}

}  // namespace ratsim
