#include <gtest/gtest.h>

#include <cmath>

#include "common/errors.h"
#include "datasets/sequence.h"
#include "ratsim/geometry/angles.h"
#include "test_util.h"

namespace ratsim {
namespace {

using testing::ScratchDir;
using testing::WriteFile;

// Runs f, expects an InputError whose message contains every fragment.
template <class F>
void ExpectInputError(F f, std::initializer_list<std::string> fragments) {
  try {
    f();
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    for (const auto& frag : fragments) EXPECT_NE(msg.find(frag), std::string::npos) << msg;
  }
}

TEST(OdometryCsv, ReadsRows) {
  ScratchDir d;
  WriteFile(d / "o.csv", "timestamp_s,translation_m,rotation_rad\n0,0,0\n0.1,0.5,-0.01\n");
  const auto rows = ReadOdometryCsv(d / "o.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_DOUBLE_EQ(rows[1].timestamp_s, 0.1);
  EXPECT_DOUBLE_EQ(rows[1].odometry.translation_m, 0.5);
  EXPECT_DOUBLE_EQ(rows[1].odometry.rotation_rad, -0.01);
}

TEST(OdometryCsv, RejectsBadInput) {
  ScratchDir d;
  WriteFile(d / "h.csv", "t,v,w\n0,0,0\n");
  ExpectInputError([&] { ReadOdometryCsv(d / "h.csv"); }, {"h.csv", "line 1", "header"});
  WriteFile(d / "nan.csv", "timestamp_s,translation_m,rotation_rad\n0,0,0\n0.1,0.2,nan\n");
  ExpectInputError([&] { ReadOdometryCsv(d / "nan.csv"); }, {"nan.csv", "line 3", "rotation_rad"});
  WriteFile(d / "cols.csv", "timestamp_s,translation_m,rotation_rad\n0,0\n");
  ExpectInputError([&] { ReadOdometryCsv(d / "cols.csv"); }, {"cols.csv", "line 2", "3 fields"});
  WriteFile(d / "text.csv", "timestamp_s,translation_m,rotation_rad\n0,abc,0\n");
  ExpectInputError([&] { ReadOdometryCsv(d / "text.csv"); }, {"translation_m", "abc"});
  WriteFile(d / "order.csv", "timestamp_s,translation_m,rotation_rad\n1,0,0\n0.5,0,0\n");
  ExpectInputError([&] { ReadOdometryCsv(d / "order.csv"); }, {"line 3", "increase"});
  ExpectInputError([&] { ReadOdometryCsv(d / "missing.csv"); }, {"missing.csv", "cannot open"});
}

TEST(TumTrajectory, ReadsAndInterpolates) {
  ScratchDir d;
  WriteFile(d / "gt.txt", "# timestamp tx ty tz qx qy qz qw\n0 0 0 0 0 0 0 1\n1 2 4 0 0 0 0.7071068 0.7071068\n");
  const auto tr = ReadTumTrajectory(d / "gt.txt");
  ASSERT_EQ(tr.size(), 2u);
  EXPECT_NEAR(tr[1].Yaw(), geometry::kPi / 2, 1e-6);
  const auto mid = InterpolatePose(tr, 0.25, 0.5);
  ASSERT_TRUE(mid);
  EXPECT_DOUBLE_EQ(mid->x, 0.5);
  EXPECT_DOUBLE_EQ(mid->y, 1.0);
  EXPECT_FALSE(InterpolatePose(tr, 5.0, 0.5));
  EXPECT_FALSE(InterpolatePose(tr, -1.0, 0.5));
}

TEST(TumTrajectory, RejectsBadInput) {
  ScratchDir d;
  WriteFile(d / "q.txt", "0 0 0 0 0 0 0 2\n");
  ExpectInputError([&] { ReadTumTrajectory(d / "q.txt"); }, {"q.txt", "line 1", "quaternion"});
  WriteFile(d / "n.txt", "0 0 0 0 0 0 0 1\n1 nan 0 0 0 0 0 1\n");
  ExpectInputError([&] { ReadTumTrajectory(d / "n.txt"); }, {"line 2", "tx"});
  WriteFile(d / "c.txt", "0 0 0 0 0 0 1\n");
  ExpectInputError([&] { ReadTumTrajectory(d / "c.txt"); }, {"line 1", "8 values"});
  WriteFile(d / "e.txt", "# only a comment\n");
  ExpectInputError([&] { ReadTumTrajectory(d / "e.txt"); }, {"e.txt", "no poses"});
}

TEST(ImageSequence, ReadsFolderInNameOrder) {
  ScratchDir d;
  testing::WriteSlidingSequence(d / "img", 5, 5, 64, 48);
  auto seq = ImageSequence::Open(d / "img", 20.0);
  EXPECT_EQ(seq.size(), 5);
  cv::Mat im;
  double t = -1;
  std::string name;
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(seq.Next(&im, &t, &name));
    EXPECT_DOUBLE_EQ(t, i / 20.0);
    EXPECT_EQ(im.size(), cv::Size(64, 48));
  }
  EXPECT_EQ(name, "000004.png");
  EXPECT_FALSE(seq.Next(&im, &t, &name));
}

TEST(ImageSequence, TimestampNamesGiveTimes) {
  ScratchDir d;
  fs::create_directories(d / "img");
  const cv::Mat im(32, 32, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::imwrite((d / "img" / "100.50.png").string(), im);
  cv::imwrite((d / "img" / "100.75.png").string(), im);
  auto seq = ImageSequence::Open(d / "img", 10.0);
  cv::Mat out;
  double t;
  std::string name;
  ASSERT_TRUE(seq.Next(&out, &t, &name));
  EXPECT_DOUBLE_EQ(t, 100.5);
  ASSERT_TRUE(seq.Next(&out, &t, &name));
  EXPECT_DOUBLE_EQ(t, 100.75);
}

TEST(ImageSequence, ReadsVideo) {
  ScratchDir d;
  const fs::path file = d / "drive.avi";
  const cv::Mat tex = testing::Texture(3, 400, 120);
  {
    cv::VideoWriter w(file.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 15, {160, 120});
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 12; ++i) w.write(tex(cv::Rect(8 * i, 0, 160, 120)).clone());
  }
  auto seq = ImageSequence::Open(file, 10.0);
  EXPECT_TRUE(seq.is_video());
  EXPECT_EQ(seq.size(), 12);
  cv::Mat im;
  double t = 0;
  std::string name;
  int n = 0;
  while (seq.Next(&im, &t, &name)) {
    EXPECT_EQ(im.size(), cv::Size(160, 120));
    EXPECT_DOUBLE_EQ(t, n / 15.0);  // the video's own frame rate
    ++n;
  }
  EXPECT_EQ(n, 12);
  EXPECT_EQ(name, "drive.avi#11");
}

TEST(ImageSequence, RejectsBadInput) {
  ScratchDir d;
  ExpectInputError([&] { ImageSequence::Open(d / "nope", 10); }, {"nope", "no such"});
  fs::create_directories(d / "empty");
  ExpectInputError([&] { ImageSequence::Open(d / "empty", 10); }, {"empty", "no images"});
  ExpectInputError([&] { ImageSequence::Open(d.path(), 0); }, {"--rate"});

  fs::create_directories(d / "zero");
  cv::imwrite((d / "zero" / "a.png").string(), cv::Mat(8, 8, CV_8U, cv::Scalar(1)));
  WriteFile(d / "zero" / "b.png", "");
  ExpectInputError([&] { ImageSequence::Open(d / "zero", 10); }, {"b.png", "empty file"});

  fs::create_directories(d / "garbage");
  WriteFile(d / "garbage" / "a.png", "this is not a png");
  auto g = ImageSequence::Open(d / "garbage", 10);
  cv::Mat im;
  double t;
  std::string name;
  ExpectInputError([&] { g.Next(&im, &t, &name); }, {"a.png", "cannot be read"});

  fs::create_directories(d / "mixed");
  cv::imwrite((d / "mixed" / "a.png").string(), cv::Mat(8, 8, CV_8U, cv::Scalar(1)));
  cv::imwrite((d / "mixed" / "b.png").string(), cv::Mat(9, 8, CV_8U, cv::Scalar(1)));
  auto m = ImageSequence::Open(d / "mixed", 10);
  ASSERT_TRUE(m.Next(&im, &t, &name));
  ExpectInputError([&] { m.Next(&im, &t, &name); }, {"b.png", "8x9", "8x8"});

  WriteFile(d / "video.avi", "not a video at all");
  ExpectInputError([&] { ImageSequence::Open(d / "video.avi", 10); }, {"video.avi", "video"});
}

// Reproduced with tests/fuzz/image_sequence_fuzz.cpp: a 30-byte PGM declaring 30000 x 30000
// pixels made OpenCV allocate 2.7 GB before it found no pixels. The size an image declares is
// checked before decoding, for every format the folder reader takes.
TEST(ImageSequence, RefusesImagesThatDeclareTooManyPixels) {
  ScratchDir d;
  fs::create_directories(d / "big");
  WriteFile(d / "big" / "a.pgm", "P5\n30000 30000\n255\nxxxx");
  // Refused when the folder is opened, before any frame is decoded.
  ExpectInputError([&] { ImageSequence::Open(d / "big", 10); }, {"a.pgm", "30000x30000", "larger than ratsim reads"});
  cv::Mat im;
  double t;
  std::string name;
  // Each format's header is read, and the frame decodes as before.
  const cv::Mat small(6, 8, CV_8UC3, cv::Scalar(1, 2, 3));
  for (const char* ext : {".png", ".jpg", ".bmp", ".pgm", ".ppm", ".tiff"}) {
    fs::remove_all(d / "ok");
    fs::create_directories(d / "ok");
    const cv::Mat image = std::string(ext) == ".pgm" ? cv::Mat(6, 8, CV_8U, cv::Scalar(7)) : small;
    ASSERT_TRUE(cv::imwrite((d / "ok" / (std::string("a") + ext)).string(), image)) << ext;
    auto ok = ImageSequence::Open(d / "ok", 10);
    ASSERT_TRUE(ok.Next(&im, &t, &name)) << ext;
    EXPECT_EQ(im.size(), cv::Size(8, 6)) << ext;
  }
  fs::remove_all(d / "ok");
  fs::create_directories(d / "ok");
  WriteFile(d / "ok" / "a.png", "GIF89a not a format the folder reader takes");
  auto other = ImageSequence::Open(d / "ok", 10);
  ExpectInputError([&] { other.Next(&im, &t, &name); }, {"a.png", "cannot be read as an image"});
}

}  // namespace
}  // namespace ratsim
