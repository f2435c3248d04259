#include "datasets/dataset_import.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>

#include <nlohmann/json.hpp>

#include "datasets/dataset_export.h"
#include "datasets/optical_frames.h"
#include "common/errors.h"
#include "cli/replay.h"
#include "datasets/sequence.h"
#include "dataset_test_source.h"
#include "test_util.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::ScratchDir;
using testing::TestSource;
using testing::WriteFile;

void Export(DatasetFormat format, const fs::path& out, std::vector<std::string> cameras = {}) {
  TestSource source;
  ExportOptions o;
  o.format = format;
  o.out = out;
  o.cameras = std::move(cameras);
  ExportDataset(source, o);
}

// Runs f, expects an InputError on one line holding every fragment.
template <class F>
void ExpectInputError(F f, std::initializer_list<std::string> fragments) {
  try {
    f();
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    for (const auto& frag : fragments) EXPECT_NE(msg.find(frag), std::string::npos) << msg;
  }
}

// Same rotation (quaternions equal up to sign) and position.
void ExpectSamePose(const PoseStamped& p, const sim::TruthState& s, double tol) {
  EXPECT_NEAR(p.x, s.x_m, tol);
  EXPECT_NEAR(p.y, s.y_m, tol);
  EXPECT_NEAR(p.z, s.z_m, tol);
  const double dot = p.qw * s.qw + p.qx * s.qx + p.qy * s.qy + p.qz * s.qz;
  EXPECT_NEAR(std::fabs(dot), 1, tol);
  EXPECT_NEAR(p.Yaw(), s.yaw_rad(), 1e-9);
}

// Reads the whole sequence back and compares it with the frames of the test source that carry
// an image of `camera`.
void ExpectRoundTrip(const fs::path& input, const std::string& format, int dropped, bool camera_truth,
                     double time_tol) {
  auto seq = ImageSequence::Open(input, 10);
  EXPECT_EQ(seq.format(), format);
  ASSERT_EQ(seq.size(), 5);
  ASSERT_EQ(seq.frame_truth().size(), 5u);
  cv::Mat im;
  double t;
  std::string name;
  int n = 0;
  TestSource source;
  for (int i = 0; i < 6; ++i) {
    if (i == dropped) continue;
    ASSERT_TRUE(seq.Next(&im, &t, &name));
    const sim::SensorFrame f = source.Frame(i);
    const cv::Mat& want = f.cameras[dropped == TestSource::kRgbdDropped ? 0 : 1].bgr;
    EXPECT_EQ(cv::norm(im, want, cv::NORM_INF), 0) << name;
    EXPECT_NEAR(t, f.time_s, time_tol);
    const auto& truth = seq.frame_truth()[n];
    ASSERT_TRUE(truth) << "frame " << i;
    ExpectSamePose(*truth, camera_truth ? f.cameras[0].pose : f.vehicle, 1e-9);
    ++n;
  }
  EXPECT_FALSE(seq.Next(&im, &t, &name));
}

TEST(DatasetImport, TumRoundTrip) {
  ScratchDir d;
  Export(DatasetFormat::kTumRgbd, d / "tum");
  EXPECT_EQ(DetectDatasetFolder(d / "tum"), "tum_rgbd");
  // Ground truth comes back as the camera's pose in ratsim axes (x forward).
  ExpectRoundTrip(d / "tum", "tum_rgbd", TestSource::kRgbdDropped, /*camera_truth=*/true, 1e-6);
}

TEST(DatasetImport, EurocRoundTrip) {
  ScratchDir d;
  Export(DatasetFormat::kEuroc, d / "euroc");
  EXPECT_EQ(DetectDatasetFolder(d / "euroc"), "euroc");
  EXPECT_EQ(DetectDatasetFolder(d / "euroc" / "mav0"), "euroc");
  // Ground truth is the body's, as EuRoC writes it; timestamps exact to the nanosecond.
  ExpectRoundTrip(d / "euroc", "euroc", TestSource::kRgbdDropped, /*camera_truth=*/false, 1e-9);
  ExpectRoundTrip(d / "euroc" / "mav0", "euroc", TestSource::kRgbdDropped, false, 1e-9);
}

