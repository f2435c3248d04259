#include "ratsim/scenarios/scenario.h"

#include <algorithm>
#include <functional>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "ratsim/geometry/angles.h"
#include "ratslam/io/params_json.h"
#include "ratsim/text/number_text.h"

namespace ratsim::scenarios {
namespace {

using nlohmann::json;
constexpr double kInf = std::numeric_limits<double>::infinity();
using geometry::kPi;
constexpr double kEventForever = 1e300;  // sim::Event's "no end"

struct Limits {
  double lo = -kInf, hi = kInf;
};
constexpr Limits kPositive{1e-12, kInf};
constexpr Limits kNonNegative{0, kInf};
constexpr Limits kUnit{0, 1};

std::string Where(const std::string& file, const YAML::Mark& m) {
  if (m.line < 0) return file;
  return fmt::format("{}:{}:{}", file, m.line + 1, m.column + 1);
}

// ---------------------------------------------------------------------------------------------
// Field lists are written once, as templates over a visitor: Reader fills the structs from YAML
// (rejecting unknown keys, wrong types and out-of-range values with file, line and field), Writer
// emits every field. The same lists therefore define the file format in both directions.

class Reader {
 public:
  Reader(YAML::Node node, std::string path, const std::string& file)
      : node_(std::move(node)), path_(std::move(path)), file_(file) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) Fail(node_, path_, "must be a mapping");
  }
  static constexpr bool kReading = true;

  template <class T>
  void Field(const char* key, T& value, Limits limits = {}) {
    const std::optional<YAML::Node> taken = Take(key);
    if (!taken) return;
    const YAML::Node& n = *taken;
    value = Scalar<T>(n, Name(key), limits);
  }
  // A value stored in radians, written in degrees (key ends in _deg).
  void Degrees(const char* key, double& rad, Limits limits_deg = {}) {
    double deg = std::numeric_limits<double>::quiet_NaN();
    Field(key, deg, limits_deg);
    if (!std::isnan(deg)) rad = deg * kPi / 180;
  }
  void Choice(const char* key, std::string& value, const std::vector<std::string>& choices) {
    const std::optional<YAML::Node> taken = Take(key);
    if (!taken) return;
    const YAML::Node& n = *taken;
    const std::string v = Scalar<std::string>(n, Name(key), {});
    if (std::find(choices.begin(), choices.end(), v) == choices.end()) {
      std::string known;
      for (const auto& c : choices) known += (known.empty() ? "" : ", ") + c;
      Fail(n, Name(key), "'" + v + "' is not one of " + known);
    }
    value = v;
  }
  void Vector3(const char* key, std::array<double, 3>& v, Limits limits = {}) {
    const std::optional<YAML::Node> taken = Take(key);
    if (!taken) return;
    const YAML::Node& n = *taken;
    if (!n.IsSequence() || n.size() != 3) Fail(n, Name(key), "must be a list of 3 numbers");
    for (size_t i = 0; i < 3; ++i) v[i] = Scalar<double>(n[i], Name(key), limits);
  }
  template <class F>
  void Group(const char* key, F&& f) {
    const std::optional<YAML::Node> taken = Take(key);
    if (!taken) return;
    const YAML::Node& n = *taken;
    if (!n.IsMap()) Fail(n, Name(key), "must be a mapping");
    Reader sub(n, Name(key), file_);
    f(sub);
    sub.Finish();
  }
  // A sensor that may be absent: `enabled: false` (or a missing key in a world without it).
  template <class T, class F>
  void Optional(const char* key, std::optional<T>& value, F&& f) {
    const std::optional<YAML::Node> taken = Take(key);
    if (!taken) return;
    const YAML::Node& n = *taken;
    if (!n.IsMap()) Fail(n, Name(key), "must be a mapping");
    Reader sub(n, Name(key), file_);
    bool enabled = value.has_value();
    sub.Field("enabled", enabled);
    T v = value.value_or(T{});
    f(sub, v);
    sub.Finish();
    if (enabled) {
      value = v;
    } else {
      value.reset();
    }
  }
  // A list of mappings; a given list replaces the default one. make_default() gives a new item
  // its defaults before the item's fields are read.
  template <class T, class D, class F>
  void List(const char* key, std::vector<T>& items, D&& make_default, F&& f) {
    const std::optional<YAML::Node> taken = Take(key);
    if (!taken) return;
    const YAML::Node& n = *taken;
    if (!n.IsSequence()) Fail(n, Name(key), "must be a list");
    std::vector<T> out;
    for (size_t i = 0; i < n.size(); ++i) {
      const std::string name = fmt::format("{}[{}]", Name(key), i);
      if (!n[i].IsMap()) Fail(n[i], name, "must be a mapping");
      Reader sub(n[i], name, file_);
      T item = make_default(sub);
      f(sub, item);
      sub.Finish();
      out.push_back(std::move(item));
    }
    items = std::move(out);
  }
  void Waypoints(const char* key, std::vector<sim::Waypoint>& w) {
    const std::optional<YAML::Node> taken = Take(key);
    if (!taken) return;
    const YAML::Node& n = *taken;
    if (!n.IsSequence() || n.size() < 2) Fail(n, Name(key), "must be a list of [x, y, z] points");
    std::vector<sim::Waypoint> out;
    for (size_t i = 0; i < n.size(); ++i) {
      const std::string name = fmt::format("{}[{}]", Name(key), i);
      if (!n[i].IsSequence() || (n[i].size() != 2 && n[i].size() != 3)) {
        Fail(n[i], name, "must be [x, y] or [x, y, z] in metres");
      }
      sim::Waypoint p;
      p.x_m = Scalar<double>(n[i][0], name, {});
      p.y_m = Scalar<double>(n[i][1], name, {});
      if (n[i].size() == 3) p.z_m = Scalar<double>(n[i][2], name, {});
      out.push_back(p);
    }
    w = std::move(out);
  }
  // A subtree read by other code (slam parameters, bounds). (Returned by value: assigning one
  // YAML::Node to another overwrites the document's node, not the handle.)
  std::optional<YAML::Node> Raw(const char* key) { return Take(key); }

