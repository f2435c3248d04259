#include "datasets/sequence.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>

#include "datasets/dataset_import.h"
#include "datasets/rosbag_import.h"
#include "common/errors.h"
#include "common/image_header.h"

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

}  // namespace

bool ParseNumber(const std::string& text, double* value) {
  if (text.empty()) return false;
  std::istringstream in(text);
  in.imbue(std::locale::classic());
  in >> *value;
  return in && in.peek() == std::char_traits<char>::eof() && std::isfinite(*value);
}

// A bag's images, their times and the topics' odometry and truth; beside a ratsim export's
// data.bag, its timeline.csv and evaluation.json as for the other formats.
void ImageSequence::OpenBag(const fs::path& bag, const BagTopics& topics) {
  bag_ = std::make_shared<RosbagImages>(bag, topics);
  bag_file_ = bag;
  format_ = "rosbag";
  timestamps_ = bag_->timestamps_s();
  size_ = static_cast<int64_t>(bag_->size());
  topic_odometry_ = bag_->odometry();
  if (!topics.groundtruth.empty()) {
    frame_truth_ = AssociateNearest(bag_->groundtruth(), timestamps_, kDatasetTruthMaxGapS);
    truth_file_ = bag.string() + ":" + topics.groundtruth;
  }
  std::error_code ec;
  if (bag.filename() != "data.bag" || !fs::is_regular_file(bag.parent_path() / "timeline.csv", ec)) return;
  DatasetListing listing;
  listing.timestamps_s = timestamps_;
  ReadRatsimExtras(bag.parent_path(), &listing);
  // The exact times and the vehicle's pose the live run scored; a truth topic given overrides.
  if (!listing.export_times_s.empty()) timestamps_ = std::move(listing.export_times_s);
  if (topics.groundtruth.empty()) {
    export_truth_ = std::move(listing.export_truth);
    export_truth_file_ = listing.export_truth_file;
    export_lost_ = std::move(listing.export_lost);
  }
  passes_ = std::move(listing.passes);
  evaluation_ = listing.evaluation;
}

ImageSequence ImageSequence::Open(const fs::path& input, double rate_hz, const BagTopics& topics) {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) {
    throw InputError(fmt::format("--rate {}: must be a positive frame rate", rate_hz));
  }
  ImageSequence seq;
  seq.input_ = input;
  seq.rate_hz_ = rate_hz;
  std::error_code ec;
  if (!fs::exists(input, ec)) throw InputError(input.string() + ": no such file or folder");
  const std::string dataset = DetectDatasetFolder(input);
  const bool topic_given = !topics.image.empty() || !topics.odometry.empty() || !topics.groundtruth.empty();
  if (topic_given && dataset != "rosbag" && !LooksLikeRosbag(input)) {
    throw InputError(input.string() + ": --image-topic, --odometry-topic and --groundtruth-topic need a ROS bag");
  }
  if (dataset == "rosbag" || LooksLikeRosbag(input)) {
    seq.input_ = input;
    seq.OpenBag(dataset == "rosbag" ? input / "data.bag" : input, topics);
  } else if (!dataset.empty()) {
    DatasetListing listing = dataset == "tum_rgbd"        ? ReadTumRgbdFolder(input)
                             : dataset == "kitti"         ? ReadKittiFolder(input)
                             : dataset == "ratsim_folder" ? ReadRatsimFolder(input)
                                                          : ReadEurocFolder(input);
    seq.format_ = listing.format;
    seq.files_ = std::move(listing.images);
    seq.timestamps_ = std::move(listing.timestamps_s);
    if (!listing.groundtruth.empty()) {
      seq.frame_truth_ = AssociateNearest(listing.groundtruth, seq.timestamps_, kDatasetTruthMaxGapS);
      seq.truth_file_ = listing.groundtruth_file;
    }
    // A ratsim export's exact times (the format's may be rounded: TUM's 6 decimals, EuRoC's ns).
    if (!listing.export_times_s.empty()) seq.timestamps_ = std::move(listing.export_times_s);
    seq.export_truth_ = std::move(listing.export_truth);
    seq.export_truth_file_ = listing.export_truth_file;
    seq.export_lost_ = std::move(listing.export_lost);
    seq.passes_ = std::move(listing.passes);
    seq.evaluation_ = listing.evaluation;
    seq.size_ = static_cast<int64_t>(seq.files_.size());
    seq.CheckHeaders();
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
    seq.size_ = static_cast<int64_t>(seq.files_.size());
    seq.CheckHeaders();
  } else {
    if (fs::file_size(input, ec) == 0) throw InputError(input.string() + ": empty file");
    // FFmpeg only: the GStreamer backend prints its own errors for files it cannot open and
    // differs between machines. OpenCV's logging is silenced so a bad file gives our one line.
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    seq.format_ = "video";
    {
      const QuietStderr quiet;  // FFmpeg's own account of a file it cannot open
      seq.video_ = std::make_shared<cv::VideoCapture>(input.string(), cv::CAP_FFMPEG);
    }
    if (!seq.video_->isOpened()) {
      throw InputError(input.string() + ": not an image folder and not a readable video");
    }
    CheckImageSize(input, cv::Size(static_cast<int>(seq.video_->get(cv::CAP_PROP_FRAME_WIDTH)),
                                   static_cast<int>(seq.video_->get(cv::CAP_PROP_FRAME_HEIGHT))));
    const double count = seq.video_->get(cv::CAP_PROP_FRAME_COUNT);
    seq.size_ = count > 0 ? static_cast<int64_t>(count) : -1;
    const double fps = seq.video_->get(cv::CAP_PROP_FPS);
    if (fps > 0 && std::isfinite(fps)) seq.rate_hz_ = fps;
  }
  return seq;
}

void ImageSequence::CheckHeaders() const {
  // Empty and oversized files are caught before any work is done.
  std::error_code ec;
  for (const auto& f : files_) {
    if (fs::file_size(f, ec) == 0) throw InputError(f.string() + ": empty file");
    if (const auto size = ReadImageHeaderSize(f)) CheckImageSize(f, *size);
  }
}

bool ImageSequence::Next(cv::Mat* image, double* timestamp_s, std::string* name) {
  if (bag_) {
    if (next_ >= size_) return false;
    *image = bag_->Read(static_cast<size_t>(next_));
    CheckImageSize(bag_file_, image->size());
    *timestamp_s = timestamps_[next_];
    *name = bag_->Name(static_cast<size_t>(next_));
  } else if (video_) {
    bool got = false;
    {
      const QuietStderr quiet;
      got = video_->read(*image);
    }
    if (!got || image->empty()) return false;
    *timestamp_s = next_ / rate_hz_;
    *name = fmt::format("{}#{}", input_.filename().string(), next_);
  } else {
    if (next_ >= size_) return false;
    const fs::path& file = files_[next_];
    {
      const QuietStderr quiet;  // libpng's and libjpeg's own account of a damaged file
      *image = cv::imread(file.string(), cv::IMREAD_COLOR);
    }
    if (image->empty()) throw InputError(file.string() + ": cannot be read as an image");
    CheckImageSize(file, image->size());  // a format whose header was not read
    *timestamp_s = timestamps_[next_];
    *name = file.filename().string();
  }
  if (next_ == 0) frame_size_ = image->size();
  if (image->size() != frame_size_) {
    throw InputError(fmt::format("{}: image is {}x{} but the sequence started at {}x{}",
                                 bag_     ? bag_file_.string() + ": topic " + *name
                                 : video_ ? *name
                                          : files_[next_].string(),
                                 image->cols, image->rows,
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
