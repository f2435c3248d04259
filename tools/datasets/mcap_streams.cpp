#include "datasets/mcap_streams.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/errors.h"

namespace ratsim::mcap {
namespace {

using nlohmann::json;

// ---- JSON schemas: the field names of Foxglove's well-known schemas -------------------------

json Obj(std::initializer_list<std::pair<const char*, json>> props, const char* title = nullptr) {
  json o = {{"type", "object"}, {"properties", json::object()}};
  if (title) o["title"] = title;
  for (const auto& [k, v] : props) o["properties"][k] = v;
  return o;
}
json Number() { return {{"type", "number"}}; }
json Integer() { return {{"type", "integer"}, {"minimum", 0}}; }
json String() { return {{"type", "string"}}; }
json Bool() { return {{"type", "boolean"}}; }
json Bytes() { return {{"type", "string"}, {"contentEncoding", "base64"}}; }
json Array(json items) { return {{"type", "array"}, {"items", std::move(items)}}; }
json TimeSchema(const char* title = "time") { return Obj({{"sec", Integer()}, {"nsec", Integer()}}, title); }
json Vector3Schema() { return Obj({{"x", Number()}, {"y", Number()}, {"z", Number()}}, "foxglove.Vector3"); }
json QuaternionSchema() {
  return Obj({{"x", Number()}, {"y", Number()}, {"z", Number()}, {"w", Number()}}, "foxglove.Quaternion");
}
json PoseSchema() { return Obj({{"position", Vector3Schema()}, {"orientation", QuaternionSchema()}}, "foxglove.Pose"); }
json ColorSchema() { return Obj({{"r", Number()}, {"g", Number()}, {"b", Number()}, {"a", Number()}}, "foxglove.Color"); }
json Enum(const char* title, std::initializer_list<std::pair<const char*, int>> values) {
  json one = json::array();
  for (const auto& [name, v] : values) one.push_back({{"title", name}, {"const", v}});
  return {{"title", title}, {"oneOf", one}};
}

json FrameTransformSchema() {
  return Obj({{"timestamp", TimeSchema()}, {"parent_frame_id", String()}, {"child_frame_id", String()},
              {"translation", Vector3Schema()}, {"rotation", QuaternionSchema()}},
             "foxglove.FrameTransform");
}

json SceneEntitySchema() {
  const json sphere_or_cube = Obj({{"pose", PoseSchema()}, {"size", Vector3Schema()}, {"color", ColorSchema()}});
  const json line = Obj({{"type", Enum("foxglove.LineType", {{"LINE_STRIP", 0}, {"LINE_LOOP", 1}, {"LINE_LIST", 2}})},
                         {"pose", PoseSchema()}, {"thickness", Number()}, {"scale_invariant", Bool()},
                         {"points", Array(Obj({{"x", Number()}, {"y", Number()}, {"z", Number()}}, "foxglove.Point3"))},
                         {"color", ColorSchema()}, {"colors", Array(ColorSchema())}, {"indices", Array(Integer())}},
                        "foxglove.LinePrimitive");
  json spheres = sphere_or_cube, cubes = sphere_or_cube;
  spheres["title"] = "foxglove.SpherePrimitive";
  cubes["title"] = "foxglove.CubePrimitive";
  return Obj({{"timestamp", TimeSchema()}, {"frame_id", String()}, {"id", String()},
              {"lifetime", TimeSchema("duration")}, {"frame_locked", Bool()},
              {"metadata", Array(Obj({{"key", String()}, {"value", String()}}, "foxglove.KeyValuePair"))},
              {"spheres", Array(spheres)}, {"cubes", Array(cubes)}, {"lines", Array(line)}},
             "foxglove.SceneEntity");
}

json SchemaJson(const std::string& name) {
  const json t = TimeSchema();
  const json xyz = Obj({{"x", Number()}, {"y", Number()}, {"z", Number()}});
  if (name == "foxglove.CompressedImage") {
    return Obj({{"timestamp", t}, {"frame_id", String()}, {"data", Bytes()}, {"format", String()}});
  }
  if (name == "foxglove.RawImage") {
    return Obj({{"timestamp", t}, {"frame_id", String()}, {"width", Integer()}, {"height", Integer()},
                {"encoding", String()}, {"step", Integer()}, {"data", Bytes()}});
  }
  if (name == "foxglove.LaserScan") {
    return Obj({{"timestamp", t}, {"frame_id", String()}, {"pose", PoseSchema()}, {"start_angle", Number()},
                {"end_angle", Number()}, {"ranges", Array(Number())}, {"intensities", Array(Number())}});
  }
  if (name == "foxglove.FrameTransforms") return Obj({{"transforms", Array(FrameTransformSchema())}});
  if (name == "foxglove.PoseInFrame") return Obj({{"timestamp", t}, {"frame_id", String()}, {"pose", PoseSchema()}});
  if (name == "foxglove.Log") {
    return Obj({{"timestamp", t},
                {"level", Enum("foxglove.LogLevel", {{"UNKNOWN", 0}, {"DEBUG", 1}, {"INFO", 2}, {"WARNING", 3},
                                                     {"ERROR", 4}, {"FATAL", 5}})},
                {"message", String()}, {"name", String()}, {"file", String()}, {"line", Integer()}});
  }
  if (name == "foxglove.SceneUpdate") {
    const json deletion = Obj({{"timestamp", t}, {"type", Enum("foxglove.SceneEntityDeletionType", {{"MATCHING_ID", 0}, {"ALL", 1}})},
                               {"id", String()}}, "foxglove.SceneEntityDeletion");
    return Obj({{"deletions", Array(deletion)}, {"entities", Array(SceneEntitySchema())}});
  }
  // ratsim's own: Foxglove has no well-known IMU, odometry or place-decision schema.
  if (name == "ratsim.Imu") {
    return Obj({{"timestamp", t}, {"frame_id", String()}, {"angular_velocity_rad_per_s", xyz},
                {"linear_acceleration_m_per_s2", xyz}, {"true_angular_velocity_rad_per_s", xyz},
                {"true_linear_acceleration_m_per_s2", xyz}});
  }
  if (name == "ratsim.Odometry") {
    return Obj({{"timestamp", t}, {"frame_id", String()}, {"translation_m", Number()}, {"rotation_rad", Number()},
                {"true_translation_m", Number()}, {"true_rotation_rad", Number()}});
  }
  if (name == "ratsim.PlaceDecision") {
    const json id = {{"type", "integer"}};
    return Obj({{"timestamp", t}, {"frame", id}, {"stream_index", id}, {"place_id", id}, {"new_place", Bool()},
                {"undecided", Bool()}, {"template_id", id}, {"template_learnt", Bool()}, {"recalled", Bool()},
                {"template_score", Number()}, {"template_threshold", Number()}, {"experience_id", id},
                {"experience_created", Bool()}, {"templates", id}, {"experiences", id}, {"links", id}});
  }
  throw std::invalid_argument("mcap: no schema named " + name);
}

}  // namespace

std::string Schema(const std::string& name) {
  json s = SchemaJson(name);
  s["title"] = name;
  s["$comment"] = "ratsim, docs/datasets.md (MCAP)";
  return s.dump();
}

std::string Quote(std::string_view s) { return json(std::string(s)).dump(); }

std::string Base64(std::string_view bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.resize((bytes.size() + 2) / 3 * 4);
  const auto* in = reinterpret_cast<const unsigned char*>(bytes.data());
  std::size_t i = 0, o = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = in[i] << 16 | in[i + 1] << 8 | in[i + 2];
    out[o++] = k[v >> 18];
    out[o++] = k[(v >> 12) & 63];
    out[o++] = k[(v >> 6) & 63];
    out[o++] = k[v & 63];
  }
  if (i < bytes.size()) {
    const unsigned v = in[i] << 16 | (i + 1 < bytes.size() ? in[i + 1] << 8 : 0);
    out[o++] = k[v >> 18];
    out[o++] = k[(v >> 12) & 63];
    out[o++] = i + 1 < bytes.size() ? k[(v >> 6) & 63] : '=';
    out[o++] = '=';
  }
  return out;
}