  void Finish() const {
    if (!node_ || node_.IsNull()) return;
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (!taken_.count(k)) {
        std::string known;
        for (const auto& t : known_) known += (known.empty() ? "" : ", ") + t;
        Fail(kv.first, Name(k.c_str()), "unknown key (known here: " + known + ")");
      }
    }
  }

  [[noreturn]] void Fail(const YAML::Node& n, const std::string& field, const std::string& what) const {
    throw ScenarioError(Where(file_, n.Mark()) + ": " + field + ": " + what);
  }
  // A key this mapping must have.
  [[noreturn]] void Missing(const char* key) const { Fail(node_, Name(key), "missing"); }
  const std::string& file() const { return file_; }
  std::string Name(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

 private:
  // The value under `key`, or nullopt when the mapping does not have it.
  std::optional<YAML::Node> Take(const char* key) {
    known_.push_back(key);
    if (!node_ || node_.IsNull()) return std::nullopt;
    for (const auto& kv : node_) {
      if (kv.first.as<std::string>() == key) {
        taken_.insert(key);
        return kv.second;
      }
    }
    return std::nullopt;
  }

  template <class T>
  T Scalar(const YAML::Node& n, const std::string& field, Limits limits) const {
    if (!n.IsScalar()) Fail(n, field, "must be a single value");
    const std::string text = n.Scalar();
    if constexpr (std::is_same_v<T, std::string>) {
      return text;
    } else if constexpr (std::is_same_v<T, bool>) {
      bool b = false;
      if (!YAML::convert<bool>::decode(n, b)) Fail(n, field, "must be true or false, not '" + text + "'");
      return b;
    } else {
      // Numbers: yaml-cpp's conversions accept "1.5abc" for integers in some versions, so parse
      // the text ourselves and insist on all of it.
      double v = 0;
      const char* s = text.c_str();
      char* end = nullptr;
      if (text == ".inf" || text == ".Inf" || text == "inf") {
        v = kInf;
      } else if (text == "-.inf" || text == "-.Inf" || text == "-inf") {
        v = -kInf;
      } else if (text == ".nan" || text == ".NaN" || text == ".NAN") {
        v = std::numeric_limits<double>::quiet_NaN();
      } else {
        v = std::strtod(s, &end);
        if (text.empty() || end != s + text.size()) Fail(n, field, "must be a number, not '" + text + "'");
      }
      if (std::isnan(v)) Fail(n, field, "must be a number, not NaN");
      if constexpr (std::is_integral_v<T>) {
        // Exact for 64-bit seeds, which a double would round.
        T whole{};
        const auto [ptr, ec] = std::from_chars(s, s + text.size(), whole);
        if (ec == std::errc::result_out_of_range) Fail(n, field, "'" + text + "' is out of range");
        if (ec != std::errc() || ptr != s + text.size()) {
          Fail(n, field, "must be a whole number, not '" + text + "'");
        }
        if (v < limits.lo || v > limits.hi) {
          Fail(n, field,
               fmt::format("{} is out of range [{}, {}]", text, YamlNumber(limits.lo),
                           YamlNumber(limits.hi)));
        }
        return whole;
      }
      if (v < limits.lo || v > limits.hi) {
        Fail(n, field,
             fmt::format("{} is out of range [{}, {}]", text, YamlNumber(limits.lo),
                         YamlNumber(limits.hi)));
      }
      return static_cast<T>(v);
    }
  }

  YAML::Node node_;
  std::string path_;
  const std::string& file_;
  std::set<std::string> taken_;
  std::vector<std::string> known_;
};

class Writer {
 public:
  explicit Writer(YAML::Emitter& out) : out_(out) {}
  static constexpr bool kReading = false;

  template <class T>
  void Field(const char* key, T& value, Limits = {}) {
    out_ << YAML::Key << key << YAML::Value;
    if constexpr (std::is_same_v<T, bool>) {
      out_ << (value ? "true" : "false");
    } else if constexpr (std::is_floating_point_v<T>) {
      out_ << YamlNumber(value);
    } else if constexpr (std::is_integral_v<T>) {
      out_ << std::to_string(value);
    } else {
      out_ << YAML::DoubleQuoted << value;
    }
  }
  // Twelve significant digits: the degrees -> radians -> degrees round trip is then exact text.
  void Degrees(const char* key, double& rad, Limits = {}) {
    out_ << YAML::Key << key << YAML::Value << fmt::format("{:.12g}", rad * 180 / kPi);
  }
  void Choice(const char* key, std::string& value, const std::vector<std::string>&) {
    out_ << YAML::Key << key << YAML::Value << value;
  }
  void Vector3(const char* key, std::array<double, 3>& v, Limits = {}) {
    out_ << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (double x : v) out_ << YamlNumber(x);
    out_ << YAML::EndSeq;
  }
  template <class F>
  void Group(const char* key, F&& f) {
    out_ << YAML::Key << key << YAML::Value << YAML::BeginMap;
    f(*this);
    out_ << YAML::EndMap;
  }
  template <class T, class F>
  void Optional(const char* key, std::optional<T>& value, F&& f) {
    out_ << YAML::Key << key << YAML::Value << YAML::BeginMap;
    bool enabled = value.has_value();
    Field("enabled", enabled);
    if (value) f(*this, *value);
    out_ << YAML::EndMap;
  }
  template <class T, class D, class F>
  void List(const char* key, std::vector<T>& items, D&&, F&& f) {
    out_ << YAML::Key << key << YAML::Value << YAML::BeginSeq;
    for (auto& item : items) {
      out_ << YAML::BeginMap;
      f(*this, item);
      out_ << YAML::EndMap;
    }
    out_ << YAML::EndSeq;
  }
  void Waypoints(const char* key, std::vector<sim::Waypoint>& w) {
    out_ << YAML::Key << key << YAML::Value << YAML::BeginSeq;
    for (const auto& p : w) {
      out_ << YAML::Flow << YAML::BeginSeq << YamlNumber(p.x_m) << YamlNumber(p.y_m)
           << YamlNumber(p.z_m) << YAML::EndSeq;
    }
    out_ << YAML::EndSeq;
  }
  YAML::Emitter& out() { return out_; }