TEST(DatasetImport, KittiRoundTrip) {
  ScratchDir d;
  Export(DatasetFormat::kKitti, d / "k", {"rgbd"});
  EXPECT_EQ(DetectDatasetFolder(d / "k"), "kitti");
  auto seq = ImageSequence::Open(d / "k", 10);
  EXPECT_EQ(seq.format(), "kitti");
  ASSERT_EQ(seq.size(), 5);
  ASSERT_EQ(seq.frame_truth().size(), 5u);
  EXPECT_EQ(seq.passes(), (std::vector<int>{0, 0, 0, 1, 1}));  // timeline.csv of the export
  TestSource source;
  // The dropped frame comes back as a lost frame with the live run's exact time, lap and truth
  // (metrics.json's coverage of the replay).
  ASSERT_EQ(seq.export_lost().size(), 1u);
  const scenarios::LostFrame& lost = seq.export_lost()[0];
  const sim::SensorFrame dropped = source.Frame(TestSource::kRgbdDropped);
  EXPECT_EQ(lost.delivered_before, TestSource::kRgbdDropped);  // every frame before it has an image
  EXPECT_EQ(lost.timestamp_s, dropped.time_s);
  EXPECT_EQ(lost.pass, dropped.lap);
  ASSERT_TRUE(lost.truth);
  EXPECT_EQ(lost.truth->x_m, dropped.vehicle.x_m);
  EXPECT_EQ(lost.truth->yaw_rad, dropped.vehicle.yaw_rad());
  // Truth: each camera pose in the first image's camera frame, ratsim axes (x forward).
  const geometry::Pose3 first_from_world = geometry::Inverse(dataset::FromTruth(TestSource::RgbdPose(0)));
  cv::Mat im;
  double t;
  std::string name;
  int n = 0;
  for (int i = 0; i < 6; ++i) {
    if (i == TestSource::kRgbdDropped) continue;
    ASSERT_TRUE(seq.Next(&im, &t, &name));
    EXPECT_EQ(cv::norm(im, source.Frame(i).cameras[0].bgr, cv::NORM_INF), 0) << name;
    // times.txt counts from the first frame; replay takes the stream's exact time from timeline.csv.
    EXPECT_EQ(t, source.Frame(i).time_s);
    // The scored truth is the vehicle's exact pose (timeline.csv), the format's the camera's.
    ASSERT_EQ(seq.export_truth().size(), 5u);
    EXPECT_EQ(seq.export_truth()[n].x_m, source.Frame(i).vehicle.x_m);
    EXPECT_EQ(seq.export_truth()[n].y_m, source.Frame(i).vehicle.y_m);
    EXPECT_EQ(seq.export_truth()[n].yaw_rad, source.Frame(i).vehicle.yaw_rad());
    const auto& truth = seq.frame_truth()[n++];
    ASSERT_TRUE(truth) << "frame " << i;
    const geometry::Pose3 want = geometry::Compose(first_from_world, dataset::FromTruth(TestSource::RgbdPose(i)));
    EXPECT_NEAR(truth->x, want.t[0], 1e-8);
    EXPECT_NEAR(truth->y, want.t[1], 1e-8);
    EXPECT_NEAR(truth->z, want.t[2], 1e-8);
    const geometry::Quaternion q = geometry::QuaternionFromRotation(want.R);
    EXPECT_NEAR(std::fabs(q.w() * truth->qw + q.x() * truth->qx + q.y() * truth->qy + q.z() * truth->qz), 1, 1e-8);
  }
  EXPECT_FALSE(seq.Next(&im, &t, &name));
}