std::string Time(std::uint64_t ns) {
  return fmt::format(R"({{"sec":{},"nsec":{}}})", ns / 1000000000u, ns % 1000000000u);
}
std::string Vec3(double x, double y, double z) {
  return fmt::format(R"({{"x":{},"y":{},"z":{}}})", JsonNumberText(x), JsonNumberText(y),
                     JsonNumberText(z));
}
std::string Quaternion(const geometry::Quaternion& q) {
  return fmt::format(R"({{"x":{},"y":{},"z":{},"w":{}}})", JsonNumberText(q.x()), JsonNumberText(q.y()),
                     JsonNumberText(q.z()), JsonNumberText(q.w()));
}
std::string Pose(const geometry::Pose3& T) {
  return fmt::format(R"({{"position":{},"orientation":{}}})", Vec3(T.t[0], T.t[1], T.t[2]),
                     Quaternion(geometry::QuaternionFromRotation(T.R)));
}
std::uint64_t Nanoseconds(double t_s) { return static_cast<std::uint64_t>(std::llround(t_s * 1e9)); }

std::string LogJson(std::uint64_t ns, LogLevel level, const std::string& message, const std::string& name) {
  return fmt::format(R"({{"timestamp":{},"level":{},"message":{},"name":{},"file":"","line":0}})", Time(ns),
                     static_cast<int>(level), Quote(message), Quote(name));
}