 private:
  YAML::Emitter& out_;
};

// --- Field lists --------------------------------------------------------------------------------

template <class V>
void CameraNoiseFields(V& v, sim::CameraNoiseConfig& c) {
  v.Field("exposure_gain", c.exposure_gain, {0, 100});
  v.Field("read_noise_sigma", c.read_noise_sigma, {0, 255});
  // Written only when per row: a scenario with the image stream writes the file it always did.
  if (V::kReading || c.streams != sim::NoiseStreams::kImage) {
    std::string streams = sim::NoiseStreamsName(c.streams);
    v.Choice("streams", streams, {"image", "row"});
    c.streams = streams == "row" ? sim::NoiseStreams::kRow : sim::NoiseStreams::kImage;
  }
}
template <class V>
void DepthNoiseFields(V& v, sim::DepthNoiseConfig& c) {
  v.Field("min_range_m", c.min_range_m, kNonNegative);
  v.Field("max_range_m", c.max_range_m, kPositive);
  v.Field("sigma_a_m", c.sigma_a_m, kNonNegative);
  v.Field("sigma_b_per_m", c.sigma_b_per_m, kNonNegative);
  v.Field("missing_prob", c.missing_prob, kUnit);
}
template <class V>
void CameraEffectsFields(V& v, sim::CameraEffectsConfig& c) {
  v.Group("vignetting", [&](V& g) { g.Field("strength", c.vignetting.strength, kUnit); });
  v.Group("motion_blur", [&](V& g) {
    g.Field("exposure_ms", c.motion_blur.exposure_ms, {0, 1000});
    g.Field("sub_frames", c.motion_blur.sub_frames, {1, 64});
  });
  v.Group("auto_exposure", [&](V& g) {
    g.Field("enabled", c.auto_exposure.enabled);
    g.Field("target_mean", c.auto_exposure.target_mean, {1, 254});
    g.Field("time_constant_s", c.auto_exposure.time_constant_s, {1e-3, 1e3});
    g.Field("gain_min", c.auto_exposure.gain_min, {0.01, 100});
    g.Field("gain_max", c.auto_exposure.gain_max, {0.01, 100});
  });
  v.Group("jpeg", [&](V& g) { g.Field("quality", c.jpeg.quality, {0, 100}); });
  v.Group("analog_video", [&](V& g) {
    g.Field("enabled", c.analog_video.enabled);
    g.Field("noise_sigma", c.analog_video.noise_sigma, {0, 100});
    g.Field("chroma_bleed_px", c.analog_video.chroma_bleed_px, {0, 50});
    g.Field("line_jitter_px", c.analog_video.line_jitter_px, {0, 50});
  });
}
template <class V>
void CameraFields(V& v, sim::CameraSpec& c) {
  v.Field("name", c.name);
  v.Field("width_px", c.width_px, {8, 8192});
  v.Field("height_px", c.height_px, {8, 8192});
  v.Field("fovy_deg", c.fovy_deg, {0, 179});
  v.Field("fisheye", c.fisheye);
  v.Field("fisheye_fov_deg", c.fisheye_fov_deg, {1, 359});
  // Written only when set: a scenario with the default faces writes the file it always did.
  if (V::kReading || c.fisheye_face_px != 0) v.Field("fisheye_face_px", c.fisheye_face_px, {0, 4096});
  v.Field("depth", c.depth);
  v.Field("radio_link", c.radio_link);
  v.Group("noise", [&](V& g) { CameraNoiseFields(g, c.noise); });
  v.Group("depth_noise", [&](V& g) { DepthNoiseFields(g, c.depth_noise); });
  // Written only when an effect is on: a scenario without effects writes the file it always did.
  if (V::kReading || c.effects.any()) {
    v.Group("effects", [&](V& g) { CameraEffectsFields(g, c.effects); });
  }
}
template <class V>
void LaserFields(V& v, sim::LaserConfig& c, sim::LaserNoiseConfig& noise) {
  v.Field("fov_deg", c.fov_deg, {1, 360});
  v.Field("beams", c.beams, {1, 100000});
  v.Field("min_range_m", c.min_range_m, kNonNegative);
  v.Field("max_range_m", c.max_range_m, kPositive);
  v.Group("noise", [&](V& g) {
    g.Field("sigma_m", noise.sigma_m, kNonNegative);
    g.Field("max_range_return_prob", noise.max_range_return_prob, kUnit);
  });
}
template <class V>
void SonarFields(V& v, sim::SonarConfig& c, sim::SonarNoiseConfig& noise) {
  v.Field("cone_half_angle_deg", c.cone_half_angle_deg, {0, 89});
  v.Field("cone_vertical_half_angle_deg", c.cone_vertical_half_angle_deg, {0, 89});
  v.Field("rays_horizontal", c.rays_horizontal, {1, 1000});
  v.Field("rays_vertical", c.rays_vertical, {1, 1000});
  v.Field("min_range_m", c.min_range_m, kNonNegative);
  v.Field("max_range_m", c.max_range_m, kPositive);
  v.Group("noise", [&](V& g) {
    g.Field("sigma_m", noise.sigma_m, kNonNegative);
    g.Field("specular_miss_prob", noise.specular_miss_prob, kUnit);
  });
}
template <class V>
void RadioFields(V& v, sim::RadioLinkConfig& c) {
  v.Vector3("base_station_m", c.base_station_m);
  v.Field("station_clearance_m", c.station_clearance_m, kNonNegative);
  v.Field("drop_good", c.drop_good, kUnit);
  v.Field("drop_bad", c.drop_bad, kUnit);
  v.Field("enter_bad_clear", c.enter_bad_clear, kUnit);
  v.Field("enter_bad_blocked", c.enter_bad_blocked, kUnit);
  v.Field("leave_bad", c.leave_bad, kUnit);
  v.Field("degrade_good", c.degrade_good, kUnit);
  v.Field("degrade_bad", c.degrade_bad, kUnit);
  v.Field("interference", c.interference, {0, 100});
}
template <class V>
void DegradationFields(V& v, sim::FrameFaultRates& d) {
  v.Field("noise_bands", d.noise_bands, kNonNegative);
  v.Field("tearing", d.tearing, kNonNegative);
  v.Field("frozen", d.frozen, kNonNegative);
  v.Field("colour_shift", d.colour_shift, kNonNegative);
  v.Field("snow", d.snow, kNonNegative);
}

