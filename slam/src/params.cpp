#include "ratslam/params.h"

#include <cmath>
#include <iomanip>
#include <locale>
#include <set>
#include <sstream>
#include <stdexcept>

namespace ratslam {

PipelineParams AerialPreset() {
  PipelineParams p;  // the struct defaults are Milford et al. 2011's Table I
  p.preset = "aerial";
  return p;
}

PipelineParams RoadPreset() {
  PipelineParams p;
  p.preset = "road";
  // Milford & Wyeth 2010, Table 1.
  p.odometry.image_width_px = 320;
  p.odometry.image_height_px = 240;
  p.odometry.yaw_gain_deg_per_px = 0.19;
  p.odometry.speed_gain_m_per_px = 0.21;
  p.templates.subframe_px = 30;
  p.templates.offset_range_px = 1;
  p.templates.expectation_range = 20;
  p.templates.default_threshold = 0.045;  // the operating point of Milford & Wyeth 2010's headline result
  // OpenRatSLAM's St Lucia (suburban road) settings for the back end.
  p.pose_cells.dim_xy = 30;
  p.pose_cells.cell_size_m = 2.0;
  p.pose_cells.view_restore = 0.04;
  p.experience_map.delta_pc_threshold = 1.0;
  p.experience_map.loops = 20;
  return p;
}

std::vector<SensorSpec> PioneerLabSensors() {
  // Table 1: sthresh kinect 0.07, laser 0.07, sonar 0.15, camera 0.15.
  return {{"kinect", 108, 0.07, 4.5},
          {"laser", 181, 0.07, 8.0},
          {"sonar", 8, 0.15, 5.0},
          {"camera", 108, 0.15, 255.0}};
}

namespace {

// Shortest decimal form that reads back to the same double.
std::string Exact(double v) {
  for (int precision = 1; precision <= 17; ++precision) {
    std::ostringstream s;
    s.imbue(std::locale::classic());
    s << std::setprecision(precision) << v;
    if (std::stod(s.str()) == v) return s.str();
  }
  return std::to_string(v);
}

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

}  // namespace

std::string FormatSensors(const std::vector<SensorSpec>& sensors) {
  std::string out;
  for (const SensorSpec& s : sensors) {
    if (!out.empty()) out += ',';
    out += s.name + ':' + std::to_string(s.length) + ':' + Exact(s.sthresh) + ':' + Exact(s.max_reading);
  }
  return out;
}

std::vector<SensorSpec> ParseSensors(const std::string& text) {
  std::vector<SensorSpec> out;
  if (Trim(text).empty()) return out;
  std::stringstream entries(text);
  std::string entry;
  while (std::getline(entries, entry, ',')) {
    entry = Trim(entry);
    std::vector<std::string> parts;
    std::stringstream fields(entry);
    for (std::string f; std::getline(fields, f, ':');) parts.push_back(Trim(f));
    const std::string which = "sensor " + std::to_string(out.size()) + " '" + entry + "'";
    if (parts.size() != 4) throw std::invalid_argument(which + " is not name:length:sthresh:max_reading");
    SensorSpec s;
    s.name = parts[0];
    size_t used = 0;
    try {
      s.length = std::stoi(parts[1], &used);
      if (used != parts[1].size()) throw std::invalid_argument("");
      s.sthresh = std::stod(parts[2], &used);
      if (used != parts[2].size()) throw std::invalid_argument("");
      s.max_reading = std::stod(parts[3], &used);
      if (used != parts[3].size()) throw std::invalid_argument("");
    } catch (const std::logic_error&) {
      throw std::invalid_argument(which + ": length, sthresh and max_reading must be numbers");
    }
    out.push_back(s);
  }
  return out;
}

std::vector<std::string> PresetNames() { return {"aerial", "road"}; }

PipelineParams PresetByName(const std::string& name) {
  if (name == "aerial") return AerialPreset();
  if (name == "road") return RoadPreset();
  throw std::invalid_argument("unknown preset '" + name + "' (known: aerial, road)");
}

namespace {

// Collects the first violated constraint as "group.field: problem".
class Checker {
 public:
  template <class T>
  void operator()(const char* name, T& value, const char*) {
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(value)) Fail(prefix_ + name, "is not finite");
    }
  }
  template <class S>
  void Group(const char* name, S& s) {
    const std::string saved = prefix_;
    prefix_ += std::string(name) + ".";
    s.Visit(*this);
    prefix_ = saved;
  }
  template <class S>
  void List(const char* name, std::vector<S>& list, const char*) {
    for (size_t i = 0; i < list.size(); ++i) Group((std::string(name) + "." + std::to_string(i)).c_str(), list[i]);
  }
  void Fail(const std::string& field, const std::string& problem) {
    if (error.empty()) error = field + " " + problem;
  }
  std::string error;