void McapTopics::Write(const std::string& topic, const std::string& schema, std::uint64_t ns, std::string_view json,
                       const std::map<std::string, std::string>& metadata) {
  auto channel = channels_.find(topic);
  if (channel == channels_.end()) {
    auto s = schemas_.find(schema);
    if (s == schemas_.end()) s = schemas_.emplace(schema, writer_.AddSchema(schema, "jsonschema", Schema(schema))).first;
    channel = channels_.emplace(topic, writer_.AddChannel(s->second, topic, "json", metadata)).first;
  }
  writer_.Write(channel->second, ns, ns, json);
}

}  // namespace ratsim::mcap

namespace ratsim::mcap {
namespace {

using geometry::Pose3;

using dataset::CleanMount;

std::string OpticalFrame(const std::string& camera) { return camera + "_optical"; }

std::string Encode(const cv::Mat& image, const SensorStreamOptions& o, std::int64_t frame, const std::string& camera) {
  std::vector<uchar> bytes;
  const bool png = o.image == SensorStreamOptions::Image::kPng;
  const bool ok = png ? cv::imencode(".png", image, bytes, {cv::IMWRITE_PNG_COMPRESSION, o.png_compression})
                      : cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, o.jpeg_quality});
  if (!ok) throw InputError(fmt::format("stream: frame {}: camera {}: image does not encode", frame, camera));
  return std::string(bytes.begin(), bytes.end());
}

// Metric depth -> 16-bit millimetres (ROS REP 118, what Foxglove takes 16UC1 depth to be); 0
// where nothing returned or beyond 65.535 m. Every step-th pixel of every step-th row (a run
// sends half resolution: the full image would cost it a quarter of its time). Little-endian.
cv::Mat DepthMillimetres(const cv::Mat& depth_m, int step) {
  cv::Mat out((depth_m.rows + step - 1) / step, (depth_m.cols + step - 1) / step, CV_16UC1);
  for (int r = 0; r < out.rows; ++r) {
    const float* in = depth_m.ptr<float>(r * step);
    std::uint16_t* o = out.ptr<std::uint16_t>(r);
    for (int c = 0; c < out.cols; ++c) {
      const float mm = in[c * step] * 1000.0f + 0.5f;  // rounds: positive; NaN fails both tests
      o[c] = mm >= 1.0f && mm < 65535.5f ? static_cast<std::uint16_t>(mm) : 0;
    }
  }
  return out;
}