std::vector<std::string> FaultNames() {
  std::vector<std::string> names;
  for (int f = 1; f <= static_cast<int>(sim::FrameFault::kSnow); ++f) {
    names.emplace_back(sim::FrameFaultName(static_cast<sim::FrameFault>(f)));
  }
  return names;
}

template <class V>
void EventFields(V& v, sim::Event& e) {
  // Parsed once, here: the rest of the code sees an EventKind.
  std::string kind = V::kReading ? "" : sim::EventKindName(e.kind);
  v.Choice("kind", kind, sim::EventKindNames());
  if constexpr (V::kReading) {
    if (kind.empty()) v.Missing("kind");
  }
  e.kind = sim::EventKindByName(kind);
  v.Field("by_lap", e.by_lap);
  v.Field("start", e.start, kNonNegative);
  double end = e.end >= kEventForever ? kInf : e.end;
  v.Field("end", end, kNonNegative);
  e.end = std::isinf(end) ? kEventForever : end;
  v.Field("value", e.value, {-1e9, 1e9});
  v.Field("target", e.target);
  v.Vector3("vector", e.vector);
}

template <class V>
void EvaluationFields(V& v, EvaluationConfig& c) {
  v.Field("pr_distance_m", c.pr_distance_m, kPositive);
  v.Degrees("pr_heading_deg", c.pr_heading_rad, {0, 180});
  v.Field("er_distance_m", c.er_distance_m, kPositive);
  v.Degrees("er_heading_deg", c.er_heading_rad, {0, 180});
  v.Field("revisit_gap_s", c.revisit_gap_s, kNonNegative);
  v.Field("revisit_gap_path_m", c.revisit_gap_path_m, kNonNegative);
  v.Field("loop_gap_s", c.loop_gap_s, kNonNegative);
  v.Field("link_tolerance_m", c.link_tolerance_m, kNonNegative);
  v.Field("loop_link_min_frames", c.loop_link_min_frames, {0, 1e12});
}

std::string VehicleName(sim::VehicleKind k) {
  switch (k) {
    case sim::VehicleKind::kQuadrotor: return "quadrotor";
    case sim::VehicleKind::kDiffDrive: return "diff_drive";
    case sim::VehicleKind::kCar: return "car";
  }
  return "?";
}
sim::VehicleKind VehicleByName(const std::string& s) {
  if (s == "quadrotor") return sim::VehicleKind::kQuadrotor;
  if (s == "car") return sim::VehicleKind::kCar;
  return sim::VehicleKind::kDiffDrive;
}

// JSON -> YAML (for the slam parameters), keys in the JSON's (sorted) order.
void EmitJson(YAML::Emitter& out, const json& j) {
  if (j.is_object()) {
    out << YAML::BeginMap;
    for (auto it = j.begin(); it != j.end(); ++it) {
      out << YAML::Key << it.key() << YAML::Value;
      EmitJson(out, it.value());
    }
    out << YAML::EndMap;
  } else if (j.is_boolean()) {
    out << (j.get<bool>() ? "true" : "false");
  } else if (j.is_number_integer()) {
    out << std::to_string(j.get<long long>());
  } else if (j.is_number()) {
    out << YamlNumber(j.get<double>());
  } else if (j.is_string()) {
    out << YAML::DoubleQuoted << j.get<std::string>();
  } else {
    out << YAML::Null;
  }
}

