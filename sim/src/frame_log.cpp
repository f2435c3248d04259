#include "ratsim/sim/frame_log.h"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include <opencv2/imgcodecs.hpp>

namespace ratsim::sim {
namespace {

// Images are copied to and from the file as they lie in memory.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "frame logs store little-endian data");

constexpr char kMagic[8] = {'R', 'A', 'T', 'S', 'I', 'M', 'F', 'L'};
constexpr std::uint32_t kMaxRecordBytes = 1u << 30;  // far above any frame; guards allocations
constexpr char kHeader = 'H', kFrame = 'F', kEnd = 'E';
constexpr int kRecordHead = 9;  // type, length, CRC of both

std::uint32_t Crc(const std::uint8_t* p, size_t n) {
  return static_cast<std::uint32_t>(crc32(0L, p, static_cast<uInt>(n)));
}

void PutLe32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint32_t GetLe32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
         std::uint32_t{p[3]} << 24;
}

// --- Encoding ---------------------------------------------------------------------------------

class Out {
 public:
  explicit Out(std::vector<std::uint8_t>* buffer) : b_(buffer) { b_->clear(); }
  void U8(std::uint8_t v) { b_->push_back(v); }
  void U32(std::uint32_t v) {
    std::uint8_t p[4];
    PutLe32(p, v);
    Bytes(p, 4);
  }
  void U64(std::uint64_t v) {
    U32(static_cast<std::uint32_t>(v));
    U32(static_cast<std::uint32_t>(v >> 32));
  }
  void I32(std::int32_t v) { U32(static_cast<std::uint32_t>(v)); }
  void I64(std::int64_t v) { U64(static_cast<std::uint64_t>(v)); }
  void F64(double v) {  // the bits, so every value (NaN payloads, -0, inf) comes back
    std::uint64_t u;
    std::memcpy(&u, &v, 8);
    U64(u);
  }
  void Bool(bool v) { U8(v ? 1 : 0); }
  void Count(size_t n) {
    if (n > 0xffffffffu) throw std::length_error("more than 2^32 - 1 elements");
    U32(static_cast<std::uint32_t>(n));
  }
  void Str(const std::string& s) {
    Count(s.size());
    Bytes(s.data(), s.size());
  }
  void F64s(const std::vector<double>& v) {
    Count(v.size());
    for (double d : v) F64(d);
  }
  void U8s(const std::vector<std::uint8_t>& v) {
    Count(v.size());
    Bytes(v.data(), v.size());
  }
  void Bytes(const void* p, size_t n) {
    const auto* c = static_cast<const std::uint8_t*>(p);
    b_->insert(b_->end(), c, c + n);
  }
  // The Euler angles are written for readers of older versions; Reader ignores them.
  void Truth(const TruthState& t) {
    const geometry::EulerZyx e = t.Euler();
    for (double v : {t.x_m, t.y_m, t.z_m, e.roll_rad, e.pitch_rad, e.yaw_rad, t.qw, t.qx, t.qy,
                     t.qz, t.vx_m_per_s, t.vy_m_per_s, t.vz_m_per_s, t.wx_rad_per_s,
                     t.wy_rad_per_s, t.wz_rad_per_s}) {
      F64(v);
    }
  }
  void Vec3(const std::array<double, 3>& v) {
    for (double d : v) F64(d);
  }