std::string LittleEndianBytes(const cv::Mat& u16) {
  std::string out(u16.total() * 2, '\0');
  for (int r = 0; r < u16.rows; ++r) {
    const std::uint16_t* in = u16.ptr<std::uint16_t>(r);
    char* o = out.data() + static_cast<std::size_t>(r) * u16.cols * 2;
    for (int c = 0; c < u16.cols; ++c) {
      o[2 * c] = static_cast<char>(in[c] & 0xff);
      o[2 * c + 1] = static_cast<char>(in[c] >> 8);
    }
  }
  return out;
}

// LaserScan's beams are evenly spaced from start_angle to end_angle. A sensor whose beams are not
// (the Pioneer 3-DX sonar ring: -90, -50, -30, ..., 90 deg) goes on the coarsest even grid that
// holds every beam, range 0 and intensity 0 where no beam looks. Returns the grid step (rad) and
// each beam's slot; no grid within 3600 slots: the beams as they are (step 0).
std::pair<double, std::vector<std::size_t>> BeamGrid(const std::vector<double>& angles) {
  std::vector<std::size_t> slot(angles.size());
  for (std::size_t i = 0; i < slot.size(); ++i) slot[i] = i;
  if (angles.size() < 3) return {angles.size() == 2 ? angles[1] - angles[0] : 0.0, slot};
  double min_step = 1e300;
  for (std::size_t i = 1; i < angles.size(); ++i) min_step = std::min(min_step, angles[i] - angles[i - 1]);
  if (!(min_step > 0)) return {0.0, slot};
  const double span = angles.back() - angles.front();
  for (int divisor = 1; divisor <= 16; ++divisor) {
    const double step = min_step / divisor;
    if (span / step > 3600) break;
    bool fits = true;
    for (std::size_t i = 0; i < angles.size() && fits; ++i) {
      const double k = (angles[i] - angles.front()) / step;
      fits = std::fabs(k - std::round(k)) < 1e-6;
      slot[i] = static_cast<std::size_t>(std::llround(k));
    }
    if (fits) return {step, slot};
  }
  for (std::size_t i = 0; i < slot.size(); ++i) slot[i] = i;
  return {0.0, slot};
}

std::string LaserScanJson(const sim::RangeSample& r, std::uint64_t ns) {
  const auto [step, slot] = BeamGrid(r.angles_rad);
  const std::size_t n = r.ranges_m.empty() ? 0 : slot.back() + 1;
  std::vector<std::string> ranges(n, "0"), intensities(n, "0");
  for (std::size_t b = 0; b < r.ranges_m.size(); ++b) {
    ranges[slot[b]] = JsonNumberText(r.ranges_m[b]);
    intensities[slot[b]] = r.no_return[b] ? "0" : "1";
  }
  const auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
    return s;
  };
  const double start = r.angles_rad.empty() ? 0 : r.angles_rad.front();
  const double end = r.angles_rad.empty() ? 0 : r.angles_rad.back();
  return fmt::format(R"({{"timestamp":{},"frame_id":{},"pose":{},"start_angle":{},"end_angle":{},)"
                     R"("ranges":[{}],"intensities":[{}]}})",
                     Time(ns), Quote(r.name), Pose(Pose3{}), JsonNumberText(start),
                     JsonNumberText(end), join(ranges), join(intensities));
}

std::string Transform(std::uint64_t ns, const std::string& parent, const std::string& child, const Pose3& T) {
  return fmt::format(R"({{"timestamp":{},"parent_frame_id":{},"child_frame_id":{},"translation":{},"rotation":{}}})",
                     Time(ns), Quote(parent), Quote(child), Vec3(T.t[0], T.t[1], T.t[2]),
                     Quaternion(geometry::QuaternionFromRotation(T.R)));
}

std::string Xyz(const std::array<double, 3>& v) { return Vec3(v[0], v[1], v[2]); }

}  // namespace

McapSensorStreams::McapSensorStreams(McapTopics& topics, SensorStreamOptions options)
    : topics_(topics), options_(std::move(options)) {}