// Applies each leaf of a YAML mapping (group: {field: value}) as one override, so an error names
// the leaf's own line.
void ApplySlamParams(const YAML::Node& n, const std::string& path, const std::string& file,
                     ratslam::PipelineParams* params) {
  if (!n.IsMap()) {
    throw ScenarioError(Where(file, n.Mark()) + ": " + path + ": must be a mapping of parameter groups");
  }
  for (const auto& kv : n) {
    const std::string key = kv.first.as<std::string>();
    const std::string name = path + "." + key;
    if (kv.second.IsMap()) {
      ApplySlamParams(kv.second, name, file, params);
      continue;
    }
    if (!kv.second.IsScalar()) {
      throw ScenarioError(Where(file, kv.second.Mark()) + ": " + name + ": must be a single value");
    }
    // Rebuild the leaf as JSON {group: {field: value}} and let the parameter code judge it.
    const std::string rel = name.substr(std::string("slam.params.").size());
    json leaf;
    const std::string text = kv.second.Scalar();
    json value;
    bool b = false;
    if (kv.second.Tag() == "!") {
      value = text;  // quoted: a string
    } else if (YAML::convert<bool>::decode(kv.second, b) && text != "0" && text != "1") {
      value = b;
    } else {
      try {
        value = json::parse(text);
        if (!value.is_number()) value = text;
      } catch (const json::exception&) {
        value = text;
      }
    }
    json* at = &leaf;
    size_t pos = 0;
    for (size_t dot; (dot = rel.find('.', pos)) != std::string::npos; pos = dot + 1) {
      at = &(*at)[rel.substr(pos, dot - pos)];
    }
    (*at)[rel.substr(pos)] = value;
    try {
      ratslam::ApplyJson(leaf, params, Where(file, kv.second.Mark()) + ": slam.params");
    } catch (const std::invalid_argument& e) {
      throw ScenarioError(e.what());
    }
  }
}

// Everything in one list for both directions; `s` holds the world's defaults when reading.
template <class V>
void ScenarioFields(V& v, Scenario& s) {
  v.Field("name", s.name);
  v.Field("description", s.description);
  v.Field("random_seed", s.random_seed, {0, 2e19});
  v.Group("world", [&](V& g) {
    g.Field("name", s.world);
    g.Field("variant", s.world_variant);
    g.Field("seed", s.world_seed, {0, 2e19});
  });
  sim::SimulationConfig& c = s.simulation;
  std::string vehicle = VehicleName(c.vehicle);
  v.Choice("vehicle", vehicle, {"quadrotor", "diff_drive", "car"});
  c.vehicle = VehicleByName(vehicle);
  v.Group("run", [&](V& g) {
    g.Field("settle_s", s.settle_s, kNonNegative);
    g.Field("duration_s", s.duration_s, {0, 1e6});  // 11.6 days of simulated time
    g.Field("laps", s.laps, {0, 1e5});
  });
  v.Group("route", [&](V& g) {
    g.Field("name", s.route_name);
    g.Waypoints("waypoints", c.route);
    g.Field("closed", c.route_options.closed);
    g.Field("corner_radius_m", c.route_options.corner_radius_m, kNonNegative);
    g.Field("speed_m_per_s", c.speed_m_per_s, {0, 100});
    g.Group("variation", [&](V& r) {
      r.Field("lateral_offset_max_m", c.variation.lateral_offset_max_m, kNonNegative);
      r.Field("altitude_offset_max_m", c.variation.altitude_offset_max_m, kNonNegative);
      r.Field("speed_factor_spread", c.variation.speed_factor_spread, {0, 0.9});
      r.Degrees("heading_jitter_max_deg", c.variation.heading_jitter_max_rad, {0, 90});
      r.Field("correlation_length_m", c.variation.correlation_length_m, kPositive);
      r.Field("laps", c.variation.laps, {1, 100000});
    });
  });
  v.Group("sensors", [&](V& g) {
    g.Field("frame_rate_hz", c.frame_rate_hz, {0.01, 1000});
    g.Field("frame_interval_jitter", c.frame_interval_jitter, {0, 0.9});
    g.List("cameras", c.cameras,
           [&](auto& item) {
             // A camera named like one of the world's keeps that camera's settings as defaults.
             sim::CameraSpec d;
             if constexpr (std::decay_t<decltype(item)>::kReading) {
               std::string name;
               item.Field("name", name);
               for (const auto& existing : s.simulation.cameras) {
                 if (existing.name == name) d = existing;
               }
               d.name = name;
             }
             return d;
           },
           [&](V& item, sim::CameraSpec& cam) { CameraFields(item, cam); });
    // Laser and sonar carry their noise next to them; the noise lives in SimulationConfig.
    g.Optional("laser", c.laser, [&](V& l, sim::LaserConfig& lc) { LaserFields(l, lc, c.laser_noise); });
    g.Optional("sonar", c.sonar, [&](V& l, sim::SonarConfig& sc) { SonarFields(l, sc, c.sonar_noise); });
    g.Group("odometry", [&](V& o) {
      o.Field("enabled", c.odometry);
      o.Field("translation_rel_sigma", c.odometry_noise.translation_rel_sigma, kNonNegative);
      o.Field("rotation_rel_sigma", c.odometry_noise.rotation_rel_sigma, kNonNegative);
      o.Field("rotation_per_m_sigma_rad", c.odometry_noise.rotation_per_m_sigma_rad, kNonNegative);
    });
    g.Group("imu", [&](V& o) {
      o.Field("rate_hz", c.imu_rate_hz, {0, 10000});
      o.Field("gyro_noise_density", c.imu_noise.gyro_noise_density, kNonNegative);
      o.Field("gyro_random_walk", c.imu_noise.gyro_random_walk, kNonNegative);
      o.Field("accel_noise_density", c.imu_noise.accel_noise_density, kNonNegative);
      o.Field("accel_random_walk", c.imu_noise.accel_random_walk, kNonNegative);
    });
  });
  v.Optional("radio", c.radio, [&](V& r, sim::RadioLinkConfig& rc) { RadioFields(r, rc); });
  v.Group("degradations", [&](V& g) { DegradationFields(g, c.degradations); });
  v.Group("render", [&](V& g) {
    g.Field("shadows", c.render.shadows);
    g.Field("skybox", c.render.skybox);
    g.Field("reflections", c.render.reflections);
    g.Field("threads", c.render_threads, {1, 64});  // cameras rendered at once; same bytes
  });
  v.List("events", c.events, [](auto&) { return sim::Event{}; },
         [&](V& item, sim::Event& e) { EventFields(item, e); });
  v.Group("evaluation", [&](V& g) { EvaluationFields(g, s.evaluation); });
  std::string after = s.after.string();
  v.Field("after", after);
  s.after = after;
}