 private:
  std::vector<std::uint8_t>* b_;
};

std::vector<std::uint8_t> Deflate(const std::uint8_t* p, size_t n, int level) {
  uLongf size = compressBound(static_cast<uLong>(n));
  std::vector<std::uint8_t> z(size);
  if (compress2(z.data(), &size, p, static_cast<uLong>(n), level) != Z_OK) {
    throw std::runtime_error("zlib could not compress an image");
  }
  z.resize(size);
  return z;
}

// Byte k of every element goes to plane k: the high bytes of float depths repeat from pixel to
// pixel, which zlib then finds (about a fifth smaller than the raw floats on lab depth).
void ToPlanes(const std::uint8_t* p, size_t elements, size_t element_bytes, std::uint8_t* out) {
  if (element_bytes == 4) {  // float depth: one pass with four outputs
    std::uint8_t *o0 = out, *o1 = out + elements, *o2 = out + 2 * elements, *o3 = out + 3 * elements;
    for (size_t i = 0; i < elements; ++i) {
      o0[i] = p[4 * i];
      o1[i] = p[4 * i + 1];
      o2[i] = p[4 * i + 2];
      o3[i] = p[4 * i + 3];
    }
    return;
  }
  for (size_t i = 0; i < elements; ++i) {
    for (size_t k = 0; k < element_bytes; ++k) out[k * elements + i] = p[i * element_bytes + k];
  }
}
void FromPlanes(const std::uint8_t* p, size_t elements, size_t element_bytes, std::uint8_t* out) {
  if (element_bytes == 4) {
    const std::uint8_t *p0 = p, *p1 = p + elements, *p2 = p + 2 * elements, *p3 = p + 3 * elements;
    for (size_t i = 0; i < elements; ++i) {
      out[4 * i] = p0[i];
      out[4 * i + 1] = p1[i];
      out[4 * i + 2] = p2[i];
      out[4 * i + 3] = p3[i];
    }
    return;
  }
  for (size_t i = 0; i < elements; ++i) {
    for (size_t k = 0; k < element_bytes; ++k) out[i * element_bytes + k] = p[k * elements + i];
  }
}

bool PngCan(const cv::Mat& m) {
  const int c = m.channels();
  return (m.depth() == CV_8U || m.depth() == CV_16U) && (c == 1 || c == 3 || c == 4);
}

void PutImage(Out& o, const cv::Mat& image, const FrameLogOptions& options) {
  if (image.dims > 2 || image.channels() > 4) {
    throw std::invalid_argument("an image with more than two dimensions or four channels");
  }
  const cv::Mat m = image.isContinuous() ? image : image.clone();
  o.I32(m.rows);
  o.I32(m.cols);
  o.I32(m.type());
  const size_t bytes = m.total() * m.elemSize();
  ImageCodec codec = m.depth() == CV_8U ? options.colour_codec : options.depth_codec;
  if (bytes == 0) codec = ImageCodec::kRaw;
  if (codec == ImageCodec::kPng && !PngCan(m)) codec = ImageCodec::kZlib;
  std::vector<std::uint8_t> coded;
  const std::uint8_t* data = m.data;
  size_t size = bytes;
  switch (codec) {
    case ImageCodec::kRaw: break;
    case ImageCodec::kZlib:
      coded = Deflate(m.data, bytes, options.zlib_level);
      break;
    case ImageCodec::kPlanesZlib: {
      std::vector<std::uint8_t> planes(bytes);
      ToPlanes(m.data, m.total() * m.channels(), m.elemSize1(), planes.data());
      coded = Deflate(planes.data(), bytes, options.zlib_level);
      break;
    }
    case ImageCodec::kPng:
      if (!cv::imencode(".png", m, coded,
                        {cv::IMWRITE_PNG_COMPRESSION, options.png_level, cv::IMWRITE_PNG_STRATEGY,
                         options.png_strategy})) {
        throw std::runtime_error("PNG encoding failed");
      }
      break;
    default:
      throw std::invalid_argument("unknown image codec " + std::to_string(int(codec)));
  }
  if (codec != ImageCodec::kRaw) {
    data = coded.data();
    size = coded.size();
  }
  o.U8(static_cast<std::uint8_t>(codec));
  o.Count(size);
  o.Bytes(data, size);
}

void PutInfo(Out& o, const StreamInfo& s) {
  o.Str(s.world);
  o.Str(s.vehicle);
  o.U64(s.seed);
  o.F64(s.frame_rate_hz);
  o.F64(s.imu_rate_hz);
  o.Count(s.cameras.size());
  for (const CameraInfo& c : s.cameras) {
    o.Str(c.name);
    o.Str(c.model);
    o.I32(c.width_px);
    o.I32(c.height_px);
    for (double v : {c.fx_px, c.fy_px, c.cx_px, c.cy_px, c.fov_deg}) o.F64(v);
    o.Bool(c.depth);
    o.F64(c.depth_min_m);
    o.F64(c.depth_max_m);
    o.Bool(c.radio_link);
  }
  o.Count(s.ranges.size());
  for (const RangeInfo& r : s.ranges) {
    o.Str(r.name);
    o.F64s(r.angles_rad);
    o.F64(r.max_range_m);
  }
  o.Str(s.provenance);
}

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * 8) == 0);
}

