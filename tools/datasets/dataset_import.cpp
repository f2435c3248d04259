#include "datasets/dataset_import.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "datasets/optical_frames.h"
#include "common/errors.h"
#include "ratslam/io/params_json.h"

namespace ratsim {
namespace {


// Non-negative integer of at most 19 digits (EuRoC nanosecond timestamps).
bool ParseNanoseconds(const std::string& text, std::int64_t* value) {
  if (text.empty() || text.size() > 19 ||
      !std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); })) {
    return false;
  }
  if (text.size() == 19 && text > "9223372036854775807") return false;
  *value = std::stoll(text);
  return true;
}

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  const auto e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

std::vector<std::string> SplitComma(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) out.push_back(Trim(field));
  if (!line.empty() && Trim(line).back() == ',') out.push_back("");
  return out;
}

// RFC 4180 fields: double-quoted fields may hold commas and "" for a quote (how timeline.csv
// writes its event lists).
std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else if (c != '\r') {
      out.back() += c;
    }
  }
  return out;
}

// The image a list names: it must exist and hold something.
void CheckImage(const fs::path& list, int line_no, const fs::path& image, const std::string& as_written) {
  std::error_code ec;
  if (!fs::is_regular_file(image, ec)) {
    throw InputError(fmt::format("{}: line {}: {}: no such file", list.string(), line_no, as_written));
  }
  if (fs::file_size(image, ec) == 0) {
    throw InputError(fmt::format("{}: line {}: {}: empty file", list.string(), line_no, as_written));
  }
}

fs::path EurocRoot(const fs::path& folder) {
  std::error_code ec;
  if (fs::is_regular_file(folder / "mav0" / "cam0" / "data.csv", ec)) return folder / "mav0";
  return folder;
}

// timeline.csv's rows that have a primary image (the first `<camera>_image` column; empty when
// dropped): the file, exact time, lap and, in exports since the vehicle columns, the body's pose.
struct TimelineImages {
  std::vector<std::string> files;  // as written, relative to the export's root
  std::vector<int> line_numbers;
  std::vector<double> times_s;
  std::vector<int> laps;
  std::vector<PlanarPose> vehicle;  // empty when the timeline has no vehicle columns
  // Rows without a primary image, with the vehicle's pose (empty without the vehicle columns).
  std::vector<scenarios::LostFrame> lost;
};

TimelineImages ReadTimeline(const fs::path& timeline) {
  std::ifstream in(timeline);
  if (!in) throw InputError(timeline.string() + ": cannot open");
  TimelineImages out;
  std::string line;
  int line_no = 0;
  size_t columns = 0;
  constexpr size_t kTime = 1, kLap = 2, kPrimaryImage = 7;
  // vehicle_x_m, vehicle_y_m, vehicle_yaw_rad columns (npos: absent).
  std::array<size_t, 3> vehicle = {std::string::npos, std::string::npos, std::string::npos};
  const auto number = [&](const std::vector<std::string>& fields, size_t k) {
    double v;
    if (!ParseNumber(fields[k], &v)) {
      throw InputError(fmt::format("{}: line {}: field {} '{}' is not a finite number", timeline.string(), line_no,
                                   k + 1, fields[k]));
    }
    return v;
  };
  while (std::getline(in, line)) {
    ++line_no;
    const auto fields = SplitCsv(line);
    if (line_no == 1) {
      if (fields.size() <= kPrimaryImage || fields[0] != "frame" || fields[kTime] != "timestamp_s" ||
          fields[kLap] != "lap" || fields[kPrimaryImage].size() < 6 ||
          fields[kPrimaryImage].compare(fields[kPrimaryImage].size() - 6, 6, "_image") != 0) {
        throw InputError(timeline.string() + ": line 1: not a ratsim timeline header (frame,timestamp_s,lap,...)");
      }
      columns = fields.size();
      const char* names[3] = {"vehicle_x_m", "vehicle_y_m", "vehicle_yaw_rad"};
      for (size_t k = 0; k < fields.size(); ++k) {
        for (int j = 0; j < 3; ++j) if (fields[k] == names[j]) vehicle[j] = k;
      }
      continue;
    }
    if (Trim(line).empty()) continue;
    if (fields.size() != columns) {
      throw InputError(fmt::format("{}: line {}: expected {} fields, found {}", timeline.string(), line_no,
                                   columns, fields.size()));
    }
    double lap;
    if (!ParseNumber(fields[kLap], &lap) || lap < 0 || lap != std::floor(lap) || lap > 1e9) {
      throw InputError(fmt::format("{}: line {}: lap '{}' is not a whole number >= 0", timeline.string(), line_no,
                                   fields[kLap]));
    }
    const bool has_vehicle =
        std::none_of(vehicle.begin(), vehicle.end(), [](size_t k) { return k == std::string::npos; });
    if (fields[kPrimaryImage].empty()) {  // dropped: no image, but the live run knew where it was
      if (has_vehicle) {
        out.lost.push_back({static_cast<int64_t>(out.files.size()), number(fields, kTime),
                            scenarios::TruthPose{number(fields, vehicle[0]), number(fields, vehicle[1]),
                                                 number(fields, vehicle[2])},
                            static_cast<int>(lap), true});
      }
      continue;
    }
    const double t = number(fields, kTime);
    if (!out.times_s.empty() && !(t > out.times_s.back())) {
      throw InputError(fmt::format("{}: line {}: timestamp does not increase", timeline.string(), line_no));
    }
    out.files.push_back(fields[kPrimaryImage]);
    out.line_numbers.push_back(line_no);
    out.times_s.push_back(t);
    out.laps.push_back(static_cast<int>(lap));
    if (has_vehicle) {
      out.vehicle.push_back({number(fields, vehicle[0]), number(fields, vehicle[1]), number(fields, vehicle[2])});
    }
  }
  return out;
}

}  // namespace

