#include "cli/sequence.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli/dataset_import.h"
#include "cli/errors.h"

namespace ratsim {
namespace {

const std::set<std::string> kImageExtensions = {".png", ".jpg", ".jpeg", ".bmp", ".pgm",
                                                ".ppm", ".tif", ".tiff"};

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}


std::vector<std::string> Split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, sep)) {
    const auto b = field.find_first_not_of(" \t\r");
    const auto e = field.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? "" : field.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == sep) out.push_back("");
  return out;
}

std::uint32_t Be(const std::string& b, size_t at, int bytes) {
  std::uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v = v << 8 | static_cast<unsigned char>(b[at + i]);
  return v;
}
std::uint32_t Le(const std::string& b, size_t at, int bytes) {
  std::uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = v << 8 | static_cast<unsigned char>(b[at + i]);
  return v;
}

// Width and height an image declares in its header (PNG, JPEG, BMP, PGM/PPM/PBM, TIFF): the
// decoder allocates that much before it reads a pixel, so it is checked first. False for any
// other content or a header cut short.
bool DeclaredImageSize(const std::string& b, std::uint64_t* width, std::uint64_t* height) {
  const size_t n = b.size();
  if (n >= 24 && b.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0 && b.compare(12, 4, "IHDR") == 0) {
    *width = Be(b, 16, 4), *height = Be(b, 20, 4);
    return true;
  }
  if (n >= 26 && b.compare(0, 2, "BM") == 0) {
    if (Le(b, 14, 4) == 12) {  // OS/2 header: 16-bit sizes
      *width = Le(b, 18, 2), *height = Le(b, 20, 2);
    } else {  // a negative height is a top-down image
      *width = Le(b, 18, 4);
      *height = static_cast<std::uint64_t>(std::abs(std::int64_t{static_cast<std::int32_t>(Le(b, 22, 4))}));
    }
    return true;
  }
  if (n >= 3 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6') {
    // "P5 <width> <height> ...", with '#' comments to the end of their line.
    std::uint64_t v[2] = {0, 0};
    size_t at = 2;
    for (std::uint64_t& x : v) {
      while (at < n && (std::isspace(static_cast<unsigned char>(b[at])) || b[at] == '#')) {
        if (b[at] == '#') at = b.find('\n', at);
        if (at == std::string::npos) return false;
        ++at;
      }
      if (at >= n || !std::isdigit(static_cast<unsigned char>(b[at]))) return false;
      for (; at < n && std::isdigit(static_cast<unsigned char>(b[at])) && x < (1ull << 40); ++at) x = x * 10 + (b[at] - '0');
    }
    *width = v[0], *height = v[1];
    return true;
  }
  if (n >= 4 && static_cast<unsigned char>(b[0]) == 0xff && static_cast<unsigned char>(b[1]) == 0xd8) {
    // Segments up to a start of frame (SOFn: C0-CF but C4 DHT, C8 JPG, CC DAC).
    for (size_t at = 2; at + 4 <= n && static_cast<unsigned char>(b[at]) == 0xff;) {
      const unsigned marker = static_cast<unsigned char>(b[at + 1]);
      if (marker == 0xff) {
        ++at;  // fill byte
        continue;
      }
      if (marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc) {
        if (at + 9 > n) return false;
        *height = Be(b, at + 5, 2), *width = Be(b, at + 7, 2);
        return true;
      }
      at += 2 + Be(b, at + 2, 2);
    }
    return false;
  }
  if (n >= 8 && (b.compare(0, 4, std::string("II*\0", 4)) == 0 || b.compare(0, 4, std::string("MM\0*", 4)) == 0)) {
    // The first directory's ImageWidth (256) and ImageLength (257), SHORT or LONG.
    const bool le = b[0] == 'I';
    auto get = [&](size_t at, int bytes) { return le ? Le(b, at, bytes) : Be(b, at, bytes); };
    const size_t ifd = get(4, 4);
    if (ifd + 2 > n) return false;
    const size_t entries = get(ifd, 2);
    bool have_w = false, have_h = false;
    for (size_t i = 0; i < entries && ifd + 2 + 12 * (i + 1) <= n; ++i) {
      const size_t e = ifd + 2 + 12 * i;
      const unsigned tag = get(e, 2), type = get(e + 2, 2);
      const std::uint64_t value = type == 3 ? get(e + 8, 2) : get(e + 8, 4);
      if (tag == 256) *width = value, have_w = true;
      if (tag == 257) *height = value, have_h = true;
    }
    return have_w && have_h;
  }
  return false;
}

// Frames beyond this many pixels are refused before decoding (8192 x 8192).
constexpr std::uint64_t kMaxImagePixels = std::uint64_t{1} << 26;

}  // namespace

bool ParseNumber(const std::string& text, double* value) {
  if (text.empty()) return false;
  std::istringstream in(text);
  in.imbue(std::locale::classic());
  in >> *value;
  return in && in.peek() == std::char_traits<char>::eof() && std::isfinite(*value);
}