TEST(DatasetImport, MalformedKittiFolders) {
  ScratchDir d;
  Export(DatasetFormat::kKitti, d / "k", {"rgbd"});
  const fs::path times = d / "k" / "times.txt", poses = d / "k" / "poses.txt";
  const std::string good_times = ReadFile(times), good_poses = ReadFile(poses);
  const auto open = [&] { ImageSequence::Open(d / "k", 10); };
  WriteFile(times, good_times + "0.1\n");
  ExpectInputError(open, {"times.txt", "line 6", "does not increase"});
  WriteFile(times, good_times + "1e3\n");
  ExpectInputError(open, {"times.txt", "6 timestamps", "5 images"});
  WriteFile(times, good_times + "soon\n");
  ExpectInputError(open, {"times.txt", "line 6", "'soon'"});
  WriteFile(times, good_times);
  WriteFile(poses, good_poses + "1 0 0 0 0 1 0 0 0 0 1\n");
  ExpectInputError(open, {"poses.txt", "line 6", "12 numbers", "found 11"});
  WriteFile(poses, good_poses + "2 0 0 0 0 1 0 0 0 0 1 0\n");
  ExpectInputError(open, {"poses.txt", "line 6", "not a rotation"});
  WriteFile(poses, good_poses + "1 0 0 0 0 1 0 0 0 0 1 nan\n");
  ExpectInputError(open, {"poses.txt", "line 6", "field 12", "nan"});
  WriteFile(poses, good_poses.substr(0, good_poses.rfind('\n', good_poses.size() - 2) + 1));
  ExpectInputError(open, {"poses.txt", "4 poses", "5 images"});
  // Without poses.txt (and no ../../poses/k.txt) the sequence has no truth.
  fs::remove(poses);
  EXPECT_TRUE(ImageSequence::Open(d / "k", 10).frame_truth().empty());
}

TEST(DatasetImport, FolderExportReplaysByItsTimestampNames) {
  ScratchDir d;
  Export(DatasetFormat::kFolder, d / "f");
  auto seq = ImageSequence::Open(d / "f" / "fish", 10);
  EXPECT_EQ(seq.format(), "images");
  ASSERT_EQ(seq.timestamps().size(), 5u);
  EXPECT_DOUBLE_EQ(seq.timestamps()[1], 10.2);  // frame 1 was dropped
  EXPECT_TRUE(seq.frame_truth().empty());
}

TEST(DatasetImport, TimestampNamesSortByValue) {
  ScratchDir d;
  fs::create_directories(d / "img");
  const cv::Mat im(8, 8, CV_8UC3, cv::Scalar(1, 2, 3));
  for (const char* n : {"9.5.png", "10.25.png", "100.0.png"}) cv::imwrite((d / "img" / n).string(), im);
  auto seq = ImageSequence::Open(d / "img", 10);
  EXPECT_EQ(seq.timestamps(), (std::vector<double>{9.5, 10.25, 100.0}));
  cv::Mat out;
  double t;
  std::string name;
  ASSERT_TRUE(seq.Next(&out, &t, &name));
  EXPECT_EQ(name, "9.5.png");
}

TEST(DatasetImport, AssociatesNearestWithinTheGap) {
  std::vector<PoseStamped> tr;
  for (int i = 0; i < 5; ++i) tr.push_back({1.0 + 0.01 * i, double(i), 0, 0, 0, 0, 0, 1});
  const auto a = AssociateNearest(tr, {0.97, 1.004, 1.016, 1.05, 1.07}, 0.02);
  ASSERT_EQ(a.size(), 5u);
  EXPECT_FALSE(a[0]);
  EXPECT_EQ(a[1]->x, 0);
  EXPECT_EQ(a[2]->x, 2);
  EXPECT_EQ(a[3]->x, 4);
  EXPECT_FALSE(a[4]);
}

