// Frame logs: every field back bit for bit, every damage to the file a clear error naming it,
// and a recorded simulation equal to the live one.
#include "ratsim/sim/frame_log.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "ratsim/sim/simulation.h"
#include "ratsim/worlds/world_catalog.h"

namespace ratsim::sim {
namespace {

namespace fs = std::filesystem;

// A fresh folder per test, removed at the end.
class Scratch {
 public:
  Scratch() {
    const auto* t = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("ratsim_frame_log_" + std::string(t->name()) + "_" +
                                        std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~Scratch() { fs::remove_all(dir_); }
  fs::path operator/(const std::string& s) const { return dir_ / s; }

 private:
  fs::path dir_;
};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
void Spill(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

// --- Bitwise comparison -----------------------------------------------------------------------

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void ExpectSameDoubles(const std::vector<double>& a, const std::vector<double>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(SameBits(a[i], b[i])) << what << " " << i;
}

void ExpectSameImage(const cv::Mat& a, const cv::Mat& b, const std::string& what) {
  EXPECT_EQ(a.rows, b.rows) << what;
  EXPECT_EQ(a.cols, b.cols) << what;
  EXPECT_EQ(a.type(), b.type()) << what;
  ASSERT_EQ(a.empty(), b.empty()) << what;
  if (a.empty() || a.size() != b.size() || a.type() != b.type()) return;
  for (int r = 0; r < a.rows; ++r) {
    ASSERT_EQ(std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()), 0) << what << " row " << r;
  }
}

void ExpectSameTruth(const TruthState& a, const TruthState& b, const std::string& what) {
  EXPECT_EQ(std::memcmp(&a, &b, sizeof(TruthState)), 0) << what;
}

void ExpectSameOdometry(const std::optional<OdometrySample>& a, const std::optional<OdometrySample>& b) {
  ASSERT_EQ(a.has_value(), b.has_value());
  if (!a) return;
  EXPECT_TRUE(SameBits(a->translation_m, b->translation_m));
  EXPECT_TRUE(SameBits(a->rotation_rad, b->rotation_rad));
}

void ExpectSameFrame(const SensorFrame& a, const SensorFrame& b) {
  const std::string at = "frame " + std::to_string(a.index);
  EXPECT_EQ(a.index, b.index);
  EXPECT_TRUE(SameBits(a.time_s, b.time_s)) << at;
  EXPECT_EQ(a.lap, b.lap) << at;
  EXPECT_TRUE(SameBits(a.route_distance_m, b.route_distance_m)) << at;
  ExpectSameTruth(a.vehicle, b.vehicle, at + " vehicle");
  ASSERT_EQ(a.cameras.size(), b.cameras.size()) << at;
  for (size_t i = 0; i < a.cameras.size(); ++i) {
    const std::string c = at + " camera " + a.cameras[i].name;
    EXPECT_EQ(a.cameras[i].name, b.cameras[i].name) << c;
    EXPECT_EQ(a.cameras[i].fault, b.cameras[i].fault) << c;
    ExpectSameImage(a.cameras[i].bgr, b.cameras[i].bgr, c + " bgr");
    ExpectSameImage(a.cameras[i].depth_m, b.cameras[i].depth_m, c + " depth");
    ExpectSameTruth(a.cameras[i].pose, b.cameras[i].pose, c + " pose");
  }
  ASSERT_EQ(a.ranges.size(), b.ranges.size()) << at;
  for (size_t i = 0; i < a.ranges.size(); ++i) {
    const RangeSample &x = a.ranges[i], &y = b.ranges[i];
    const std::string r = at + " " + x.name;
    EXPECT_EQ(x.name, y.name) << r;
    ExpectSameDoubles(x.angles_rad, y.angles_rad, r + " angles");
    ExpectSameDoubles(x.ranges_m, y.ranges_m, r + " ranges");
    EXPECT_EQ(x.no_return, y.no_return) << r;
    EXPECT_TRUE(SameBits(x.max_range_m, y.max_range_m)) << r;
    EXPECT_EQ(x.silent, y.silent) << r;
    ExpectSameTruth(x.pose, y.pose, r + " pose");
  }
  ExpectSameOdometry(a.odometry, b.odometry);
  ExpectSameOdometry(a.true_odometry, b.true_odometry);
  ASSERT_EQ(a.imu.size(), b.imu.size()) << at;
  for (size_t i = 0; i < a.imu.size(); ++i) {
    EXPECT_EQ(std::memcmp(&a.imu[i], &b.imu[i], sizeof(ImuSample)), 0) << at << " imu " << i;
  }
  EXPECT_EQ(a.lights_on, b.lights_on) << at;
  EXPECT_TRUE(SameBits(a.light_gain, b.light_gain)) << at;
  EXPECT_EQ(a.active_events, b.active_events) << at;
}

// --- Hand-made frames ---------------------------------------------------------------------------

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

StreamInfo HandInfo() {
  StreamInfo s;
  s.world = "hand.xml";
  s.vehicle = "diff_drive";
  s.seed = 0xfedcba9876543210ull;
  s.frame_rate_hz = 10;
  s.imu_rate_hz = 200;
  CameraInfo rgbd;
  rgbd.name = "kinect";
  rgbd.width_px = 12;
  rgbd.height_px = 9;
  rgbd.fx_px = rgbd.fy_px = 10.8;
  rgbd.cx_px = 5.5;
  rgbd.cy_px = 4;
  rgbd.fov_deg = 45;
  rgbd.depth = true;
  rgbd.depth_min_m = 0.5;
  rgbd.depth_max_m = 4.5;
  CameraInfo fish = rgbd;
  fish.name = "front";
  fish.model = "equidistant";
  fish.depth = false;
  fish.radio_link = true;
  s.cameras = {rgbd, fish};
  s.ranges = {{"laser", {-0.5, 0, 0.5}, 8}, {"sonar", {1.5, -1.5}, 5}};
  s.provenance = "frame_log_test";
  return s;
}

TruthState Truth(double k) {
  TruthState t;
  int i = 0;
  for (double* v : {&t.x_m, &t.y_m, &t.z_m, &t.qw, &t.qx, &t.qy, &t.qz, &t.vx_m_per_s, &t.vy_m_per_s, &t.vz_m_per_s, &t.wx_rad_per_s,
                    &t.wy_rad_per_s, &t.wz_rad_per_s}) {
    *v = k + 0.1 * i++;
  }
  t.qz = -0.0;
  t.wz_rad_per_s = 5e-324;  // denormal
  return t;
}

cv::Mat Colour(int seed, int w, int h) {
  cv::Mat m(h, w, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

// Frame i of a hand-made stream: every field set; odometry, faults, silence and IMU vary.
SensorFrame HandFrame(int i) {
  SensorFrame f;
  f.index = i;
  f.time_s = 0.1 * i + 1e-13;
  f.lap = i / 2;
  f.route_distance_m = 3.25 * i;
  f.vehicle = Truth(i);
  CameraSample rgbd;
  rgbd.name = "kinect";
  rgbd.fault = i == 1 ? FrameFault::kTearing : FrameFault::kNone;
  rgbd.bgr = Colour(i, 12, 9);
  rgbd.depth_m = cv::Mat(9, 12, CV_32F);
  for (int p = 0; p < 9 * 12; ++p) rgbd.depth_m.at<float>(p) = 0.5f + 0.037f * p * (i + 1);
  rgbd.depth_m.at<float>(0) = 0;  // no return
  rgbd.depth_m.at<float>(1) = std::numeric_limits<float>::infinity();
  rgbd.depth_m.at<float>(2) = std::numeric_limits<float>::quiet_NaN();
  rgbd.depth_m.at<float>(3) = -0.0f;
  rgbd.pose = Truth(10 + i);
  CameraSample fish;
  fish.name = "front";
  fish.pose = Truth(20 + i);
  if (i == 2) {
    fish.fault = FrameFault::kDropped;  // no image at all
  } else {
    fish.fault = i == 3 ? FrameFault::kSnow : FrameFault::kColourShift;
    // A view into a bigger image (not continuous): stored as its pixels.
    const cv::Mat big = Colour(100 + i, 20, 12);
    fish.bgr = big(cv::Rect(3, 2, 12, 9));
  }
  f.cameras = {rgbd, fish};
  RangeSample laser;
  laser.name = "laser";
  laser.angles_rad = {-0.5, 0, 0.5};  // as the stream info
  laser.ranges_m = {1.5, 8, kNaN};
  laser.no_return = {0, 1, 0};
  laser.max_range_m = 8;
  laser.pose = Truth(30 + i);
  RangeSample sonar;
  sonar.name = "sonar";
  sonar.angles_rad = {1.5, -1.5 + 1e-15 * i};  // frame 0 as the stream info, later ones not
  sonar.max_range_m = 5;
  sonar.silent = i % 2 == 1;
  if (!sonar.silent) {
    sonar.ranges_m = {kInf, -0.0};
    sonar.no_return = {1, 0};
  }
  sonar.pose = Truth(40 + i);
  f.ranges = {laser, sonar};
  if (i != 1) f.odometry = OdometrySample{0.12 * i, -0.03 * i};
  if (i != 3) f.true_odometry = OdometrySample{0.125 * i, -0.0};
  for (int k = 0; k < (i == 0 ? 0 : 20); ++k) {
    ImuSample s;
    s.time_s = 0.1 * (i - 1) + 0.005 * (k + 1);
    for (int a = 0; a < 3; ++a) {
      s.gyro_rad_per_s[a] = 0.01 * a + 1e-5 * k;
      s.accel_m_per_s2[a] = a == 2 ? 9.81 + 1e-3 * k : -0.02 * k;
      s.true_gyro_rad_per_s[a] = 0.01 * a;
      s.true_accel_m_per_s2[a] = a == 2 ? 9.81 : 0;
    }
    f.imu.push_back(s);
  }
  f.lights_on = i != 2;
  f.light_gain = i == 2 ? 0 : 0.75;
  if (i >= 2) f.active_events = {"lights_off", "frame_fault:snow", ""};
  return f;
}

constexpr int kHandFrames = 5;

// Writes the hand-made stream; the byte offsets after the header and after each frame.
std::vector<std::uint64_t> WriteHandLog(const fs::path& path, FrameLogOptions options = {}) {
  FrameLogWriter w(path, HandInfo(), R"({"purpose": "test", "n": 5})", options);
  std::vector<std::uint64_t> ends = {w.bytes_written()};
  for (int i = 0; i < kHandFrames; ++i) {
    w.Write(HandFrame(i));
    ends.push_back(w.bytes_written());
  }
  w.Close();
  return ends;
}

void ExpectSameInfo(const StreamInfo& a, const StreamInfo& b) {
  EXPECT_EQ(a.world, b.world);
  EXPECT_EQ(a.vehicle, b.vehicle);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.frame_rate_hz, b.frame_rate_hz);
  EXPECT_EQ(a.imu_rate_hz, b.imu_rate_hz);
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (size_t i = 0; i < a.cameras.size(); ++i) {
    const CameraInfo &x = a.cameras[i], &y = b.cameras[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.model, y.model);
    EXPECT_EQ(x.width_px, y.width_px);
    EXPECT_EQ(x.height_px, y.height_px);
    for (auto m : {&CameraInfo::fx_px, &CameraInfo::fy_px, &CameraInfo::cx_px, &CameraInfo::cy_px,
                   &CameraInfo::fov_deg, &CameraInfo::depth_min_m, &CameraInfo::depth_max_m}) {
      EXPECT_TRUE(SameBits(x.*m, y.*m));
    }
    EXPECT_EQ(x.depth, y.depth);
    EXPECT_EQ(x.radio_link, y.radio_link);
  }
  ASSERT_EQ(a.ranges.size(), b.ranges.size());
  for (size_t i = 0; i < a.ranges.size(); ++i) {
    EXPECT_EQ(a.ranges[i].name, b.ranges[i].name);
    ExpectSameDoubles(a.ranges[i].angles_rad, b.ranges[i].angles_rad, a.ranges[i].name);
    EXPECT_EQ(a.ranges[i].max_range_m, b.ranges[i].max_range_m);
  }
  EXPECT_EQ(a.provenance, b.provenance);
}

TEST(FrameLog, EveryFieldRoundTripsBitForBit) {
  Scratch dir;
  // Every coding for colour and depth: the reader takes whatever the writer chose.
  for (ImageCodec codec : {ImageCodec::kPng, ImageCodec::kZlib, ImageCodec::kPlanesZlib, ImageCodec::kRaw}) {
    FrameLogOptions o;
    o.colour_codec = o.depth_codec = codec;
    const fs::path path = dir / "hand.rsf";
    WriteHandLog(path, o);
    FrameLogReader r(path);
    EXPECT_EQ(r.version(), kFrameLogVersion);
    EXPECT_EQ(r.metadata(), R"({"purpose": "test", "n": 5})");
    ExpectSameInfo(r.info(), HandInfo());
    for (int i = 0; i < kHandFrames; ++i) {
      const std::optional<SensorFrame> f = r.Next();
      ASSERT_TRUE(f) << i;
      ExpectSameFrame(*f, HandFrame(i));
    }
    EXPECT_FALSE(r.Next());
    EXPECT_FALSE(r.Next());  // stays at the end
    EXPECT_EQ(r.frames_read(), kHandFrames);
  }
}

TEST(FrameLog, OtherImageTypesRoundTrip) {
  // Grey, 16-bit, 4-channel and double images, in case a camera ever delivers one.
  Scratch dir;
  StreamInfo info = HandInfo();
  info.cameras.resize(1);
  info.ranges.clear();
  std::vector<cv::Mat> images = {cv::Mat(5, 7, CV_8UC1), cv::Mat(5, 7, CV_16UC1),
                                 cv::Mat(5, 7, CV_8UC4), cv::Mat(5, 7, CV_64FC2),
                                 cv::Mat(0, 0, CV_32F)};
  cv::RNG rng(5);
  for (cv::Mat& m : images) {
    if (!m.empty()) rng.fill(m, cv::RNG::UNIFORM, 0, 200);
  }
  FrameLogWriter w(dir / "types.rsf", info, "{}");
  for (size_t i = 0; i < images.size(); ++i) {
    SensorFrame f;
    f.index = static_cast<std::int64_t>(i);
    CameraSample c;
    c.name = "kinect";
    c.bgr = images[i];
    c.depth_m = images[(i + 1) % images.size()];
    f.cameras = {c};
    w.Write(f);
  }
  w.Close();
  FrameLogReader r(dir / "types.rsf");
  for (size_t i = 0; i < images.size(); ++i) {
    const auto f = r.Next();
    ASSERT_TRUE(f);
    ExpectSameImage(f->cameras[0].bgr, images[i], "bgr " + std::to_string(i));
    ExpectSameImage(f->cameras[0].depth_m, images[(i + 1) % images.size()], "depth " + std::to_string(i));
  }
  EXPECT_FALSE(r.Next());
}

TEST(FrameLog, PartialUntilClosed) {
  Scratch dir;
  const fs::path path = dir / "run.rsf";
  {
    FrameLogWriter w(path, HandInfo(), "{}");
    w.Write(HandFrame(0));
    w.Write(HandFrame(1));
    EXPECT_EQ(w.partial_path(), dir / "run.rsf.partial");
    EXPECT_TRUE(fs::exists(w.partial_path()));
    EXPECT_FALSE(fs::exists(path));
    // Destroyed without Close(), as by an exception: nothing looks complete.
  }
  EXPECT_FALSE(fs::exists(path));
  // What was written is readable up to the missing end.
  FrameLogReader partial(dir / "run.rsf.partial");
  EXPECT_TRUE(partial.Next());
  EXPECT_TRUE(partial.Next());
  try {
    partial.Next();
    FAIL();
  } catch (const FrameLogError& e) {
    EXPECT_NE(std::string(e.what()).find("run.rsf.partial: truncated after frame 1"), std::string::npos)
        << e.what();
  }
  FrameLogWriter w(path, HandInfo(), "{}");
  w.Write(HandFrame(0));
  w.Close();
  w.Close();  // idempotent
  EXPECT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(dir / "run.rsf.partial"));
  EXPECT_EQ(w.frames_written(), 1);
  EXPECT_EQ(w.bytes_written(), fs::file_size(path));
  EXPECT_THROW(w.Write(HandFrame(1)), FrameLogError);
}

std::string ReadAllError(const fs::path& path) {
  try {
    FrameLogReader r(path);
    while (r.Next()) {
    }
  } catch (const FrameLogError& e) {
    return e.what();
  }
  return "";
}

TEST(FrameLog, TruncatedAnywhereIsAnErrorSayingWhere) {
  Scratch dir;
  const fs::path good = dir / "good.rsf";
  const std::vector<std::uint64_t> ends = WriteHandLog(good);
  const std::string bytes = Slurp(good);
  ASSERT_EQ(bytes.size(), ends.back() + 21);  // + the end record (9 + 8 + 4 bytes)
  EXPECT_EQ(ReadAllError(good), "");
  // Every length, shrinking one copy (rewriting a file each time is slow on some disks).
  const fs::path cut = dir / "cut.rsf";
  fs::copy_file(good, cut);
  for (size_t n = bytes.size(); n-- > 0;) {
    fs::resize_file(cut, n);
    const std::string e = ReadAllError(cut);
    ASSERT_NE(e.find(cut.string() + ": "), std::string::npos) << n << ": " << e;
    if (n < 8) {
      EXPECT_NE(e.find("bad magic"), std::string::npos) << n << ": " << e;
    } else if (n < ends[0]) {
      EXPECT_NE(e.find("truncated in the header"), std::string::npos) << n << ": " << e;
    } else {
      // Frames complete before the cut, and the message that says so.
      int complete = 0;
      while (complete < kHandFrames && ends[complete + 1] <= n) ++complete;
      const std::string expected = complete == 0 ? "truncated before the first frame"
                                                 : "truncated after frame " + std::to_string(complete - 1) + " (";
      EXPECT_NE(e.find(expected), std::string::npos) << n << ": " << e;
    }
  }
}

// Flips bit (at % 8) of byte `at` of `path` in place.
void FlipBit(const fs::path& path, size_t at) {
  std::FILE* f = std::fopen(path.c_str(), "r+b");
  ASSERT_TRUE(f);
  std::fseek(f, static_cast<long>(at), SEEK_SET);
  const int c = std::fgetc(f);
  std::fseek(f, static_cast<long>(at), SEEK_SET);
  std::fputc(c ^ (1 << (at % 8)), f);
  std::fclose(f);
}

TEST(FrameLog, AnyFlippedBitIsAnErrorNamingTheFrame) {
  Scratch dir;
  const fs::path bad = dir / "bad.rsf";
  const std::vector<std::uint64_t> ends = WriteHandLog(bad);
  const size_t size = fs::file_size(bad);
  for (size_t at = 0; at < size; ++at) {
    FlipBit(bad, at);
    const std::string e = ReadAllError(bad);
    FlipBit(bad, at);  // and back
    ASSERT_NE(e.find(bad.string() + ": "), std::string::npos) << at << ": '" << e << "'";
    if (at >= ends[0] && at < ends.back()) {
      int frame = 0;
      while (ends[frame + 1] <= at) ++frame;
      EXPECT_NE(e.find("frame " + std::to_string(frame) + ": "), std::string::npos) << at << ": " << e;
    }
  }
  EXPECT_EQ(ReadAllError(bad), "");
}

// The file with the payload of record `k` (0 = header) replaced, lengths and CRCs made right:
// the layout of docs/simulation.md, written out independently of the writer.
std::string ReplacePayload(const std::string& file, int k, const std::string& payload) {
  auto le32 = [](const std::string& s, size_t at) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= std::uint32_t(std::uint8_t(s[at + i])) << (8 * i);
    return v;
  };
  auto put32 = [](std::uint32_t v) {
    std::string s(4, '\0');
    for (int i = 0; i < 4; ++i) s[i] = char(v >> (8 * i));
    return s;
  };
  auto crc = [](const std::string& s) {
    return std::uint32_t(crc32(0L, reinterpret_cast<const Bytef*>(s.data()), uInt(s.size())));
  };
  size_t at = 12;  // magic and version
  for (int i = 0; i < k; ++i) at += 9 + le32(file, at + 1) + 4;
  const size_t old_size = le32(file, at + 1);
  std::string head = file.substr(at, 1) + put32(std::uint32_t(payload.size()));
  head += put32(crc(head));
  return file.substr(0, at) + head + payload + put32(crc(payload)) + file.substr(at + 9 + old_size + 4);
}

TEST(FrameLog, MalformedRecordsWithGoodCrcsAreErrors) {
  Scratch dir;
  WriteHandLog(dir / "good.rsf");
  const std::string good = Slurp(dir / "good.rsf");
  const size_t frame0 = 12 + 9 + [&] {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= std::uint32_t(std::uint8_t(good[13 + i])) << (8 * i);
    return v;
  }() + 4;
  const std::string payload0 = good.substr(frame0 + 9, good.size());
  // Frame 0 cut short inside its record; frame 1 as random bytes (counts that run past the end,
  // unknown codecs, ...): each an error for that frame, none a crash or a huge allocation.
  Spill(dir / "short.rsf", ReplacePayload(good, 1, payload0.substr(0, 300)));
  EXPECT_NE(ReadAllError(dir / "short.rsf").find("short.rsf: frame 0: malformed record"), std::string::npos)
      << ReadAllError(dir / "short.rsf");
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    std::string junk(1 + rng() % 400, '\0');
    for (char& c : junk) c = char(rng());
    Spill(dir / "junk.rsf", ReplacePayload(good, 2, junk));
    const std::string e = ReadAllError(dir / "junk.rsf");
    EXPECT_NE(e.find("junk.rsf: frame 1: malformed record"), std::string::npos) << trial << ": " << e;
  }
  // A header that does not parse, and an end record that counts wrong.
  Spill(dir / "header.rsf", ReplacePayload(good, 0, "\x05"));
  EXPECT_NE(ReadAllError(dir / "header.rsf").find("header.rsf: header: malformed record"), std::string::npos);
  Spill(dir / "count.rsf", ReplacePayload(good, 1 + kHandFrames, std::string("\x07\0\0\0\0\0\0\0", 8)));
  EXPECT_NE(ReadAllError(dir / "count.rsf").find("count.rsf: the end record counts 7 frames, the file holds 5"),
            std::string::npos)
      << ReadAllError(dir / "count.rsf");
}

// Found by fuzzing (tests/fuzz/frame_log_fuzz.cpp): a record length near the 1 GiB limit in a
// small file was allocated (and zeroed) before the read found the file too short. It is now a
// truncated file, said before anything is allocated.
TEST(FrameLog, ARecordLongerThanTheFileIsTruncationNotAnAllocation) {
  Scratch dir;
  WriteHandLog(dir / "good.rsf");
  std::string b = Slurp(dir / "good.rsf");
  const std::uint32_t length = (1u << 30) - 1;
  for (int i = 0; i < 4; ++i) b[13 + i] = char(length >> (8 * i));  // the header's length
  const std::uint32_t head_crc = std::uint32_t(crc32(0L, reinterpret_cast<const Bytef*>(b.data() + 12), 5));
  for (int i = 0; i < 4; ++i) b[17 + i] = char(head_crc >> (8 * i));
  Spill(dir / "long.rsf", b);
  rusage before{}, after{};
  getrusage(RUSAGE_SELF, &before);
  EXPECT_NE(ReadAllError(dir / "long.rsf").find("long.rsf: truncated in the header"), std::string::npos)
      << ReadAllError(dir / "long.rsf");
  getrusage(RUSAGE_SELF, &after);
  EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 256 * 1024) << "kB more at peak";
}

// Found by fuzzing (tests/fuzz/frame_log_fuzz.cpp): a PNG-coded image whose record claimed
// 16000 x 16000 pixels was allocated (768 MB) before the few bytes of PNG were decoded. A PNG's
// pixels, like zlib's, are now bounded by its bytes before anything is allocated.
TEST(FrameLog, APngImageLargerThanItsBytesCanHoldIsMalformed) {
  Scratch dir;
  WriteHandLog(dir / "good.rsf");  // colour images as PNG
  const std::string good = Slurp(dir / "good.rsf");
  const size_t frame0 = 12 + 9 + (std::uint8_t(good[13]) | std::uint8_t(good[14]) << 8) + 4;
  std::string payload = good.substr(frame0 + 9, good.size());
  payload = payload.substr(0, std::uint8_t(good[frame0 + 1]) | std::uint8_t(good[frame0 + 2]) << 8 |
                                  std::uint8_t(good[frame0 + 3]) << 16);
  // Frame 0's first image: after index, time, lap, distance, the vehicle's 16 doubles, the
  // camera count and the camera's name ("kinect") and fault come its rows and columns.
  const size_t rows_at = 4 * 8 + 16 * 8 + 4 + 4 + 6 + 1;
  ASSERT_EQ(payload.substr(rows_at - 7, 6), "kinect");
  const std::int32_t side = 16000;
  payload.replace(rows_at, 4, reinterpret_cast<const char*>(&side), 4);
  payload.replace(rows_at + 4, 4, reinterpret_cast<const char*>(&side), 4);
  Spill(dir / "big.rsf", ReplacePayload(good, 1, payload));
  rusage before{}, after{};
  getrusage(RUSAGE_SELF, &before);
  const std::string e = ReadAllError(dir / "big.rsf");
  getrusage(RUSAGE_SELF, &after);
  EXPECT_NE(e.find("big.rsf: frame 0: malformed record (an image of 16000 x 16000"), std::string::npos) << e;
  EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 256 * 1024) << "kB more at peak";
}