ImageSequence ImageSequence::Open(const fs::path& input, double rate_hz) {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) {
    throw InputError(fmt::format("--rate {}: must be a positive frame rate", rate_hz));
  }
  ImageSequence seq;
  seq.input_ = input;
  seq.rate_hz_ = rate_hz;
  std::error_code ec;
  if (!fs::exists(input, ec)) throw InputError(input.string() + ": no such file or folder");
  const std::string dataset = DetectDatasetFolder(input);
  if (!dataset.empty()) {
    DatasetListing listing = dataset == "tum_rgbd" ? ReadTumRgbdFolder(input)
                             : dataset == "kitti"  ? ReadKittiFolder(input)
                                                   : ReadEurocFolder(input);
    seq.format_ = listing.format;
    seq.files_ = std::move(listing.images);
    seq.timestamps_ = std::move(listing.timestamps_s);
    if (!listing.groundtruth.empty()) {
      seq.frame_truth_ = AssociateNearest(listing.groundtruth, seq.timestamps_, kDatasetTruthMaxGapS);
      seq.truth_file_ = listing.groundtruth_file;
    }
    seq.passes_ = std::move(listing.passes);
    seq.evaluation_ = listing.evaluation;
    seq.size_ = static_cast<int64_t>(seq.files_.size());
  } else if (fs::is_directory(input, ec)) {
    for (const auto& entry : fs::directory_iterator(input)) {
      if (entry.is_regular_file() && kImageExtensions.count(Lower(entry.path().extension().string()))) {
        seq.files_.push_back(entry.path());
      }
    }
    std::sort(seq.files_.begin(), seq.files_.end());
    if (seq.files_.empty()) {
      throw InputError(input.string() + ": folder holds no images (png, jpg, bmp, pgm, ppm, tif)");
    }
    // Decimal-timestamp names ("1305031102.175304.png") give the timestamps and the order (by
    // value: "9.5.png" before "10.0.png"); else frame / rate in name order.
    bool named = true;
    std::vector<std::pair<double, fs::path>> stamped;
    for (const auto& f : seq.files_) {
      double t;
      const std::string stem = f.stem().string();
      if (stem.find('.') == std::string::npos || !ParseNumber(stem, &t)) {
        named = false;
        break;
      }
      stamped.emplace_back(t, f);
    }
    if (named) {
      std::stable_sort(stamped.begin(), stamped.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
      for (size_t i = 0; i < stamped.size(); ++i) {
        seq.files_[i] = stamped[i].second;
        seq.timestamps_.push_back(stamped[i].first);
      }
    } else {
      seq.timestamps_.clear();
      for (size_t i = 0; i < seq.files_.size(); ++i) seq.timestamps_.push_back(i / rate_hz);
    }
    for (size_t i = 1; i < seq.timestamps_.size(); ++i) {
      if (!(seq.timestamps_[i] > seq.timestamps_[i - 1])) {
        throw InputError(seq.files_[i].string() + ": timestamp in the file name does not increase");
      }
    }
    // Zero-size files are caught before any work is done.
    for (const auto& f : seq.files_) {
      if (fs::file_size(f, ec) == 0) throw InputError(f.string() + ": empty file");
    }
    seq.size_ = static_cast<int64_t>(seq.files_.size());
  } else {
    if (fs::file_size(input, ec) == 0) throw InputError(input.string() + ": empty file");
    // FFmpeg only: the GStreamer backend prints its own errors for files it cannot open and
    // differs between machines. OpenCV's logging is silenced so a bad file gives our one line.
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    seq.format_ = "video";
    seq.video_ = std::make_shared<cv::VideoCapture>(input.string(), cv::CAP_FFMPEG);
    if (!seq.video_->isOpened()) {
      throw InputError(input.string() + ": not an image folder and not a readable video");
    }
    const double count = seq.video_->get(cv::CAP_PROP_FRAME_COUNT);
    seq.size_ = count > 0 ? static_cast<int64_t>(count) : -1;
    const double fps = seq.video_->get(cv::CAP_PROP_FPS);
    if (fps > 0 && std::isfinite(fps)) seq.rate_hz_ = fps;
  }
  return seq;
}