void PutFrame(Out& o, const SensorFrame& f, const StreamInfo& info, const FrameLogOptions& opt) {
  o.I64(f.index);
  o.F64(f.time_s);
  o.I64(f.lap);
  o.F64(f.route_distance_m);
  o.Truth(f.vehicle);
  o.Count(f.cameras.size());
  for (const CameraSample& c : f.cameras) {
    o.Str(c.name);
    o.U8(static_cast<std::uint8_t>(c.fault));
    PutImage(o, c.bgr, opt);
    PutImage(o, c.depth_m, opt);
    o.Truth(c.pose);
  }
  o.Count(f.ranges.size());
  for (size_t i = 0; i < f.ranges.size(); ++i) {
    const RangeSample& r = f.ranges[i];
    o.Str(r.name);
    // Beam angles rarely change: 1 = the stream info's, bit for bit; 0 = listed here.
    const bool as_info = SameBits(r.angles_rad, info.ranges[i].angles_rad);
    o.U8(as_info ? 1 : 0);
    if (!as_info) o.F64s(r.angles_rad);
    o.F64s(r.ranges_m);
    o.U8s(r.no_return);
    o.F64(r.max_range_m);
    o.Bool(r.silent);
    o.Truth(r.pose);
  }
  for (const auto* odo : {&f.odometry, &f.true_odometry}) {
    o.Bool(odo->has_value());
    if (*odo) {
      o.F64((*odo)->translation_m);
      o.F64((*odo)->rotation_rad);
    }
  }
  o.Count(f.imu.size());
  for (const ImuSample& s : f.imu) {
    o.F64(s.time_s);
    o.Vec3(s.gyro_rad_per_s);
    o.Vec3(s.accel_m_per_s2);
    o.Vec3(s.true_gyro_rad_per_s);
    o.Vec3(s.true_accel_m_per_s2);
  }
  o.Bool(f.lights_on);
  o.F64(f.light_gain);
  o.Count(f.active_events.size());
  for (const std::string& e : f.active_events) o.Str(e);
}

// --- Decoding ---------------------------------------------------------------------------------

// A record that passed its CRC but does not parse (a writer of another version or a bug).
struct Malformed : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class In {
 public:
  explicit In(const std::vector<std::uint8_t>& b) : p_(b.data()), end_(b.data() + b.size()) {}
  const std::uint8_t* Take(size_t n) {
    if (n > static_cast<size_t>(end_ - p_)) throw Malformed("it ends early");
    const std::uint8_t* r = p_;
    p_ += n;
    return r;
  }
  std::uint8_t U8() { return *Take(1); }
  std::uint32_t U32() { return GetLe32(Take(4)); }
  std::uint64_t U64() {
    const std::uint64_t lo = U32();
    return lo | std::uint64_t{U32()} << 32;
  }
  std::int32_t I32() { return static_cast<std::int32_t>(U32()); }
  std::int64_t I64() { return static_cast<std::int64_t>(U64()); }
  double F64() {
    const std::uint64_t u = U64();
    double v;
    std::memcpy(&v, &u, 8);
    return v;
  }
  bool Bool() {
    const std::uint8_t v = U8();
    if (v > 1) throw Malformed("a flag of value " + std::to_string(v));
    return v == 1;
  }
  // An element count, checked against what is left so that no count allocates beyond the record.
  size_t Count(size_t element_bytes) {
    const size_t n = U32();
    if (element_bytes > 0 && n > static_cast<size_t>(end_ - p_) / element_bytes) {
      throw Malformed("a count of " + std::to_string(n) + " runs past its end");
    }
    return n;
  }
  std::string Str() {
    const size_t n = Count(1);
    const auto* p = Take(n);
    return std::string(reinterpret_cast<const char*>(p), n);
  }
  std::vector<double> F64s() {
    std::vector<double> v(Count(8));
    for (double& d : v) d = F64();
    return v;
  }
  std::vector<std::uint8_t> U8s() {
    const size_t n = Count(1);
    const auto* p = Take(n);
    return std::vector<std::uint8_t>(p, p + n);
  }
  TruthState Truth() {
    TruthState t;
    double euler[3];  // derived from the quaternion: read and ignored
    for (double* v : {&t.x_m, &t.y_m, &t.z_m, &euler[0], &euler[1], &euler[2], &t.qw, &t.qx,
                      &t.qy, &t.qz, &t.vx_m_per_s, &t.vy_m_per_s, &t.vz_m_per_s, &t.wx_rad_per_s,
                      &t.wy_rad_per_s, &t.wz_rad_per_s}) {
      *v = F64();
    }
    return t;
  }
  std::array<double, 3> Vec3() { return {F64(), F64(), F64()}; }
  bool AtEnd() const { return p_ == end_; }