TEST(FrameLog, ForeignFilesAndNewerVersionsAreRefused) {
  Scratch dir;
  Spill(dir / "image.png", "\x89PNG\r\n\x1a\n and then some");
  EXPECT_NE(ReadAllError(dir / "image.png").find("image.png: not a ratsim frame log (bad magic)"), std::string::npos);
  EXPECT_NE(ReadAllError(dir / "missing.rsf").find("missing.rsf: cannot open"), std::string::npos);
  WriteHandLog(dir / "v1.rsf");
  std::string b = Slurp(dir / "v1.rsf");
  b[8] = 2;  // version, little-endian after the 8-byte magic
  Spill(dir / "v2.rsf", b);
  EXPECT_NE(ReadAllError(dir / "v2.rsf").find("v2.rsf: format version 2 is newer than this reader (1)"),
            std::string::npos)
      << ReadAllError(dir / "v2.rsf");
  // Bytes after the end record: not the file the writer closed.
  Spill(dir / "tail.rsf", Slurp(dir / "v1.rsf") + "x");
  EXPECT_NE(ReadAllError(dir / "tail.rsf").find("tail.rsf: data after the end record"), std::string::npos);
}

TEST(FrameLog, FramesMustMatchTheStreamInfo) {
  Scratch dir;
  FrameLogWriter w(dir / "x.rsf", HandInfo(), "{}");
  SensorFrame f = HandFrame(0);
  f.cameras.pop_back();
  EXPECT_THROW(w.Write(f), FrameLogError);
  f = HandFrame(0);
  f.ranges[1].name = "radar";
  try {
    w.Write(f);
    FAIL();
  } catch (const FrameLogError& e) {
    EXPECT_NE(std::string(e.what()).find("'radar' where the stream has 'sonar'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(FrameLogWriter(dir / "no_such_dir" / "x.rsf", HandInfo(), "{}"), FrameLogError);
}

// --- A recorded simulation --------------------------------------------------------------------

TEST(FrameLog, RecordedLabRunReadsBackAsLive) {
  Scratch dir;
  SimulationConfig c;
  c.world_mjcf = worlds::WorldMjcf("lab", 3, dir / "assets");
  c.world_name = "lab.xml";
  const worlds::WorldRoute route = worlds::WorldRouteOf("lab");
  c.route = route.waypoints;
  c.route_options = route.options;
  c.variation = route.variation;
  c.seed = 3;
  c.vehicle = VehicleKind::kDiffDrive;
  c.frame_rate_hz = 10;
  c.frame_interval_jitter = 0.1;
  CameraSpec kinect;
  kinect.name = "kinect";
  kinect.width_px = 160;
  kinect.height_px = 120;
  kinect.fovy_deg = 43;
  kinect.depth = true;
  c.cameras = {kinect};
  GeomGroups proxies{};
  proxies[4] = true;  // the lab's collision boxes, as the live runs use
  c.laser = LaserConfig{};
  c.laser->hit_groups = proxies;
  c.sonar = SonarConfig{};
  c.sonar->hit_groups = proxies;
  c.imu_rate_hz = 100;
  Event dark;
  dark.kind = EventKind::kLightsOff;
  dark.start = 0.55;
  dark.end = 0.85;
  Event snow;
  snow.kind = EventKind::kFrameFault;
  snow.start = 0.25;
  snow.end = 0.45;
  snow.value = 1;
  snow.target = "snow";
  Event silent;
  silent.kind = EventKind::kSilent;
  silent.start = 0.95;
  silent.end = 1.15;
  silent.target = "sonar";
  c.events = {dark, snow, silent};
  Simulation sim(c);
  std::vector<SensorFrame> live;
  {
    FrameLogWriter w(dir / "lab.rsf", sim.stream_info(), R"({"world": "lab", "seed": 3})");
    for (int i = 0; i < 14; ++i) {
      live.push_back(sim.Next());
      w.Write(live.back());
    }
    w.Close();
  }
  FrameLogReader r(dir / "lab.rsf");
  ExpectSameInfo(r.info(), sim.stream_info());
  bool dark_seen = false, snow_seen = false, silent_seen = false;
  for (const SensorFrame& f : live) {
    const auto back = r.Next();
    ASSERT_TRUE(back);
    ExpectSameFrame(*back, f);
    dark_seen |= !f.lights_on;
    snow_seen |= f.cameras[0].fault == FrameFault::kSnow;
    silent_seen |= f.ranges[1].silent;
  }
  EXPECT_FALSE(r.Next());
  EXPECT_TRUE(dark_seen && snow_seen && silent_seen);
  EXPECT_FALSE(live.back().imu.empty());
}

}  // namespace
}  // namespace ratsim::sim