// Sensors are rigidly mounted: their place on the body is read from the first frame.
void McapSensorStreams::Mounts(const sim::SensorFrame& f, const sim::StreamInfo& info) {
  const Pose3 body_from_world = geometry::Inverse(dataset::FromTruth(f.vehicle));
  cameras_.clear();
  for (std::size_t i = 0; i < f.cameras.size() && i < info.cameras.size(); ++i) {
    const auto& wanted = options_.cameras;
    if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), info.cameras[i].name) == wanted.end()) continue;
    cameras_.push_back(i);
    mounts_.emplace_back(OpticalFrame(info.cameras[i].name),
                         CleanMount(geometry::Compose(body_from_world, dataset::OpticalPose(f.cameras[i].pose))));
  }
  for (const sim::RangeSample& r : f.ranges) {
    mounts_.emplace_back(r.name, CleanMount(geometry::Compose(body_from_world, dataset::FromTruth(r.pose))));
  }
  mounted_ = true;
}

std::vector<bool> McapSensorStreams::Frame(const sim::SensorFrame& f, const sim::StreamInfo& info) {
  if (!(f.time_s >= 0) || !std::isfinite(f.time_s)) {
    throw InputError(fmt::format("stream: frame {}: time {} s: MCAP times are unsigned nanoseconds",
                                 f.index, JsonNumberText(f.time_s)));
  }
  if (!mounted_) Mounts(f, info);
  const std::uint64_t ns = Nanoseconds(f.time_s) + options_.time_offset_ns;
  std::vector<bool> sent;
  Images(f, info, ns, &sent);
  Ranges(f, ns);
  Inertial(f, ns);
  Transforms(f, ns);
  Events(f, info, ns);
  last_ns_ = std::max(last_ns_, ns);
  return sent;
}

void McapSensorStreams::Images(const sim::SensorFrame& f, const sim::StreamInfo& info, std::uint64_t ns,
                               std::vector<bool>* sent) {
  const bool png = options_.image == SensorStreamOptions::Image::kPng;
  for (std::size_t i : cameras_) {
    const sim::CameraSample& c = f.cameras[i];
    const bool delivered = c.fault != sim::FrameFault::kDropped && !c.bgr.empty();
    sent->push_back(delivered);
    if (!delivered) continue;
    const std::string frame_id = Quote(OpticalFrame(c.name));
    const int image_step = std::max(1, options_.image_step), depth_step = std::max(1, options_.depth_step);
    cv::Mat image = c.bgr;
    if (image_step > 1) cv::resize(c.bgr, image, cv::Size(), 1.0 / image_step, 1.0 / image_step, cv::INTER_AREA);
    topics_.Write("/" + c.name + "/image", "foxglove.CompressedImage", ns,
                  fmt::format(R"({{"timestamp":{},"frame_id":{},"data":"{}","format":"{}"}})", Time(ns), frame_id,
                              Base64(Encode(image, options_, f.index, c.name)), png ? "png" : "jpeg"),
                  {{"step", std::to_string(image_step)}});
    if (!info.cameras[i].depth || c.depth_m.empty()) continue;
    const cv::Mat mm = DepthMillimetres(c.depth_m, depth_step);
    topics_.Write("/" + c.name + "/depth", "foxglove.RawImage", ns,
                  fmt::format(R"({{"timestamp":{},"frame_id":{},"width":{},"height":{},"encoding":"16UC1",)"
                              R"("step":{},"data":"{}"}})",
                              Time(ns), frame_id, mm.cols, mm.rows, 2 * mm.cols, Base64(LittleEndianBytes(mm))),
                  {{"step", std::to_string(depth_step)}});
  }
}

void McapSensorStreams::Ranges(const sim::SensorFrame& f, std::uint64_t ns) {
  for (const sim::RangeSample& r : f.ranges) {
    if (!r.silent) topics_.Write("/" + r.name, "foxglove.LaserScan", ns, LaserScanJson(r, ns));
  }
}