// A ratsim export also holds timeline.csv and evaluation.json: the laps of the listed images, their
// exact times and the vehicle's pose (what the live run scored), and the rule it was scored by.
void ReadRatsimExtras(const fs::path& root, DatasetListing* out) {
  std::error_code ec;
  const fs::path timeline = root / "timeline.csv";
  if (fs::is_regular_file(timeline, ec)) {
    TimelineImages rows = ReadTimeline(timeline);
    if (rows.files.size() != out->timestamps_s.size()) {
      throw InputError(fmt::format("{}: {} rows with an image but the dataset lists {} images", timeline.string(),
                                   rows.files.size(), out->timestamps_s.size()));
    }
    out->passes = std::move(rows.laps);
    out->export_times_s = std::move(rows.times_s);
    out->export_truth = std::move(rows.vehicle);
    out->export_lost = std::move(rows.lost);
    if (!out->export_truth.empty()) out->export_truth_file = timeline;
  }
  const fs::path evaluation = root / "evaluation.json";
  if (fs::is_regular_file(evaluation, ec)) {
    try {
      out->evaluation = scenarios::EvaluationConfigFromJson(ratslam::ReadJsonFile(evaluation.string()), evaluation.string());
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
  }
}

std::string DetectDatasetFolder(const fs::path& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return "";
  if (fs::exists(folder / "rgb.txt", ec)) return "tum_rgbd";
  if (fs::is_regular_file(folder / "data.bag", ec)) return "rosbag";  // ratsim's rosbag export
  // ratsim's own folder export: timeline.csv beside vehicle.csv and camera.yaml.
  if (fs::is_regular_file(folder / "timeline.csv", ec) && fs::is_regular_file(folder / "vehicle.csv", ec) &&
      fs::is_regular_file(folder / "camera.yaml", ec)) {
    return "ratsim_folder";
  }
  if (fs::is_regular_file(folder / "times.txt", ec) && fs::is_directory(folder / "image_0", ec)) return "kitti";
  if (fs::is_directory(folder / "mav0", ec) || fs::is_regular_file(folder / "cam0" / "data.csv", ec)) {
    return "euroc";
  }
  return "";
}

DatasetListing ReadTumRgbdFolder(const fs::path& folder) {
  DatasetListing out;
  out.format = "tum_rgbd";
  const fs::path list = folder / "rgb.txt";
  std::ifstream in(list);
  if (!in) throw InputError(list.string() + ": cannot open");
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = Trim(line);
    if (t.empty() || t[0] == '#') continue;
    std::istringstream fields(t);
    std::vector<std::string> tokens;
    for (std::string s; fields >> s;) tokens.push_back(s);
    if (tokens.size() != 2) {
      throw InputError(fmt::format("{}: line {}: expected 2 values (timestamp filename), found {}", list.string(),
                                   line_no, tokens.size()));
    }
    double stamp;
    if (!ParseNumber(tokens[0], &stamp)) {
      throw InputError(fmt::format("{}: line {}: timestamp '{}' is not a finite number", list.string(), line_no,
                                   tokens[0]));
    }
    if (!out.timestamps_s.empty() && !(stamp > out.timestamps_s.back())) {
      throw InputError(fmt::format("{}: line {}: timestamp does not increase", list.string(), line_no));
    }
    CheckImage(list, line_no, folder / tokens[1], tokens[1]);
    out.images.push_back(folder / tokens[1]);
    out.timestamps_s.push_back(stamp);
  }
  if (out.images.empty()) throw InputError(list.string() + ": no images listed");

  // groundtruth.txt: the optical frame of the camera (x right, y down, z forward); replay wants
  // ratsim's camera axes (x forward, y left, z up), whose yaw is the viewing direction's heading.
  std::error_code ec;
  const fs::path gt = folder / "groundtruth.txt";
  if (fs::exists(gt, ec)) {
    out.groundtruth = ReadTumTrajectory(gt);
    out.groundtruth_file = gt;
    const geometry::Matrix3 optical_from_camera = dataset::CameraFromOptical().transpose();
    for (PoseStamped& p : out.groundtruth) {
      const geometry::Matrix3 R = geometry::Multiply(geometry::RotationFromQuaternion(geometry::Quaternion(p.qw, p.qx, p.qy, p.qz)), optical_from_camera);
      const geometry::Quaternion q = geometry::QuaternionFromRotation(R);
      p.qw = q.w(), p.qx = q.x(), p.qy = q.y(), p.qz = q.z();
    }
  }
  ReadRatsimExtras(folder, &out);
  return out;
}

