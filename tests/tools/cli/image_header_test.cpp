#include "common/image_header.h"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>

#include <opencv2/imgcodecs.hpp>

#include "common/errors.h"
#include "datasets/sequence.h"
#include "test_util.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;

TEST(ImageHeader, ReadsTheSizeOfEveryFormatReplayTakes) {
  ScratchDir d;
  const cv::Mat colour(23, 37, CV_8UC3, cv::Scalar(10, 20, 30));
  const cv::Mat grey(23, 37, CV_8U, cv::Scalar(99));
  for (const char* name : {"a.png", "a.jpg", "a.jpeg", "a.bmp", "a.ppm", "a.tif", "a.tiff"}) {
    ASSERT_TRUE(cv::imwrite((d / name).string(), colour)) << name;
    EXPECT_EQ(ReadImageHeaderSize(d / name), cv::Size(37, 23)) << name;
  }
  for (const char* name : {"g.png", "g.jpg", "g.pgm", "g.tif", "g.bmp"}) {
    ASSERT_TRUE(cv::imwrite((d / name).string(), grey)) << name;
    EXPECT_EQ(ReadImageHeaderSize(d / name), cv::Size(37, 23)) << name;
  }
  // A PNM header with a comment, and files that are no image at all.
  testing::WriteFile(d / "c.pgm", "P5\n# made by hand\n640 480\n255\n");
  EXPECT_EQ(ReadImageHeaderSize(d / "c.pgm"), cv::Size(640, 480));
  testing::WriteFile(d / "text.png", "not an image");
  EXPECT_EQ(ReadImageHeaderSize(d / "text.png"), std::nullopt);
  testing::WriteFile(d / "cut.jpg", "\xFF\xD8\xFF\xE0\x00");
  EXPECT_EQ(ReadImageHeaderSize(d / "cut.jpg"), std::nullopt);
  EXPECT_EQ(ReadImageHeaderSize(d / "missing.png"), std::nullopt);
}

// A PNG whose header claims 40000 x 40000 pixels (4.8 GB decoded) is refused before decoding.
TEST(ImageHeader, HugeImageIsRefusedBeforeItIsDecoded) {
  ScratchDir d;
  fs::create_directories(d / "img");
  ASSERT_TRUE(cv::imwrite((d / "img" / "000000.png").string(), cv::Mat(2, 2, CV_8UC3, cv::Scalar(1, 2, 3))));
  std::string png = testing::ReadFile(d / "img" / "000000.png");
  for (int k : {16, 20}) {  // IHDR width and height, big-endian: 40000 = 0x9C40
    png[k] = 0, png[k + 1] = 0, png[k + 2] = '\x9C', png[k + 3] = '\x40';
  }
  testing::WriteFile(d / "img" / "000000.png", png);
  try {
    ImageSequence::Open(d / "img", 10);
    FAIL() << "a 40000 x 40000 image was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("image is 40000x40000, larger than ratsim reads"), std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(CheckImageSize("x.png", cv::Size(kMaxImageSidePx, kMaxImagePixels / kMaxImageSidePx)));
  EXPECT_THROW(CheckImageSize("x.png", cv::Size(kMaxImageSidePx + 1, 1)), InputError);
  EXPECT_THROW(CheckImageSize("x.png", cv::Size(kMaxImageSidePx, kMaxImageSidePx)), InputError);
}

// libpng prints "libpng error: ..." itself before OpenCV gives up; ratsim's one line is all the
// user sees.
TEST(ImageHeader, DamagedImageGivesOneLineOnStderr) {
  ScratchDir d;
  testing::WriteSlidingSequence(d / "img", 3, 3);
  const std::string good = testing::ReadFile(d / "img" / "000002.png");
  testing::WriteFile(d / "img" / "000002.png", good.substr(0, good.size() / 3));
  const std::string err = (d / "err.txt").string();
  const std::string cmd = std::string(RATSIM_EXE) + " replay " + (d / "img").string() + " --quiet --out " +
                          (d / "run").string() + " > /dev/null 2> " + err;
  const int status = std::system(cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string text = testing::ReadFile(err);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  EXPECT_NE(text.find("000002.png: cannot be read as an image"), std::string::npos) << text;
  // A file that is no video: FFmpeg's complaint stays quiet too.
  testing::WriteFile(d / "clip.mp4", "not a video at all");
  const std::string cmd2 = std::string(RATSIM_EXE) + " replay " + (d / "clip.mp4").string() + " --quiet --out " +
                           (d / "run2").string() + " > /dev/null 2> " + err;
  EXPECT_EQ(WEXITSTATUS(std::system(cmd2.c_str())), 2);
  const std::string text2 = testing::ReadFile(err);
  EXPECT_EQ(std::count(text2.begin(), text2.end(), '\n'), 1) << text2;
}

}  // namespace
}  // namespace ratsim