 private:
  std::string prefix_;  // "group." while visiting a group, so fields are named in full
};

template <class T>
std::string Str(T v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

void Validate(const PipelineParams& params) {
  PipelineParams p = params;
  Checker c;
  p.Visit(c);
  auto require = [&](bool ok, const std::string& field, const std::string& problem) {
    if (!ok) c.Fail(field, problem);
  };
  const auto& o = p.odometry;
  // Upper limits keep every allocation bounded (docs/reliability.md lists them).
  require(o.image_width_px >= 16 && o.image_height_px >= 16 && o.image_width_px <= 4096 && o.image_height_px <= 4096,
          "odometry.image_width_px/height_px", "must be in [16, 4096]");
  require(o.patch_size_px >= 4 && o.patch_size_px <= 4096, "odometry.patch_size_px", "must be in [4, 4096]");
  // The search costs (2 * offset + 1) patch comparisons a frame: 256 keeps a frame's work bounded.
  require(o.offset_range_px >= 0 && o.offset_range_px <= 256, "odometry.offset_range_px", "must be in [0, 256]");
  // Sums in 64 bits: every check runs, the out-of-range values too, and must not overflow.
  require(int64_t{o.patch_size_px} + 2 * int64_t{o.offset_range_px} <= std::min(o.image_width_px, o.image_height_px),
          "odometry.patch_size_px", "plus 2 * offset_range_px must fit in the odometry image");
  for (double f : {o.patch_a_center_x, o.patch_a_center_y, o.patch_b_center_x, o.patch_b_center_y}) {
    require(f >= 0 && f <= 1, "odometry.patch_*_center_*", "must lie in [0, 1]");
  }
  // Neighbour differences over the mean brightness reach at most 2 (0 beside 255).
  require(o.min_patch_texture >= 0 && o.min_patch_texture <= 2, "odometry.min_patch_texture", "must lie in [0, 2]");
  const auto& t = p.templates;
  require(t.template_size_px >= 4 && t.template_size_px <= 256, "templates.template_size_px",
          "must be in [4, 256]");
  require(t.subframe_px >= 1 && t.offset_range_px >= 0 && t.subframe_px <= 256 && t.offset_range_px <= 256,
          "templates.subframe_px", "and offset_range_px must be in [1, 256] and [0, 256]");
  require(int64_t{t.subframe_px} + 2 * int64_t{t.offset_range_px} <= t.template_size_px, "templates.subframe_px",
          "+ 2 * offset_range_px = " + Str(int64_t{t.subframe_px} + 2 * int64_t{t.offset_range_px}) +
              " exceeds template_size_px " + Str(t.template_size_px));
  require(t.blur_radius_px >= 0 && t.blur_radius_px <= 64, "templates.blur_radius_px", "must be in [0, 64]");
  require(t.default_threshold > 0 && t.default_threshold <= 1, "templates.default_threshold",
          "must be in (0, 1]");
  require(t.max_threshold_factor >= 1, "templates.max_threshold_factor", "must be >= 1");
  require(t.expectation_range >= 0 && t.expectation_range <= 100000, "templates.expectation_range",
          "must be in [0, 100000]");
  require(t.expectation_increment >= 0, "templates.expectation_increment", "must be >= 0");
  require(t.threshold_decay >= 0 && t.threshold_decay <= 1, "templates.threshold_decay",
          "must be in [0, 1]");
  require(t.corrupt_threshold > 0, "templates.corrupt_threshold", "must be > 0");
  require(t.min_contrast >= 0, "templates.min_contrast", "must be >= 0");
  require(t.min_structure >= 0 && t.min_structure <= 1, "templates.min_structure",
          "must be in [0, 1]");
  const auto& pc = p.pose_cells;
  // 128 x 128 x 180 cells: four activity buffers of 94 MB in all (seeds: 21 x 21 x 36).
  require(pc.dim_xy >= 3 && pc.dim_xy <= 128, "pose_cells.dim_xy", "must be in [3, 128], got " + Str(pc.dim_xy));
  require(pc.dim_th >= 3 && pc.dim_th <= 180, "pose_cells.dim_th", "must be in [3, 180], got " + Str(pc.dim_th));
  require(pc.excite_dim % 2 == 1 && pc.excite_dim <= pc.dim_xy && pc.excite_dim <= pc.dim_th,
          "pose_cells.excite_dim", "must be odd and no larger than the network");
  require(pc.inhibit_dim % 2 == 1 && pc.inhibit_dim <= pc.dim_xy && pc.inhibit_dim <= pc.dim_th,
          "pose_cells.inhibit_dim", "must be odd and no larger than the network");
  require(pc.excite_sigma_cells > 0 && pc.inhibit_sigma_cells > 0, "pose_cells.*_sigma_cells",
          "must be > 0");
  require(pc.cell_size_m > 0, "pose_cells.cell_size_m", "must be > 0");
  require(pc.global_inhibition >= 0, "pose_cells.global_inhibition", "must be >= 0");
  require(pc.inject_energy >= 0, "pose_cells.inject_energy", "must be >= 0");
  require(pc.decode_radius_cells >= 0 && 2 * int64_t{pc.decode_radius_cells} + 1 <= pc.dim_xy,
          "pose_cells.decode_radius_cells", "window must fit in the network");
  const auto& em = p.experience_map;
  require(em.delta_pc_threshold > 0, "experience_map.delta_pc_threshold", "must be > 0");
  require(em.correction >= 0 && em.correction <= 0.5, "experience_map.correction",
          "must be in [0, 0.5]");
  require(em.loops >= 0 && em.loops <= 10000, "experience_map.loops", "must be in [0, 10000]");
  require(em.settle_tolerance >= 0 && em.settle_tolerance <= 1, "experience_map.settle_tolerance",
          "must be in [0, 1]");
  require(em.max_link_updates >= 0, "experience_map.max_link_updates", "must be >= 0 (0: no limit)");
  if (c.error.empty()) {
    try {
      Validate(p.fusion);
    } catch (const std::invalid_argument& e) {
      c.error = e.what();
    }
  }
  if (!c.error.empty()) throw std::invalid_argument(c.error);
}

void Validate(const FusionParams& params) {
  FusionParams p = params;
  Checker c;
  c.Group("fusion", p);
  auto require = [&](bool ok, const std::string& field, const std::string& problem) {
    if (!ok) c.Fail("fusion." + field, problem);
  };
  for (auto [name, k] : {std::pair{"k1", p.k1}, {"k2", p.k2}, {"k3", p.k3}}) {
    require(k >= 0 && k <= 1, name, "must be in [0, 1], got " + Str(k));
  }
  require(p.learn_interval_frames >= 1 && p.learn_interval_frames <= 1000000000, "learn_interval_frames",
          "must be in [1, 1e9]");
  require(p.novelty_fraction > 0 && p.novelty_fraction <= 1, "novelty_fraction",
          "must be in (0, 1], got " + Str(p.novelty_fraction));
  require(p.super_threshold > 0 && p.super_threshold <= 1, "super_threshold",
          "must be in (0, 1], got " + Str(p.super_threshold));
  require(p.recency_frames >= 0 && p.recency_frames <= 1000000000, "recency_frames", "must be in [0, 1e9]");
  require(p.sensors.size() <= 64, "sensors", "at most 64 sensors");
  require(p.dthresh_m > 0, "dthresh_m", "must be > 0");
  require(p.srecall > 0 && p.srecall <= 1, "srecall", "must be in (0, 1], got " + Str(p.srecall));
  require(p.min_coherence >= 0 && p.min_coherence <= 1, "min_coherence", "must be in [0, 1]");
  require(!p.enabled || !p.sensors.empty(), "sensors", "must list at least one sensor when fusion.enabled");
  std::set<std::string> names;
  for (size_t i = 0; i < p.sensors.size(); ++i) {
    const SensorSpec& s = p.sensors[i];
    const std::string field = "sensors." + std::to_string(i) + ".";
    const std::string which = " (sensor '" + s.name + "')";
    require(!s.name.empty(), field + "name", "must not be empty");
    require(s.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                     "0123456789_-") == std::string::npos,
            field + "name", "may hold only letters, digits, '_' and '-'" + which);
    require(s.name.find_first_not_of("0123456789") != std::string::npos, field + "name",
            "must not be a number (numbers address sensors by index)" + which);
    require(names.insert(s.name).second, field + "name", "repeats an earlier sensor" + which);
    require(s.length >= 1 && s.length <= (1 << 20), field + "length",
            "must be in [1, 1048576], got " + Str(s.length) + which);
    require(s.sthresh > 0 && s.sthresh <= 1, field + "sthresh",
            "must be in (0, 1], got " + Str(s.sthresh) + which);
    require(s.max_reading > 0, field + "max_reading", "must be > 0, got " + Str(s.max_reading) + which);
  }
  if (!c.error.empty()) throw std::invalid_argument(c.error);
}

}  // namespace ratslam