bool ImageSequence::Next(cv::Mat* image, double* timestamp_s, std::string* name) {
  if (video_) {
    if (!video_->read(*image) || image->empty()) return false;
    *timestamp_s = next_ / rate_hz_;
    *name = fmt::format("{}#{}", input_.filename().string(), next_);
  } else {
    if (next_ >= size_) return false;
    const fs::path& file = files_[next_];
    std::ifstream in(file, std::ios::binary);
    std::ostringstream buffer;
    buffer << in.rdbuf();
    const std::string bytes = buffer.str();
    std::uint64_t width = 0, height = 0;
    if (!in || !DeclaredImageSize(bytes, &width, &height)) {
      throw InputError(file.string() + ": cannot be read as an image (PNG, JPEG, BMP, PGM/PPM or TIFF)");
    }
    if (width > kMaxImagePixels || height > kMaxImagePixels || width * height > kMaxImagePixels) {
      throw InputError(fmt::format("{}: image is {}x{}, above the {} pixels a frame may have", file.string(),
                                   width, height, kMaxImagePixels));
    }
    *image = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data())),
                          cv::IMREAD_COLOR);
    if (image->empty()) throw InputError(file.string() + ": cannot be read as an image");
    *timestamp_s = timestamps_[next_];
    *name = file.filename().string();
  }
  if (next_ == 0) frame_size_ = image->size();
  if (image->size() != frame_size_) {
    throw InputError(fmt::format("{}: image is {}x{} but the sequence started at {}x{}",
                                 video_ ? *name : files_[next_].string(), image->cols, image->rows,
                                 frame_size_.width, frame_size_.height));
  }
  ++next_;
  return true;
}

std::vector<OdometryRow> ReadOdometryCsv(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) throw InputError(file.string() + ": empty file");
  const std::vector<std::string> want = {"timestamp_s", "translation_m", "rotation_rad"};
  if (Split(line, ',') != want) {
    throw InputError(file.string() +
                     ": line 1: header must be 'timestamp_s,translation_m,rotation_rad'");
  }
  std::vector<OdometryRow> rows;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const auto fields = Split(line, ',');
    if (fields.size() != 3) {
      throw InputError(fmt::format("{}: line {}: expected 3 fields, found {}", file.string(),
                                   line_no, fields.size()));
    }
    double v[3];
    for (int i = 0; i < 3; ++i) {
      if (!ParseNumber(fields[i], &v[i])) {
        throw InputError(fmt::format("{}: line {}: {} '{}' is not a finite number", file.string(),
                                     line_no, want[i], fields[i]));
      }
    }
    if (!rows.empty() && !(v[0] > rows.back().timestamp_s)) {
      throw InputError(fmt::format("{}: line {}: timestamp_s does not increase", file.string(), line_no));
    }
    rows.push_back({v[0], {v[1], v[2]}});
  }
  if (rows.empty()) throw InputError(file.string() + ": no odometry rows");
  return rows;
}

double PoseStamped::Yaw() const {
  return std::atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz));
}

std::vector<PoseStamped> ReadTumTrajectory(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot open");
  std::vector<PoseStamped> out;
  std::string line;
  int line_no = 0;
  static const char* kNames[] = {"timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  while (std::getline(in, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    std::vector<std::string> tokens;
    for (std::string t; fields >> t;) tokens.push_back(t);
    if (tokens.size() != 8) {
      throw InputError(fmt::format("{}: line {}: expected 8 values (timestamp tx ty tz qx qy qz qw), found {}",
                                   file.string(), line_no, tokens.size()));
    }
    double v[8];
    for (int i = 0; i < 8; ++i) {
      if (!ParseNumber(tokens[i], &v[i])) {
        throw InputError(fmt::format("{}: line {}: {} '{}' is not a finite number", file.string(),
                                     line_no, kNames[i], tokens[i]));
      }
    }
    const double qn = std::sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
    if (std::fabs(qn - 1) > 1e-3) {
      throw InputError(fmt::format("{}: line {}: quaternion norm {:.6f} is not 1", file.string(),
                                   line_no, qn));
    }
    if (!out.empty() && !(v[0] > out.back().timestamp_s)) {
      throw InputError(fmt::format("{}: line {}: timestamp does not increase", file.string(), line_no));
    }
    out.push_back({v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]});
  }
  if (out.empty()) throw InputError(file.string() + ": no poses");
  return out;
}

std::optional<PoseStamped> InterpolatePose(const std::vector<PoseStamped>& tr, double t,
                                           double max_gap_s) {
  if (tr.empty()) return std::nullopt;
  auto it = std::lower_bound(tr.begin(), tr.end(), t,
                             [](const PoseStamped& p, double v) { return p.timestamp_s < v; });
  if (it == tr.end()) {
    if (t - tr.back().timestamp_s > max_gap_s) return std::nullopt;
    return tr.back();
  }
  if (it == tr.begin() || it->timestamp_s == t) {
    if (it->timestamp_s - t > max_gap_s) return std::nullopt;
    return *it;
  }
  const PoseStamped& a = *(it - 1);
  const PoseStamped& b = *it;
  if (b.timestamp_s - a.timestamp_s > 2 * max_gap_s && t - a.timestamp_s > max_gap_s &&
      b.timestamp_s - t > max_gap_s) {
    return std::nullopt;
  }
  const double f = (t - a.timestamp_s) / (b.timestamp_s - a.timestamp_s);
  PoseStamped p = f < 0.5 ? a : b;  // orientation from the nearer sample
  p.timestamp_s = t;
  p.x = a.x + f * (b.x - a.x);
  p.y = a.y + f * (b.y - a.y);
  p.z = a.z + f * (b.z - a.z);
  return p;
}

}  // namespace ratsim