void Validate(const Scenario& s, const std::string& file) {
  auto fail = [&](const std::string& what) { throw ScenarioError(file + ": " + what); };
  if (!(s.duration_s > 0) && !(s.laps > 0)) fail("run: give run.duration_s or run.laps (> 0)");
  if (s.simulation.cameras.empty()) fail("sensors.cameras: slam needs at least one camera");
  std::set<std::string> names;
  for (size_t i = 0; i < s.simulation.cameras.size(); ++i) {
    const auto& cam = s.simulation.cameras[i];
    if (cam.name.empty()) fail(fmt::format("sensors.cameras[{}].name: missing", i));
    if (!names.insert(cam.name).second) fail("sensors.cameras: camera '" + cam.name + "' twice");
    // Checked here, not when the world is built seconds later under the model's own file name.
    const std::vector<std::string> mounted = sim::VehicleCameraNames(s.simulation.vehicle);
    if (std::find(mounted.begin(), mounted.end(), cam.name) == mounted.end()) {
      std::string known;
      for (const auto& n : mounted) known += (known.empty() ? "" : ", ") + n;
      fail(fmt::format("sensors.cameras[{}].name: '{}' is not a camera of the {} world's vehicle ({})", i, cam.name,
                       s.world, known));
    }
  }
  for (size_t i = 0; i < s.simulation.cameras.size(); ++i) {
    const sim::CameraEffectsConfig& fx = s.simulation.cameras[i].effects;
    const std::string name = fmt::format("sensors.cameras[{}].effects", i);
    if (fx.auto_exposure.gain_min > fx.auto_exposure.gain_max) {
      fail(name + ".auto_exposure.gain_min: above gain_max");
    }
    if (fx.motion_blur.exposure_ms * 1e-3 * s.simulation.frame_rate_hz > 1) {
      fail(fmt::format("{}.motion_blur.exposure_ms: {} ms is longer than the frame interval", name,
                       fx.motion_blur.exposure_ms));
    }
  }
  if (!s.slam.camera.empty() && !names.count(s.slam.camera)) {
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    fail("slam.camera: '" + s.slam.camera + "' is not a camera of this scenario (" + known + ")");
  }
  if (s.slam.odometry == "wheel" && !s.simulation.odometry) {
    fail("slam.odometry: 'wheel' needs sensors.odometry.enabled: true");
  }
  const auto faults = FaultNames();
  for (size_t i = 0; i < s.simulation.events.size(); ++i) {
    const auto& e = s.simulation.events[i];
    const std::string name = fmt::format("events[{}]", i);
    if (!(e.end > e.start)) fail(name + ": end must be after start");
    if (e.kind == sim::EventKind::kFrameFault &&
        std::find(faults.begin(), faults.end(), e.target) == faults.end()) {
      std::string known;
      for (const auto& f : faults) known += (known.empty() ? "" : ", ") + f;
      fail(name + ".target: frame_fault needs a fault name (" + known + "), not '" + e.target + "'");
    }
    if (e.kind == sim::EventKind::kSilent) {
      const bool known = names.count(e.target) || (e.target == "laser" && s.simulation.laser) ||
                         (e.target == "sonar" && s.simulation.sonar) || e.target == "odometry";
      if (!known) fail(name + ".target: '" + e.target + "' is not a sensor of this scenario");
    }
  }
  try {
    ratslam::Validate(s.slam.params);
  } catch (const std::invalid_argument& e) {
    fail(std::string("slam.params: ") + e.what());
  }
}

// The world's defaults for everything a scenario can set.
Scenario WorldDefaults(const std::string& world, const std::string& route) {
  Scenario s;
  WorldSetup setup = DefaultWorldSetup(world, route);
  s.world = world;
  s.route_name = route;
  s.simulation = setup.simulation;
  s.settle_s = setup.settle_s;
  s.slam.params = ratslam::PresetByName(world == "suburb" ? "road" : "aerial");
  // Visual odometry calibrated to each world's camera (docs/scenarios.md, "Visual odometry"):
  // the papers' gains belong to their cameras. Yaw gains from the field of view per odometry
  // pixel, speed gains from VO distance against true distance on the CI scenarios.
  ratslam::VisualOdometryParams& vo = s.slam.params.odometry;
  if (world == "park") {
    vo.speed_gain_m_per_px = 0.136;
  } else if (world == "suburb") {
    vo.patch_a_center_y = 0.5;  // at 0.3 the yaw patch sees sky: no texture to track
    vo.offset_range_px = 30;    // a car turning a corner shifts the image ~20 px per frame
    // Streets ending at open ground leave the yaw patch only sky over a bare horizon: not
    // tracked, the last textured motion held (the tour's heading drift 415 -> -16 deg,
    // docs/maps.md). Off elsewhere: the park's fisheye and the lab's walls lost by it.
    vo.min_patch_texture = 0.015;
    vo.yaw_gain_deg_per_px = 0.2;
    vo.speed_gain_m_per_px = 0.081;
  } else {
    vo.yaw_gain_deg_per_px = 0.24;  // 57 deg across 240 odometry pixels
    vo.speed_gain_m_per_px = 0.076;
  }
  s.evaluation = world == "suburb" ? RoadConfig() : world == "park" ? AerialConfig() : IndoorConfig();
  s.evaluation.er_distance_m = s.evaluation.pr_distance_m = setup.route.place_tolerance_m;
  return s;
}

