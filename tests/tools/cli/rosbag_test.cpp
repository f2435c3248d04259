// ROS bags: ratsim's rosbag export read back by replay's reader, and every bad bag one line naming
// the file and the topic (exit 2 from the executable).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>

#include "common/errors.h"
#include "datasets/dataset_export.h"
#include "datasets/rosbag_export.h"
#include "datasets/rosbag_import.h"
#include "datasets/sequence.h"
#include "dataset_test_source.h"
#include "test_util.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;
using testing::TestSource;

#define SKIP_WITHOUT_ROSBAG() \
  if (!RosbagSupported()) GTEST_SKIP() << kNoRosbagSupport

void ExportBag(const fs::path& out) {
  TestSource source;
  ExportOptions o;
  o.format = DatasetFormat::kRosbag;
  o.out = out;
  ExportDataset(source, o);
}

// The executable's exit code and stderr.
std::pair<int, std::string> Replay(const std::string& args, const ScratchDir& d) {
  const std::string err = (d / "stderr.txt").string();
  const std::string cmd = std::string(RATSIM_EXE) + " replay " + args + " --quiet --out " + (d / "run").string() +
                          " > /dev/null 2> " + err;
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, testing::ReadFile(err)};
}

// Exit 2 and one line holding every fragment.
void ExpectBadInput(const std::string& args, const ScratchDir& d, std::initializer_list<std::string> fragments) {
  const auto [code, err] = Replay(args, d);
  EXPECT_EQ(code, 2) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  for (const auto& f : fragments) EXPECT_NE(err.find(f), std::string::npos) << err;
}

TEST(Rosbag, ExportReadsBackExactly) {
  SKIP_WITHOUT_ROSBAG();
  ScratchDir d;
  ExportBag(d / "bag");
  for (const char* f : {"data.bag", "timeline.csv", "odometry.csv", "README.md"}) EXPECT_TRUE(fs::exists(d / "bag" / f)) << f;
  auto seq = ImageSequence::Open(d / "bag", 10, {"/rgbd/image_raw", "/odom", ""});
  EXPECT_EQ(seq.format(), "rosbag");
  ASSERT_EQ(seq.size(), 5);
  ASSERT_EQ(seq.passes().size(), 5u);  // timeline.csv beside data.bag
  ASSERT_EQ(seq.export_truth().size(), 5u);
  const std::vector<OdometryRow> csv = ReadOdometryCsv(d / "bag" / "odometry.csv");
  ASSERT_EQ(seq.topic_odometry().size(), csv.size());
  TestSource source;
  cv::Mat im;
  double t;
  std::string name;
  for (int i = 0, n = 0; i < 6; ++i) {
    if (i == TestSource::kRgbdDropped) continue;
    ASSERT_TRUE(seq.Next(&im, &t, &name));
    EXPECT_EQ(cv::norm(im, source.Frame(i).cameras[0].bgr, cv::NORM_INF), 0) << name;
    EXPECT_EQ(t, source.Frame(i).time_s);  // timeline.csv's exact time
    // /odom turned back into the motion between consecutive images (the first has none; across
    // the dropped frame, with its turn, the distance is the chord, shorter than the path).
    if (n > 0 && i - 1 != TestSource::kRgbdDropped) {
      EXPECT_NEAR(seq.topic_odometry()[n].odometry.translation_m, csv[n].odometry.translation_m, 1e-9) << n;
      EXPECT_NEAR(seq.topic_odometry()[n].odometry.rotation_rad, csv[n].odometry.rotation_rad, 1e-9) << n;
    }
    ++n;
  }
  EXPECT_FALSE(seq.Next(&im, &t, &name));
}

TEST(Rosbag, SameStreamSameBytes) {
  SKIP_WITHOUT_ROSBAG();
  ScratchDir d;
  ExportBag(d / "a");
  ExportBag(d / "b");
  EXPECT_EQ(testing::ReadFile(d / "a" / "data.bag"), testing::ReadFile(d / "b" / "data.bag"));
}

TEST(Rosbag, BadInputIsOneLineNamingFileAndTopic) {
  SKIP_WITHOUT_ROSBAG();
  ScratchDir d;
  ExportBag(d / "bag");
  const std::string bag = (d / "bag" / "data.bag").string();
  // Two colour image topics (the depth topic is not one) and no --image-topic.
  ExpectBadInput(bag, d, {bag, "2 image topics", "--image-topic", "/rgbd/image_raw", "/fish/image_raw"});
  ExpectBadInput(bag + " --image-topic /nope", d, {bag, "topic /nope", "not in the bag"});
  ExpectBadInput(bag + " --image-topic /odom", d, {bag, "topic /odom", "nav_msgs/Odometry, not sensor_msgs/Image"});
  ExpectBadInput(bag + " --image-topic /fish/image_raw --odometry-topic /imu", d,
                 {bag, "topic /imu", "sensor_msgs/Imu, not nav_msgs/Odometry"});
  ExpectBadInput(bag + " --image-topic /fish/image_raw --groundtruth-topic /scan", d, {bag, "topic /scan", "not in the bag"});
  ExpectBadInput(bag + " --image-topic /fish/image_raw --groundtruth-topic /laser", d,
                 {bag, "topic /laser", "sensor_msgs/LaserScan, not nav_msgs/Odometry"});
  ExpectBadInput(bag + " --image-topic /rgbd/depth/image_raw", d, {bag, "/rgbd/depth/image_raw", "32FC1"});
  ExpectBadInput(bag + " --image-topic /fish/image_raw --odometry " + (d / "bag" / "odometry.csv").string() +
                     " --odometry-topic /odom", d, {"--odometry-topic"});
  testing::WriteFile(d / "text.bag", "not a bag\n");
  ExpectBadInput((d / "text.bag").string(), d, {(d / "text.bag").string(), "not a readable ROS bag"});
  ExpectBadInput((d / "bag" / "timeline.csv").string() + " --image-topic /x", d, {"timeline.csv", "need a ROS bag"});
}

TEST(Rosbag, NoImageTopicAndEmptyImage) {
  SKIP_WITHOUT_ROSBAG();
  ScratchDir d;
  const fs::path file = d / "odom_only.bag";
  {
    BagWriter w(file);
    w.Odometry("/odom", 1.0, "odom", "base_link", 0, 0, 0, 0, 0);
    w.Image("/empty/image_raw", 1.5, "camera", cv::Mat());
    w.Close();
  }
  ExpectBadInput(file.string() + " --image-topic /odom", d, {file.string(), "topic /odom", "not sensor_msgs/Image"});
  ExpectBadInput(file.string() + " --image-topic /empty/image_raw", d,
                 {file.string(), "topic /empty/image_raw", "message 0", "empty image"});
  const fs::path none = d / "none.bag";
  {
    BagWriter w(none);
    w.Odometry("/odom", 1.0, "odom", "base_link", 0, 0, 0, 0, 0);
    w.Close();
  }
  ExpectBadInput(none.string(), d, {none.string(), "no image topic", "/odom (nav_msgs/Odometry)"});
}

}  // namespace
}  // namespace ratsim