TEST(DatasetImport, ReplayRunsOnATumExportWithItsGroundTruthAndOdometry) {
  ScratchDir d;
  Export(DatasetFormat::kTumRgbd, d / "tum");
  ReplayOptions o;
  o.input = d / "tum";
  o.odometry = d / "tum" / "odometry.csv";
  o.quiet = true;
  o.save_state = false;
  RunFolder folder(d / "run");
  const auto s = RunReplay(o, folder);
  folder.Commit();
  EXPECT_EQ(s["frames"], 5);
  EXPECT_EQ(s["input_format"], "tum_rgbd");
  // A ratsim export is scored by the vehicle's exact pose in timeline.csv, as the live run was.
  EXPECT_EQ(s["groundtruth"], (d / "tum" / "timeline.csv").string() + " (vehicle pose)");
  const auto truth_rows = [&](const fs::path& run) {
    std::ifstream gt(run / "groundtruth.txt");
    std::vector<std::vector<double>> rows;
    for (std::string line; std::getline(gt, line);) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream in(line);
      std::vector<double> v;
      for (double x; in >> x;) v.push_back(x);
      rows.push_back(v);
    }
    return rows;
  };
  auto rows = truth_rows(d / "run");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_NEAR(rows[3][1], TestSource().Frame(4).vehicle.x_m, 1e-9);
  EXPECT_NEAR(rows[3][2], TestSource().Frame(4).vehicle.y_m, 1e-9);

  // An export without the vehicle columns (older, or cut by hand): the format's truth, the camera's.
  const fs::path timeline = d / "tum" / "timeline.csv";
  std::string cut;
  std::istringstream lines(ReadFile(timeline));
  for (std::string line; std::getline(lines, line);) {
    for (int k = 0; k < 3; ++k) line.erase(line.rfind(','));
    cut += line + "\n";
  }
  WriteFile(timeline, cut);
  RunFolder folder2(d / "run2");
  const auto s2 = RunReplay(o, folder2);
  folder2.Commit();
  EXPECT_EQ(s2["groundtruth"], (d / "tum" / "groundtruth.txt").string());
  rows = truth_rows(d / "run2");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_NEAR(rows[3][1], TestSource::RgbdPose(4).x_m, 1e-9);
  EXPECT_NEAR(rows[3][2], TestSource::RgbdPose(4).y_m, 1e-9);
}

TEST(DatasetImport, FolderExportReplaysItsPrimaryCamera) {
  ScratchDir d;
  Export(DatasetFormat::kFolder, d / "f", {"rgbd"});
  EXPECT_EQ(DetectDatasetFolder(d / "f"), "ratsim_folder");
  auto seq = ImageSequence::Open(d / "f", 10);
  EXPECT_EQ(seq.format(), "ratsim_folder");
  ASSERT_EQ(seq.size(), 5);
  EXPECT_EQ(seq.passes(), (std::vector<int>{0, 0, 0, 1, 1}));
  ASSERT_EQ(seq.export_truth().size(), 5u);
  TestSource source;
  cv::Mat im;
  double t;
  std::string name;
  int n = 0;
  for (int i = 0; i < 6; ++i) {
    if (i == TestSource::kRgbdDropped) continue;
    ASSERT_TRUE(seq.Next(&im, &t, &name));
    EXPECT_EQ(cv::norm(im, source.Frame(i).cameras[0].bgr, cv::NORM_INF), 0) << name;
    EXPECT_EQ(t, source.Frame(i).time_s);
    EXPECT_EQ(seq.export_truth()[n].x_m, source.Frame(i).vehicle.x_m);
    EXPECT_EQ(seq.export_truth()[n++].yaw_rad, source.Frame(i).vehicle.yaw_rad());
  }
  EXPECT_FALSE(seq.Next(&im, &t, &name));
  // A listed image that is missing: the timeline's line and file.
  fs::remove(d / "f" / "rgbd" / fs::path(name).filename());
  ExpectInputError([&] { ImageSequence::Open(d / "f", 10); }, {"timeline.csv", "line", "no such file"});
}