// Levenshtein distance, for "did you mean".
size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

void ReadBounds(const YAML::Node& n, const std::string& file, const Scenario& s, std::vector<Bound>* bounds) {
  if (!n.IsMap()) throw ScenarioError(Where(file, n.Mark()) + ": bounds: must be a mapping metric: {min, max}");
  bounds->clear();
  const std::vector<std::string> known = MetricPaths(s);
  for (const auto& kv : n) {
    Bound b;
    b.metric = kv.first.as<std::string>();
    // A misspelt path must fail now, not as a NaN after the whole run.
    if (std::find(known.begin(), known.end(), b.metric) == known.end()) {
      // The suggestion: a path ending in the same name ("recall" -> "precision_recall.recall"),
      // else the nearest by spelling.
      const std::string leaf = b.metric.substr(b.metric.rfind('.') + 1);
      auto cost = [&](const std::string& path) {
        const bool same_leaf = path.size() > leaf.size() && path.compare(path.size() - leaf.size(), leaf.size(), leaf) == 0 &&
                               path[path.size() - leaf.size() - 1] == '.';
        return same_leaf ? 0 : 1 + EditDistance(b.metric, path);
      };
      const auto nearest = std::min_element(known.begin(), known.end(),
                                            [&](const auto& x, const auto& y) { return cost(x) < cost(y); });
      const bool fusion_off = b.metric.rfind("fusion.", 0) == 0 && !s.slam.params.fusion.enabled;
      throw ScenarioError(Where(file, kv.first.Mark()) + ": bounds." + b.metric + ": names no metric" +
                          (fusion_off ? " (fusion.* needs slam.params.fusion.enabled)" : "") + "; did you mean '" +
                          *nearest + "'? (docs/evaluation.md lists them)");
    }
    Reader r(kv.second, "bounds." + b.metric, file);
    if (!kv.second.IsMap()) r.Fail(kv.second, "bounds." + b.metric, "must be {min: x} and/or {max: y}");
    r.Field("min", b.min);
    r.Field("max", b.max);
    r.Finish();
    if (!(b.min <= b.max)) r.Fail(kv.second, "bounds." + b.metric, "min is above max");
    bounds->push_back(b);
  }
}

}  // namespace

Scenario WorldScenario(const std::string& world) {
  Scenario s = WorldDefaults(world, "");
  s.name = world;
  s.description = "Defaults of world " + world + " for three minutes.";
  s.duration_s = 180;
  return s;
}

Scenario DefaultScenario() {
  Scenario s = WorldDefaults("park", "");
  s.name = "default";
  s.description = "Built-in default: Milford et al. 2011's quadrotor with two 170-degree cameras flying "
                  "loops over the park for three minutes.";
  s.duration_s = 180;
  s.world_seed = 0;
  return s;
}

void RejectDuplicateKeys(const YAML::Node& node, const std::string& file) {
  if (node.IsMap()) {
    std::map<std::string, YAML::Mark> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) throw ScenarioError(Where(file, kv.first.Mark()) + ": a key must be a plain name");
      const auto [it, fresh] = seen.emplace(kv.first.Scalar(), kv.first.Mark());
      if (!fresh) {
        throw ScenarioError(Where(file, kv.first.Mark()) + ": " + kv.first.Scalar() + ": key repeated (first at line " +
                            std::to_string(it->second.line + 1) + ")");
      }
      RejectDuplicateKeys(kv.second, file);
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) RejectDuplicateKeys(item, file);
  }
}

Scenario ParseScenario(const std::string& text, const std::string& source,
                       const std::filesystem::path& base_dir) {
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(Where(source, e.mark) + ": malformed YAML: " + e.msg);
  }
  RejectDuplicateKeys(doc, source);
  if (!doc.IsMap()) throw ScenarioError(source + ": a scenario file is a mapping of fields");

  // The world (and its route) decide the defaults everything else overrides: read them first.
  std::string world = "park", route;
  {
    Reader pre(doc, "", source);
    pre.Group("world", [&](Reader& g) {
      g.Field("name", world);
      std::string ignored;
      g.Field("variant", ignored);
      std::uint64_t seed = 0;
      g.Field("seed", seed);
    });
    pre.Group("route", [&](Reader& g) {
      g.Field("name", route);
      for (const auto* k : {"waypoints", "closed", "corner_radius_m", "speed_m_per_s", "variation"}) g.Raw(k);
    });
  }
  Scenario s;
  try {
    s = WorldDefaults(world, route);
  } catch (const ScenarioError& e) {
    throw ScenarioError(source + ": world: " + e.what());
  }
  s.name = std::filesystem::path(source).stem().string();

  Reader r(doc, "", source);
  ScenarioFields(r, s);
  // slam: preset first (it resets every parameter), then the listed parameters.
  if (const auto slam = r.Raw("slam")) {
    Reader g(*slam, "slam", source);
    // Only a preset the file names resets the parameters (the world's VO calibration too).
    std::string preset;
    g.Choice("preset", preset, {"aerial", "road"});
    if (!preset.empty()) s.slam.params = ratslam::PresetByName(preset);
    g.Field("camera", s.slam.camera);
    g.Choice("odometry", s.slam.odometry, {"visual", "wheel"});
    if (const auto p = g.Raw("params")) ApplySlamParams(*p, "slam.params", source, &s.slam.params);
    g.Finish();
  }
  if (const auto b = r.Raw("bounds")) ReadBounds(*b, source, s, &s.bounds);
  r.Finish();
  if (!s.after.empty() && s.after.is_relative() && !base_dir.empty()) s.after = base_dir / s.after;
  Validate(s, source);
  return s;
}