DatasetListing ReadEurocFolder(const fs::path& folder) {
  DatasetListing out;
  out.format = "euroc";
  const fs::path root = EurocRoot(folder);
  const fs::path list = root / "cam0" / "data.csv";
  std::ifstream in(list);
  if (!in) throw InputError(list.string() + ": cannot open (an EuRoC folder holds mav0/cam0/data.csv)");
  std::string line;
  int line_no = 0;
  std::int64_t last_ns = -1;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = Trim(line);
    if (t.empty() || t[0] == '#') continue;
    const auto fields = SplitComma(t);
    if (fields.size() != 2) {
      throw InputError(fmt::format("{}: line {}: expected 2 fields (timestamp [ns],filename), found {}",
                                   list.string(), line_no, fields.size()));
    }
    std::int64_t ns;
    if (!ParseNanoseconds(fields[0], &ns)) {
      throw InputError(fmt::format("{}: line {}: timestamp '{}' is not an integer of nanoseconds", list.string(),
                                   line_no, fields[0]));
    }
    if (ns <= last_ns) throw InputError(fmt::format("{}: line {}: timestamp does not increase", list.string(), line_no));
    last_ns = ns;
    CheckImage(list, line_no, root / "cam0" / "data" / fields[1], "data/" + fields[1]);
    out.images.push_back(root / "cam0" / "data" / fields[1]);
    out.timestamps_s.push_back(static_cast<double>(ns) / 1e9);
  }
  if (out.images.empty()) throw InputError(list.string() + ": no images listed");
  // A ratsim export keeps its own files beside mav0/.
  ReadRatsimExtras(root.filename() == "mav0" ? root.parent_path() : root, &out);

  // state_groundtruth_estimate0: timestamp, p (3), q (w x y z), v (3), bw (3), ba (3).
  std::error_code ec;
  const fs::path gt = root / "state_groundtruth_estimate0" / "data.csv";
  if (!fs::exists(gt, ec)) return out;
  std::ifstream g(gt);
  if (!g) throw InputError(gt.string() + ": cannot open");
  static const char* kNames[] = {"p_x", "p_y", "p_z", "q_w", "q_x", "q_y", "q_z"};
  line_no = 0;
  last_ns = -1;
  while (std::getline(g, line)) {
    ++line_no;
    const std::string t = Trim(line);
    if (t.empty() || t[0] == '#') continue;
    const auto fields = SplitComma(t);
    if (fields.size() != 17) {
      throw InputError(fmt::format("{}: line {}: expected 17 fields (timestamp, p, q, v, bw, ba), found {}",
                                   gt.string(), line_no, fields.size()));
    }
    std::int64_t ns;
    if (!ParseNanoseconds(fields[0], &ns)) {
      throw InputError(fmt::format("{}: line {}: timestamp '{}' is not an integer of nanoseconds", gt.string(),
                                   line_no, fields[0]));
    }
    if (ns <= last_ns) throw InputError(fmt::format("{}: line {}: timestamp does not increase", gt.string(), line_no));
    last_ns = ns;
    double v[17];
    for (int i = 1; i < 17; ++i) {
      if (!ParseNumber(fields[i], &v[i])) {
        throw InputError(fmt::format("{}: line {}: {} '{}' is not a finite number", gt.string(), line_no,
                                     i <= 7 ? kNames[i - 1] : fmt::format("field {}", i + 1), fields[i]));
      }
    }
    const double qn = std::sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
    if (std::fabs(qn - 1) > 1e-3) {
      throw InputError(fmt::format("{}: line {}: quaternion norm {:.6f} is not 1", gt.string(), line_no, qn));
    }
    out.groundtruth.push_back({static_cast<double>(ns) / 1e9, v[1], v[2], v[3], v[5], v[6], v[7], v[4]});
  }
  if (out.groundtruth.empty()) throw InputError(gt.string() + ": no poses");
  out.groundtruth_file = gt;
  return out;
}

