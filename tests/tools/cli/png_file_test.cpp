// The tools' one PNG writer: its bytes are OpenCV's for the same settings (so figures, renders and
// dataset images kept their bytes when their writers were merged), and its errors name the file.
#include "common/png_file.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_util.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::ScratchDir;

// A picture with gradients and flat areas, so filters and compression levels matter.
cv::Mat Picture() {
  cv::Mat img(60, 80, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 80; ++x) img.at<cv::Vec3b>(y, x) = cv::Vec3b(x * 3, y * 8, (x * y) % 256);
  return img;
}

TEST(WritePng, DefaultIsCvImwritesBytes) {
  ScratchDir d;
  const cv::Mat img = Picture();
  ASSERT_TRUE(cv::imwrite((d / "reference.png").string(), img));
  WritePng(d / "ours.png", img);
  EXPECT_EQ(ReadFile(d / "ours.png"), ReadFile(d / "reference.png"));
}

TEST(WritePng, ACompressionLevelGivesImencodesBytesForThatLevel) {
  ScratchDir d;
  const cv::Mat img = Picture();
  for (int level : {0, 1, 3, 9}) {
    std::vector<uchar> bytes;
    ASSERT_TRUE(cv::imencode(".png", img, bytes, {cv::IMWRITE_PNG_COMPRESSION, level}));
    const fs::path file = d / ("level" + std::to_string(level) + ".png");
    WritePng(file, img, {level});
    EXPECT_EQ(ReadFile(file), std::string(bytes.begin(), bytes.end())) << level;
  }
  // OpenCV's default is not "level 1": it also changes the strategy, hence PngOptions's marker.
  WritePng(d / "default.png", img);
  EXPECT_NE(ReadFile(d / "default.png"), ReadFile(d / "level1.png"));
}

TEST(WritePng, SixteenBitGreyReadsBackExactly) {
  ScratchDir d;
  cv::Mat depth(4, 5, CV_16U);
  for (int i = 0; i < depth.rows * depth.cols; ++i) depth.at<uint16_t>(i) = static_cast<uint16_t>(i * 3001);
  WritePng(d / "depth.png", depth, {1});
  const cv::Mat back = cv::imread((d / "depth.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(back.type(), CV_16U);
  EXPECT_EQ(cv::countNonZero(back != depth), 0);
}

TEST(WritePng, CreatesTheFolderUnlessToldNot) {
  ScratchDir d;
  WritePng(d / "a" / "b" / "c.png", Picture());
  EXPECT_TRUE(fs::is_regular_file(d / "a" / "b" / "c.png"));
  EXPECT_THROW(WritePng(d / "x" / "c.png", Picture(), {PngOptions::kOpenCvDefault, /*create_folder=*/false}),
               std::runtime_error);
}

TEST(WritePng, ErrorsNameTheFile) {
  ScratchDir d;
  testing::WriteFile(d / "plain", "a file, not a folder");
  const fs::path bad = d / "plain" / "c.png";
  try {
    WritePng(bad, Picture());
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
  }
  try {
    WritePng(d / "empty.png", cv::Mat());
    FAIL() << "no error";
  } catch (const std::exception& e) {  // OpenCV may throw its own exception for an empty image
    SUCCEED() << e.what();
  }
}

}  // namespace
}  // namespace ratsim