 private:
  const std::uint8_t* p_;
  const std::uint8_t* end_;
};

void Inflate(const std::uint8_t* p, size_t n, std::uint8_t* out, size_t expected) {
  uLongf size = static_cast<uLongf>(expected);
  if (uncompress(out, &size, p, static_cast<uLong>(n)) != Z_OK || size != expected) {
    throw Malformed("an image does not decompress to its size");
  }
}

// Whether `p` starts as a PNG of rows x cols: the signature, then the IHDR chunk with width and
// height big-endian.
bool PngSizeIs(const std::uint8_t* p, size_t n, std::int32_t rows, std::int32_t cols) {
  static const std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  auto be32 = [&](size_t at) {
    return std::uint32_t{p[at]} << 24 | std::uint32_t{p[at + 1]} << 16 |
           std::uint32_t{p[at + 2]} << 8 | std::uint32_t{p[at + 3]};
  };
  return n >= 24 && std::memcmp(p, kSignature, 8) == 0 && std::memcmp(p + 12, "IHDR", 4) == 0 &&
         be32(16) == static_cast<std::uint32_t>(cols) && be32(20) == static_cast<std::uint32_t>(rows);
}

cv::Mat GetImage(In& in) {
  const std::int32_t rows = in.I32(), cols = in.I32(), type = in.I32();
  const auto codec = static_cast<ImageCodec>(in.U8());
  const size_t n = in.Count(1);
  const std::uint8_t* data = in.Take(n);
  if (rows < 0 || cols < 0 || type < 0 || type > CV_MAKETYPE(CV_16F, 4)) {
    throw Malformed("an image of " + std::to_string(rows) + " x " + std::to_string(cols) +
                    ", type " + std::to_string(type));
  }
  if (rows == 0 || cols == 0) {
    if (n != 0) throw Malformed("an empty image with data");
    return rows == 0 && cols == 0 && type == 0 ? cv::Mat() : cv::Mat(rows, cols, type);
  }
  const double size = static_cast<double>(rows) * cols * CV_ELEM_SIZE(type);
  // Checked before allocating: raw data has the image's size, zlib (PNG's too) expands at most
  // ~1032 : 1.
  if (size > kMaxRecordBytes || (codec == ImageCodec::kRaw && size != n) ||
      (codec != ImageCodec::kRaw && size > 1032.0 * n + 64)) {
    throw Malformed("an image of " + std::to_string(rows) + " x " + std::to_string(cols) +
                    ", type " + std::to_string(type) + " in " + std::to_string(n) + " bytes");
  }
  cv::Mat m(rows, cols, type);
  const size_t bytes = m.total() * m.elemSize();
  switch (codec) {
    case ImageCodec::kRaw:
      std::memcpy(m.data, data, bytes);
      break;
    case ImageCodec::kZlib:
      Inflate(data, n, m.data, bytes);
      break;
    case ImageCodec::kPlanesZlib: {
      std::vector<std::uint8_t> planes(bytes);
      Inflate(data, n, planes.data(), bytes);
      FromPlanes(planes.data(), m.total() * m.channels(), m.elemSize1(), m.data);
      break;
    }
    case ImageCodec::kPng: {
      // The decoder allocates what the PNG's own header says: that must be the record's size.
      if (!PngSizeIs(data, n, rows, cols)) {
        throw Malformed("a PNG image that does not decode to its size and type");
      }
      const cv::Mat buffer(1, static_cast<int>(n), CV_8U, const_cast<std::uint8_t*>(data));
      m = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
      if (m.rows != rows || m.cols != cols || m.type() != type) {
        throw Malformed("a PNG image that does not decode to its size and type");
      }
      break;
    }
    default:
      throw Malformed("image codec " + std::to_string(int(codec)));
  }
  return m;
}