DatasetListing ReadKittiFolder(const fs::path& folder) {
  DatasetListing out;
  out.format = "kitti";
  // image_0/NNNNNN.png in name order, one per line of times.txt.
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder / "image_0", ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ".png") out.images.push_back(entry.path());
  }
  std::sort(out.images.begin(), out.images.end());
  if (out.images.empty()) throw InputError((folder / "image_0").string() + ": no PNG images");
  const fs::path times = folder / "times.txt";
  std::ifstream in(times);
  if (!in) throw InputError(times.string() + ": cannot open");
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = Trim(line);
    if (t.empty()) continue;
    double v;
    if (!ParseNumber(t, &v)) {
      throw InputError(fmt::format("{}: line {}: '{}' is not a finite number of seconds", times.string(), line_no, t));
    }
    if (!out.timestamps_s.empty() && v <= out.timestamps_s.back()) {
      throw InputError(fmt::format("{}: line {}: timestamp does not increase", times.string(), line_no));
    }
    out.timestamps_s.push_back(v);
  }
  if (out.timestamps_s.size() != out.images.size()) {
    throw InputError(fmt::format("{}: {} timestamps but image_0/ holds {} images", times.string(),
                                 out.timestamps_s.size(), out.images.size()));
  }
  for (size_t i = 0; i < out.images.size(); ++i) {
    if (fs::file_size(out.images[i], ec) == 0) throw InputError(out.images[i].string() + ": empty file");
  }

  // Poses: poses.txt beside the images (a ratsim export) or KITTI's own layout,
  // dataset/poses/NN.txt for dataset/sequences/NN/. Camera 0 in the frame of its first image,
  // optical axes; turned into ratsim's camera axes in that first camera's ratsim axes, so the
  // plane of the evaluation is the first camera's (level for a level camera).
  fs::path gt = folder / "poses.txt";
  if (!fs::exists(gt, ec)) {
    const fs::path seq = fs::weakly_canonical(folder, ec);
    gt = seq.parent_path().parent_path() / "poses" / (seq.filename().string() + ".txt");
  }
  if (!fs::exists(gt, ec)) {
    ReadRatsimExtras(folder, &out);
    return out;
  }
  std::ifstream g(gt);
  if (!g) throw InputError(gt.string() + ": cannot open");
  const geometry::Matrix3 C = dataset::CameraFromOptical();
  const geometry::Matrix3 Ct = C.transpose();
  line_no = 0;
  while (std::getline(g, line)) {
    ++line_no;
    const std::string t = Trim(line);
    if (t.empty()) continue;
    std::istringstream fields(t);
    std::vector<std::string> tokens;
    for (std::string tok; fields >> tok;) tokens.push_back(tok);
    if (tokens.size() != 12) {
      throw InputError(fmt::format("{}: line {}: expected 12 numbers (3x4 row-major), found {}", gt.string(), line_no,
                                   tokens.size()));
    }
    double v[12];
    for (int i = 0; i < 12; ++i) {
      if (!ParseNumber(tokens[i], &v[i])) {
        throw InputError(fmt::format("{}: line {}: field {} '{}' is not a finite number", gt.string(), line_no, i + 1,
                                     tokens[i]));
      }
    }
    const geometry::Matrix3 R{{v[0], v[1], v[2]}, {v[4], v[5], v[6]}, {v[8], v[9], v[10]}};
    const geometry::Matrix3 RRt = geometry::Multiply(R, geometry::Matrix3(R.transpose()));
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        if (std::fabs(RRt(r, c) - (r == c ? 1.0 : 0.0)) > 1e-3) {
          throw InputError(fmt::format("{}: line {}: the 3x3 part is not a rotation", gt.string(), line_no));
        }
      }
    }
    const geometry::Vector3 p = geometry::Multiply(C, geometry::Vector3{v[3], v[7], v[11]});
    const geometry::Quaternion q = geometry::QuaternionFromRotation(geometry::Multiply(geometry::Multiply(C, R), Ct));
    const size_t k = out.groundtruth.size();
    if (k >= out.timestamps_s.size()) {
      throw InputError(fmt::format("{}: line {}: more poses than the {} images", gt.string(), line_no,
                                   out.timestamps_s.size()));
    }
    out.groundtruth.push_back({out.timestamps_s[k], p[0], p[1], p[2], q.x(), q.y(), q.z(), q.w()});
  }
  if (out.groundtruth.size() != out.images.size()) {
    throw InputError(fmt::format("{}: {} poses but image_0/ holds {} images", gt.string(), out.groundtruth.size(),
                                 out.images.size()));
  }
  out.groundtruth_file = gt;
  ReadRatsimExtras(folder, &out);
  return out;
}