Scenario LoadScenario(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ScenarioError(file.string() + ": cannot read the scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  Scenario s = ParseScenario(text.str(), file.string(), file.parent_path());
  s.source = file;
  return s;
}

std::string EffectiveYaml(const Scenario& scenario) {
  Scenario s = scenario;  // the field lists take non-const references
  YAML::Emitter out;
  out << YAML::BeginMap;
  Writer w(out);
  ScenarioFields(w, s);
  out << YAML::Key << "slam" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "preset" << YAML::Value << s.slam.params.preset;
  out << YAML::Key << "camera" << YAML::Value << YAML::DoubleQuoted << s.slam.camera;
  out << YAML::Key << "odometry" << YAML::Value << s.slam.odometry;
  json params = ratslam::ToJson(s.slam.params);
  params.erase("preset");
  out << YAML::Key << "params" << YAML::Value;
  EmitJson(out, params);
  out << YAML::EndMap;
  out << YAML::Key << "bounds" << YAML::Value << YAML::BeginMap;
  for (const auto& b : s.bounds) {
    out << YAML::Key << b.metric << YAML::Value << YAML::Flow << YAML::BeginMap;
    if (b.min > -1e300) out << YAML::Key << "min" << YAML::Value << YamlNumber(b.min);
    if (b.max < 1e300) out << YAML::Key << "max" << YAML::Value << YamlNumber(b.max);
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  out << YAML::EndMap;
  return std::string("# Effective scenario: every field with the value the run used.\n") + out.c_str() + "\n";
}

namespace {

void Merge(YAML::Node base, const YAML::Node& over, const std::string& key) {
  if (over.IsMap() && base.IsMap()) {
    for (const auto& kv : over) {
      const std::string k = kv.first.as<std::string>();
      if (base[k]) {
        Merge(base[k], kv.second, k);
      } else {
        base[k] = kv.second;
      }
    }
  } else if (key == "events" && over.IsSequence() && base.IsSequence()) {
    for (const auto& e : over) base.push_back(e);
  } else {
    base = over;  // assigns into the document (yaml-cpp's reference semantics)
  }
}

}  // namespace

Scenario OverlayScenario(const Scenario& base, const std::string& overlay_yaml, const std::string& source) {
  YAML::Node doc = YAML::Load(EffectiveYaml(base));
  YAML::Node over;
  try {
    over = YAML::Load(overlay_yaml);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(Where(source, e.mark) + ": malformed YAML: " + e.msg);
  }
  RejectDuplicateKeys(over, source);
  if (!over.IsNull()) {
    if (!over.IsMap()) throw ScenarioError(source + ": an overlay is a mapping of scenario fields");
    Merge(doc, over, "");
  }
  YAML::Emitter out;
  out << doc;
  Scenario s = ParseScenario(out.c_str(), source);
  s.source = base.source;
  return s;
}

sim::SimulationConfig SimulationOf(const Scenario& s, const std::filesystem::path& asset_dir) {
  sim::SimulationConfig c = s.simulation;
  c.seed = s.random_seed;
  AttachWorld(s.world, s.world_seed, s.world_variant, asset_dir, &c);
  return c;
}

double MetricValue(const json& metrics, const std::string& path) {
  const json* at = &metrics;
  size_t pos = 0;
  while (true) {
    const size_t dot = path.find('.', pos);
    const std::string key = path.substr(pos, dot == std::string::npos ? std::string::npos : dot - pos);
    if (!at->is_object() || !at->contains(key)) return std::numeric_limits<double>::quiet_NaN();
    at = &(*at)[key];
    if (dot == std::string::npos) break;
    pos = dot + 1;
  }
  if (at->is_number()) return at->get<double>();
  if (at->is_boolean()) return at->get<bool>() ? 1 : 0;
  return std::numeric_limits<double>::quiet_NaN();
}

std::vector<std::string> MetricPaths(const Scenario& s) {
  EvaluationResult shape;
  shape.config = s.evaluation;
  shape.map.emplace();
  shape.coverage.emplace();  // the runner scores every run's coverage
  json m = ToJson(shape);
  m.erase("config");  // the rule, not a result
  if (s.slam.params.fusion.enabled) {
    // fusion.json, as the run's fusion recorder writes it (tools/cli/fusion_recorder.cpp).
    json w = json::object();
    for (const auto& sensor : s.slam.params.fusion.sensors) w[sensor.name] = 0;
    m["fusion"] = {{"tolerance_m", 0},
                   {"frames", 0},
                   {"lit", {{"frames", 0}, {"mean_weight", w}}},
                   {"dark", {{"frames", 0}, {"mean_weight", w}, {"recall", 0}, {"recall_any", 0},
                             {"on_lit_experience", 0}}},
                   {"cross_lighting", {{"links", 0}, {"links_correct", 0}, {"correct_share", 0}}},
                   {"super_templates", 0},
                   {"super_templates_lit", 0}};
  }
  std::vector<std::string> out;
  const std::function<void(const json&, const std::string&)> walk = [&](const json& j, const std::string& path) {
    if (j.is_object()) {
      for (const auto& [k, v] : j.items()) walk(v, path.empty() ? k : path + "." + k);
    } else if (j.is_number() || j.is_boolean() || j.is_null()) {
      out.push_back(path);
    }
  };
  walk(m, "");
  return out;
}

std::vector<BoundCheck> CheckBounds(const std::vector<Bound>& bounds, const json& metrics) {
  std::vector<BoundCheck> out;
  for (const auto& b : bounds) {
    BoundCheck c;
    c.bound = b;
    c.value = MetricValue(metrics, b.metric);
    c.pass = !std::isnan(c.value) && c.value >= b.min && c.value <= b.max;
    out.push_back(c);
  }
  return out;
}

}  // namespace ratsim::scenarios