StreamInfo GetInfo(In& in) {
  StreamInfo s;
  s.world = in.Str();
  s.vehicle = in.Str();
  s.seed = in.U64();
  s.frame_rate_hz = in.F64();
  s.imu_rate_hz = in.F64();
  s.cameras.resize(in.Count(1));
  for (CameraInfo& c : s.cameras) {
    c.name = in.Str();
    c.model = in.Str();
    c.width_px = in.I32();
    c.height_px = in.I32();
    for (double* v : {&c.fx_px, &c.fy_px, &c.cx_px, &c.cy_px, &c.fov_deg}) *v = in.F64();
    c.depth = in.Bool();
    c.depth_min_m = in.F64();
    c.depth_max_m = in.F64();
    c.radio_link = in.Bool();
  }
  s.ranges.resize(in.Count(1));
  for (RangeInfo& r : s.ranges) {
    r.name = in.Str();
    r.angles_rad = in.F64s();
    r.max_range_m = in.F64();
  }
  s.provenance = in.Str();
  return s;
}

SensorFrame GetFrame(In& in, const StreamInfo& info) {
  SensorFrame f;
  f.index = in.I64();
  f.time_s = in.F64();
  f.lap = static_cast<long>(in.I64());
  f.route_distance_m = in.F64();
  f.vehicle = in.Truth();
  f.cameras.resize(in.Count(1));
  for (CameraSample& c : f.cameras) {
    c.name = in.Str();
    const std::uint8_t fault = in.U8();
    if (fault > static_cast<std::uint8_t>(FrameFault::kSnow)) {
      throw Malformed("frame fault " + std::to_string(fault));
    }
    c.fault = static_cast<FrameFault>(fault);
    c.bgr = GetImage(in);
    c.depth_m = GetImage(in);
    c.pose = in.Truth();
  }
  f.ranges.resize(in.Count(1));
  for (size_t i = 0; i < f.ranges.size(); ++i) {
    RangeSample& r = f.ranges[i];
    r.name = in.Str();
    const std::uint8_t mode = in.U8();
    if (mode == 1) {
      if (i >= info.ranges.size()) throw Malformed("range sensor " + std::to_string(i) + " not in the stream info");
      r.angles_rad = info.ranges[i].angles_rad;
    } else if (mode == 0) {
      r.angles_rad = in.F64s();
    } else {
      throw Malformed("beam angle mode " + std::to_string(mode));
    }
    r.ranges_m = in.F64s();
    r.no_return = in.U8s();
    r.max_range_m = in.F64();
    r.silent = in.Bool();
    r.pose = in.Truth();
  }
  for (auto* odo : {&f.odometry, &f.true_odometry}) {
    if (in.Bool()) {
      OdometrySample o;
      o.translation_m = in.F64();
      o.rotation_rad = in.F64();
      *odo = o;
    }
  }
  f.imu.resize(in.Count(8 * 13));
  for (ImuSample& s : f.imu) {
    s.time_s = in.F64();
    s.gyro_rad_per_s = in.Vec3();
    s.accel_m_per_s2 = in.Vec3();
    s.true_gyro_rad_per_s = in.Vec3();
    s.true_accel_m_per_s2 = in.Vec3();
  }
  f.lights_on = in.Bool();
  f.light_gain = in.F64();
  f.active_events.resize(in.Count(4));
  for (std::string& e : f.active_events) e = in.Str();
  return f;
}

}  // namespace

// --- Writer -----------------------------------------------------------------------------------

FrameLogWriter::FrameLogWriter(std::filesystem::path path, StreamInfo info,
                               std::string metadata_json, FrameLogOptions options)
    : path_(std::move(path)), info_(std::move(info)), options_(options) {
  const std::filesystem::path partial = partial_path();
  file_ = std::fopen(partial.c_str(), "wb");
  if (!file_) {
    throw FrameLogError(partial.string() + ": cannot create (" + std::strerror(errno) + ")");
  }
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
  try {
    std::uint8_t version[4];
    PutLe32(version, kFrameLogVersion);
    if (std::fwrite(kMagic, 1, 8, file_) != 8 || std::fwrite(version, 1, 4, file_) != 4) {
      throw FrameLogError(partial.string() + ": write failed (" + std::strerror(errno) + ")");
    }
    bytes_ = 12;
    Out o(&payload_);
    PutInfo(o, info_);
    o.Str(metadata_json);
    WriteRecord(kHeader, payload_);
  } catch (...) {
    std::fclose(file_);
    file_ = nullptr;
    throw;
  }
}