TEST(DatasetImport, CommandLineReplaysAnEurocFolderAndRejectsABrokenOne) {
  ScratchDir d;
  Export(DatasetFormat::kEuroc, d / "e");
  const auto run = [&](const fs::path& out) {
    const std::string cmd = std::string(RATSIM_EXE) + " replay " + (d / "e").string() + " --out " + out.string() +
                            " --quiet > /dev/null 2> " + (d / "err.txt").string();
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  ASSERT_EQ(run(d / "run"), 0) << ReadFile(d / "err.txt");
  const auto summary = nlohmann::json::parse(ReadFile(d / "run" / "summary.json"));
  EXPECT_EQ(summary["input_format"], "euroc");
  EXPECT_TRUE(fs::exists(d / "run" / "metrics.json"));  // written when ground truth is known

  WriteFile(d / "e" / "mav0" / "cam0" / "data.csv", "#timestamp [ns],filename\n10000000000,missing.png\n");
  EXPECT_EQ(run(d / "run2"), 2);
  const std::string err = ReadFile(d / "err.txt");
  EXPECT_NE(err.find("cam0/data.csv: line 2: data/missing.png: no such file"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(d / "run2"));
}

TEST(DatasetImport, MalformedTumFolders) {
  ScratchDir d;
  Export(DatasetFormat::kTumRgbd, d / "tum");
  const fs::path rgb = d / "tum" / "rgb.txt";
  const std::string good = ReadFile(rgb);
  const std::string good_gt = ReadFile(d / "tum" / "groundtruth.txt");
  const auto open = [&] { ImageSequence::Open(d / "tum", 10); };

  fs::remove(d / "tum" / "rgb" / "10.200000.png");
  ExpectInputError(open, {"rgb.txt", "line 6", "rgb/10.200000.png", "no such file"});
  WriteFile(d / "tum" / "rgb" / "10.200000.png", "");
  ExpectInputError(open, {"rgb.txt", "line 6", "empty file"});
  cv::imwrite((d / "tum" / "rgb" / "10.200000.png").string(), cv::Mat(48, 64, CV_8UC3, cv::Scalar(0)));

  WriteFile(rgb, good + "10.9\n");
  ExpectInputError(open, {"rgb.txt", "line 9", "expected 2 values"});
  WriteFile(rgb, good + "10.05 rgb/10.000000.png\n");
  ExpectInputError(open, {"rgb.txt", "line 9", "does not increase"});
  WriteFile(rgb, good + "nan rgb/10.000000.png\n");
  ExpectInputError(open, {"rgb.txt", "line 9", "'nan'"});
  WriteFile(rgb, "# only comments\n");
  ExpectInputError(open, {"rgb.txt", "no images"});

  WriteFile(rgb, good);
  WriteFile(d / "tum" / "groundtruth.txt", good_gt + "11 0 0 nan 0 0 0 1\n");
  ExpectInputError(open, {"groundtruth.txt", "line 10", "tz"});
  WriteFile(d / "tum" / "groundtruth.txt", good_gt + "11 0 0 0 0 0 1\n");
  ExpectInputError(open, {"groundtruth.txt", "line 10", "8 values"});
  WriteFile(d / "tum" / "groundtruth.txt", good_gt + "10.1 0 0 0 0 0 0 1\n");
  ExpectInputError(open, {"groundtruth.txt", "line 10", "does not increase"});
  // Without groundtruth.txt the images still replay, with no truth.
  fs::remove(d / "tum" / "groundtruth.txt");
  auto seq = ImageSequence::Open(d / "tum", 10);
  EXPECT_EQ(seq.size(), 5);
  EXPECT_TRUE(seq.frame_truth().empty());
  fs::remove(rgb);
  EXPECT_EQ(DetectDatasetFolder(d / "tum"), "");
}

TEST(DatasetImport, MalformedEurocFolders) {
  ScratchDir d;
  Export(DatasetFormat::kEuroc, d / "e");
  const fs::path mav = d / "e" / "mav0";
  const fs::path list = mav / "cam0" / "data.csv";
  const fs::path gt = mav / "state_groundtruth_estimate0" / "data.csv";
  const std::string good = ReadFile(list), good_gt = ReadFile(gt);
  const auto open = [&] { ImageSequence::Open(d / "e", 10); };

  fs::remove(list);
  ExpectInputError(open, {"cam0/data.csv", "cannot open"});
  WriteFile(list, good + "11000000000\n");
  ExpectInputError(open, {"cam0/data.csv", "line 7", "2 fields"});
  WriteFile(list, good + "11000000000,11000000000.png\n");
  ExpectInputError(open, {"cam0/data.csv", "line 7", "data/11000000000.png", "no such file"});
  WriteFile(list, good + "1.1e10,10000000000.png\n");
  ExpectInputError(open, {"cam0/data.csv", "line 7", "nanoseconds"});
  WriteFile(list, good + "10000000000,10000000000.png\n");
  ExpectInputError(open, {"cam0/data.csv", "line 7", "does not increase"});
  WriteFile(list, good);

  WriteFile(gt, good_gt + "11000000000,1,2,3,1,0\n");
  ExpectInputError(open, {"state_groundtruth_estimate0/data.csv", "line 8", "17 fields"});
  WriteFile(gt, good_gt + "11000000000,1,2,nan,1,0,0,0,0,0,0,0,0,0,0,0,0\n");
  ExpectInputError(open, {"state_groundtruth_estimate0/data.csv", "line 8", "p_z", "nan"});
  WriteFile(gt, good_gt + "11000000000,1,2,3,2,0,0,0,0,0,0,0,0,0,0,0,0\n");
  ExpectInputError(open, {"state_groundtruth_estimate0/data.csv", "line 8", "quaternion"});
  WriteFile(gt, good_gt + "10000000000,1,2,3,1,0,0,0,0,0,0,0,0,0,0,0,0\n");
  ExpectInputError(open, {"state_groundtruth_estimate0/data.csv", "line 8", "does not increase"});
  WriteFile(gt, good_gt.substr(0, good_gt.find('\n') + 1));
  ExpectInputError(open, {"state_groundtruth_estimate0/data.csv", "no poses"});
}

TEST(DatasetImport, RatsimExportsGiveTheirLapsAndEvaluationRule) {
  ScratchDir d;
  TestSource source;
  ExportOptions o;
  o.format = DatasetFormat::kEuroc;
  o.out = d / "e";
  scenarios::EvaluationConfig rule = scenarios::IndoorConfig();
  rule.revisit_gap_s = 3;
  o.evaluation = rule;
  ExportDataset(source, o);
  for (const fs::path& input : {d / "e", d / "e" / "mav0"}) {
    auto seq = ImageSequence::Open(input, 10);
    // One lap per three frames; frame 3 was dropped, so the images are frames 0, 1, 2, 4, 5.
    EXPECT_EQ(seq.passes(), (std::vector<int>{0, 0, 0, 1, 1}));
    ASSERT_TRUE(seq.evaluation());
    EXPECT_EQ(seq.evaluation()->pr_distance_m, rule.pr_distance_m);
    EXPECT_EQ(seq.evaluation()->revisit_gap_s, 3);
  }

  const fs::path timeline = d / "e" / "timeline.csv";
  const std::string good = ReadFile(timeline);
  const auto open = [&] { ImageSequence::Open(d / "e", 10); };
  WriteFile(timeline, good.substr(0, good.rfind('\n', good.size() - 2) + 1));  // last row gone
  ExpectInputError(open, {"timeline.csv", "4 rows with an image", "lists 5 images"});
  std::string bad_lap = good;
  const size_t row2 = bad_lap.find('\n', bad_lap.find('\n') + 1) + 1;  // frame 1
  bad_lap.replace(bad_lap.find(",0,", row2), 3, ",x,");
  WriteFile(timeline, bad_lap);
  ExpectInputError(open, {"timeline.csv", "line 3", "lap 'x'"});
  WriteFile(timeline, "a,b,c\n");
  ExpectInputError(open, {"timeline.csv", "line 1", "not a ratsim timeline header"});
  WriteFile(timeline, good);
  WriteFile(d / "e" / "evaluation.json", "{\"pr_distance_m\": -1}");
  ExpectInputError(open, {"evaluation.json", "pr_distance_m", "must be > 0"});
  WriteFile(d / "e" / "evaluation.json", "{");
  ExpectInputError(open, {"evaluation.json", "not valid JSON"});
}

}  // namespace
}  // namespace ratsim