DatasetListing ReadRatsimFolder(const fs::path& folder) {
  DatasetListing out;
  out.format = "ratsim_folder";
  const fs::path timeline = folder / "timeline.csv";
  const TimelineImages rows = ReadTimeline(timeline);
  if (rows.files.empty()) throw InputError(timeline.string() + ": no frame has a primary image");
  for (size_t i = 0; i < rows.files.size(); ++i) {
    CheckImage(timeline, rows.line_numbers[i], folder / rows.files[i], rows.files[i]);
    out.images.push_back(folder / rows.files[i]);
  }
  out.timestamps_s = rows.times_s;
  ReadRatsimExtras(folder, &out);
  return out;
}

std::vector<std::optional<PoseStamped>> AssociateNearest(const std::vector<PoseStamped>& tr,
                                                         const std::vector<double>& timestamps_s,
                                                         double max_gap_s) {
  std::vector<std::optional<PoseStamped>> out;
  out.reserve(timestamps_s.size());
  for (double t : timestamps_s) {
    auto it = std::lower_bound(tr.begin(), tr.end(), t,
                               [](const PoseStamped& p, double v) { return p.timestamp_s < v; });
    const PoseStamped* best = nullptr;
    if (it != tr.end()) best = &*it;
    if (it != tr.begin() && (!best || t - (it - 1)->timestamp_s <= best->timestamp_s - t)) best = &*(it - 1);
    if (best && std::fabs(best->timestamp_s - t) <= max_gap_s) {
      out.push_back(*best);
    } else {
      out.push_back(std::nullopt);
    }
  }
  return out;
}

}  // namespace ratsim