FrameLogWriter::~FrameLogWriter() {
  if (file_) std::fclose(file_);  // not renamed: the file stays .partial
}

std::filesystem::path FrameLogWriter::partial_path() const {
  std::filesystem::path p = path_;
  p += ".partial";
  return p;
}

void FrameLogWriter::WriteRecord(char type, const std::vector<std::uint8_t>& payload) {
  if (payload.size() > kMaxRecordBytes) {
    throw FrameLogError(partial_path().string() + ": a record of " +
                        std::to_string(payload.size()) + " bytes is above the 1 GiB limit");
  }
  std::uint8_t head[kRecordHead];
  head[0] = static_cast<std::uint8_t>(type);
  PutLe32(head + 1, static_cast<std::uint32_t>(payload.size()));
  PutLe32(head + 5, Crc(head, 5));
  std::uint8_t crc[4];
  PutLe32(crc, Crc(payload.data(), payload.size()));
  if (std::fwrite(head, 1, kRecordHead, file_) != kRecordHead ||
      std::fwrite(payload.data(), 1, payload.size(), file_) != payload.size() ||
      std::fwrite(crc, 1, 4, file_) != 4) {
    throw FrameLogError(partial_path().string() + ": write failed (" + std::strerror(errno) + ")");
  }
  bytes_ += kRecordHead + payload.size() + 4;
}

void FrameLogWriter::Write(const SensorFrame& frame) {
  const std::string where = path_.string() + ": frame " + std::to_string(frames_) + ": ";
  if (!file_) throw FrameLogError(where + "the log is closed");
  // The reader relies on the stream info for the sensors' order (and beam angles).
  auto check = [&](const char* kind, size_t n, size_t expected, auto name_of, auto info_name) {
    if (n != expected) {
      throw FrameLogError(where + std::to_string(n) + " " + kind + " where the stream has " +
                          std::to_string(expected));
    }
    for (size_t i = 0; i < n; ++i) {
      if (name_of(i) != info_name(i)) {
        throw FrameLogError(where + kind + " " + std::to_string(i) + " is '" + name_of(i) +
                            "' where the stream has '" + info_name(i) + "'");
      }
    }
  };
  check("cameras", frame.cameras.size(), info_.cameras.size(),
        [&](size_t i) { return frame.cameras[i].name; }, [&](size_t i) { return info_.cameras[i].name; });
  check("range sensors", frame.ranges.size(), info_.ranges.size(),
        [&](size_t i) { return frame.ranges[i].name; }, [&](size_t i) { return info_.ranges[i].name; });
  try {
    Out o(&payload_);
    PutFrame(o, frame, info_, options_);
  } catch (const FrameLogError&) {
    throw;
  } catch (const std::exception& e) {
    throw FrameLogError(where + e.what());
  }
  WriteRecord(kFrame, payload_);
  ++frames_;
}

void FrameLogWriter::Close() {
  if (closed_) return;
  closed_ = true;
  Out o(&payload_);
  o.U64(static_cast<std::uint64_t>(frames_));
  WriteRecord(kEnd, payload_);
  const bool flushed = std::fflush(file_) == 0;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed) {
    throw FrameLogError(partial_path().string() + ": write failed (" + std::strerror(errno) + ")");
  }
  std::error_code ec;
  std::filesystem::rename(partial_path(), path_, ec);
  if (ec) {
    throw FrameLogError(partial_path().string() + ": cannot rename to " + path_.string() + " (" +
                        ec.message() + ")");
  }
}

// --- Reader -----------------------------------------------------------------------------------

FrameLogReader::FrameLogReader(std::filesystem::path path) : path_(std::move(path)) {
  file_ = std::fopen(path_.c_str(), "rb");
  if (!file_) Fail(std::string("cannot open (") + std::strerror(errno) + ")");
  std::error_code ec;
  size_ = std::filesystem::file_size(path_, ec);
  if (ec) {
    std::fclose(file_);
    file_ = nullptr;
    Fail("cannot open (" + ec.message() + ")");
  }
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
  char magic[8];
  std::uint8_t version[4];
  if (std::fread(magic, 1, 8, file_) != 8 || std::memcmp(magic, kMagic, 8) != 0) {
    std::fclose(file_);
    file_ = nullptr;
    Fail("not a ratsim frame log (bad magic)");
  }
  try {
    if (std::fread(version, 1, 4, file_) != 4) Fail("truncated in the header");
    version_ = GetLe32(version);
    if (version_ == 0) Fail("format version 0 does not exist");
    if (version_ > kFrameLogVersion) {
      Fail("format version " + std::to_string(version_) + " is newer than this reader (" +
           std::to_string(kFrameLogVersion) + ")");
    }
    char type = 0;
    if (!ReadRecord(&type, "header")) Fail("truncated in the header");
    if (type != kHeader) Fail("the first record is not the header");
    In in(payload_);
    try {
      info_ = GetInfo(in);
      metadata_ = in.Str();
      if (!in.AtEnd()) throw Malformed("bytes left over");
    } catch (const Malformed& e) {
      Fail(std::string("header: malformed record (") + e.what() + ")");
    }
  } catch (...) {
    std::fclose(file_);
    file_ = nullptr;
    throw;
  }
}