void McapSensorStreams::Inertial(const sim::SensorFrame& f, std::uint64_t ns) {
  for (const sim::ImuSample& s : f.imu) {
    const std::uint64_t t = s.time_s >= 0 ? Nanoseconds(s.time_s) + options_.time_offset_ns : ns;
    topics_.Write("/imu", "ratsim.Imu", t,
                  fmt::format(R"({{"timestamp":{},"frame_id":"base_link","angular_velocity_rad_per_s":{},)"
                              R"("linear_acceleration_m_per_s2":{},"true_angular_velocity_rad_per_s":{},)"
                              R"("true_linear_acceleration_m_per_s2":{}}})",
                              Time(t), Xyz(s.gyro_rad_per_s), Xyz(s.accel_m_per_s2), Xyz(s.true_gyro_rad_per_s),
                              Xyz(s.true_accel_m_per_s2)));
    last_ns_ = std::max(last_ns_, t);
  }
  if (!f.odometry) return;
  const sim::OdometrySample exact = f.true_odometry.value_or(sim::OdometrySample{NAN, NAN});
  topics_.Write(
      "/odometry", "ratsim.Odometry", ns,
      fmt::format(R"({{"timestamp":{},"frame_id":"base_link","translation_m":{},"rotation_rad":{},)"
                  R"("true_translation_m":{},"true_rotation_rad":{}}})",
                  Time(ns), JsonNumberText(f.odometry->translation_m),
                  JsonNumberText(f.odometry->rotation_rad), JsonNumberText(exact.translation_m),
                  JsonNumberText(exact.rotation_rad)));
}

void McapSensorStreams::Transforms(const sim::SensorFrame& f, std::uint64_t ns) {
  const Pose3 world_from_body = dataset::FromTruth(f.vehicle);
  std::string list = Transform(ns, "world", "base_link", world_from_body);
  for (const auto& [child, T] : mounts_) list += "," + Transform(ns, "base_link", child, T);
  for (const auto& [parent, child, T] : extra_) list += "," + Transform(ns, parent, child, T);
  topics_.Write("/tf", "foxglove.FrameTransforms", ns, fmt::format(R"({{"transforms":[{}]}})", list));
  topics_.Write("/truth/pose", "foxglove.PoseInFrame", ns,
                fmt::format(R"({{"timestamp":{},"frame_id":"world","pose":{}}})", Time(ns), Pose(world_from_body)));
}

// What changed in the frame's light, events, faults and silent sensors, as log lines.
void McapSensorStreams::Events(const sim::SensorFrame& f, const sim::StreamInfo& info, std::uint64_t ns) {
  const auto log = [&](LogLevel level, const std::string& message) {
    topics_.Write("/events", "foxglove.Log", ns, LogJson(ns, level, message, "ratsim.sim"));
  };
  if (!lights_on_) {
    // A first line, so the topic is there whatever happens later.
    log(LogLevel::kInfo, fmt::format("stream: world {}, vehicle {}, seed {}", info.world, info.vehicle, info.seed));
  }
  if (lights_on_.value_or(true) != f.lights_on) log(LogLevel::kInfo, f.lights_on ? "lights on" : "lights off");
  lights_on_ = f.lights_on;
  const std::set<std::string> now(f.active_events.begin(), f.active_events.end());
  for (const auto& e : now)
    if (!events_.count(e)) log(LogLevel::kInfo, "event started: " + e);
  for (const auto& e : events_)
    if (!now.count(e)) log(LogLevel::kInfo, "event ended: " + e);
  events_ = now;
  for (std::size_t i : cameras_) {
    const sim::CameraSample& c = f.cameras[i];
    if (c.fault != sim::FrameFault::kNone) log(LogLevel::kWarning, c.name + ": frame fault " + sim::FrameFaultName(c.fault));
  }
  for (const sim::RangeSample& r : f.ranges) {
    if (r.silent != (silent_.count(r.name) > 0)) log(LogLevel::kWarning, r.name + (r.silent ? ": silent" : ": back"));
    if (r.silent) silent_.insert(r.name); else silent_.erase(r.name);
  }
}

}  // namespace ratsim::mcap