FrameLogReader::~FrameLogReader() {
  if (file_) std::fclose(file_);
}

void FrameLogReader::Fail(const std::string& message) const {
  throw FrameLogError(path_.string() + ": " + message);
}

std::string FrameLogReader::Truncated() const {
  if (frames_ == 0) return "truncated before the first frame (no end record)";
  return "truncated after frame " + std::to_string(frames_ - 1) + " (" + std::to_string(frames_) +
         " complete frames, no end record)";
}

bool FrameLogReader::ReadRecord(char* type, const std::string& what) {
  const bool header = what == "header";
  std::uint8_t head[kRecordHead];
  const size_t got = std::fread(head, 1, kRecordHead, file_);
  if (got == 0 && std::feof(file_)) return false;
  if (std::ferror(file_)) Fail(std::string("read failed (") + std::strerror(errno) + ")");
  if (got < kRecordHead) Fail(header ? "truncated in the header" : Truncated());
  if (Crc(head, 5) != GetLe32(head + 5)) Fail(what + ": corrupt record header (CRC mismatch)");
  *type = static_cast<char>(head[0]);
  const std::string name = *type == kEnd ? "end record" : what;
  const std::uint32_t length = GetLe32(head + 1);
  if (length > kMaxRecordBytes) Fail(name + ": record of " + std::to_string(length) + " bytes");
  // A length beyond the end of the file is a cut file: said before allocating it.
  const long at = std::ftell(file_);
  if (at < 0 || std::uint64_t{length} + 4 > size_ - std::min<std::uint64_t>(size_, at)) {
    Fail(header ? "truncated in the header" : Truncated());
  }
  payload_.resize(length);
  std::uint8_t crc[4];
  if (std::fread(payload_.data(), 1, length, file_) != length || std::fread(crc, 1, 4, file_) != 4) {
    if (std::ferror(file_)) Fail(std::string("read failed (") + std::strerror(errno) + ")");
    Fail(header ? "truncated in the header" : Truncated());
  }
  if (Crc(payload_.data(), length) != GetLe32(crc)) Fail(name + ": CRC mismatch (corrupt data)");
  return true;
}

std::optional<SensorFrame> FrameLogReader::Next() {
  if (ended_) return std::nullopt;
  const std::string what = "frame " + std::to_string(frames_);
  char type = 0;
  if (!ReadRecord(&type, what)) Fail(Truncated());
  In in(payload_);
  if (type == kEnd) {
    std::uint64_t count = 0;
    try {
      count = in.U64();
      if (!in.AtEnd()) throw Malformed("bytes left over");
    } catch (const Malformed& e) {
      Fail(std::string("end record: malformed (") + e.what() + ")");
    }
    if (count != static_cast<std::uint64_t>(frames_)) {
      Fail("the end record counts " + std::to_string(count) + " frames, the file holds " +
           std::to_string(frames_));
    }
    if (std::fgetc(file_) != EOF) Fail("data after the end record");
    ended_ = true;
    return std::nullopt;
  }
  if (type != kFrame) Fail(what + ": unknown record type " + std::to_string(int(type)));
  try {
    SensorFrame f = GetFrame(in, info_);
    if (!in.AtEnd()) throw Malformed("bytes left over");
    ++frames_;
    return f;
  } catch (const Malformed& e) {
    Fail(what + ": malformed record (" + e.what() + ")");
  } catch (const cv::Exception& e) {
    Fail(what + ": malformed record (" + e.what() + ")");
  }
}

}  // namespace ratsim::sim
