// Parameter structs of the RatSLAM stack. Defaults come from the papers' tables (aerial: Milford
// et al. 2011; road: Milford & Wyeth 2010; docs/papers.md) and, where the papers defer to earlier
// RatSLAM work, from OpenRatSLAM's published defaults. Each struct lists its fields once in Visit(): that single
// list drives loading, saving and printing (see ratslam/io/params_json.h), so a new field touches
// one place.
#pragma once

#include <string>
#include <vector>

namespace ratslam {

// Visual odometry by two-patch tracking (Milford et al. 2011, eq. 1-4; Milford & Wyeth 2010,
// sec. 4.1).
struct VisualOdometryParams {
  int image_width_px = 240;   // frames are resized to this before patch tracking
  int image_height_px = 200;
  int patch_size_px = 32;     // r
  int offset_range_px = 10;   // rho
  double yaw_gain_deg_per_px = 0.67;  // zeta
  double speed_gain_m_per_px = 0.05;  // v
  // Patch centres as fractions of the image size. A (yaw) looks at the far scene near the
  // horizon, B (speed) at the ground flowing under the vehicle.
  double patch_a_center_x = 0.5;
  double patch_a_center_y = 0.3;
  double patch_b_center_x = 0.5;
  double patch_b_center_y = 0.75;
  // Texture test: a patch is too flat to track (sky, blank wall, smooth asphalt) when its mean
  // absolute difference between neighbouring pixels along the axis it measures (x for A, y for
  // B), divided by its mean brightness, is below this. On a flat patch every offset matches
  // about equally well and the winner is noise (up to +-rho px). 0 switches the test off.
  // Off by default (the papers' odometry): holding the last motion over flat patches made the
  // lab's map worse (lab_short 1.19 -> 1.97 m RMS, 436 of 1,739 frames flat) and the park's
  // (2.03 -> 2.59 m). The suburb world sets 0.015 (docs/maps.md): there yaw patches below 0.013
  // (sky over a bare horizon) erred by 2.3 deg a frame, those above by 0.02-0.08 deg.
  double min_patch_texture = 0;
  // What a rejected patch reports: true = the last motion measured on a textured patch (the
  // vehicle's speed and turn rate change little over a frame), false = no motion. On the suburb
  // tour both give the same map (262 / 261 m); holding keeps the heading error smaller on the
  // way (max 67 against 83 deg) and does not stop the vehicle when the speed patch is flat.
  bool hold_motion_when_flat = true;

  template <class V>
  void Visit(V&& v) {
    v("image_width_px", image_width_px, "width of the odometry image");
    v("image_height_px", image_height_px, "height of the odometry image");
    v("patch_size_px", patch_size_px, "r: odometry patch size");
    v("offset_range_px", offset_range_px, "rho: patch offset range");
    v("yaw_gain_deg_per_px", yaw_gain_deg_per_px, "zeta: yaw gain");
    v("speed_gain_m_per_px", speed_gain_m_per_px, "v: translational speed gain");
    v("patch_a_center_x", patch_a_center_x, "yaw patch centre, fraction of width");
    v("patch_a_center_y", patch_a_center_y, "yaw patch centre, fraction of height");
    v("patch_b_center_x", patch_b_center_x, "speed patch centre, fraction of width");
    v("patch_b_center_y", patch_b_center_y, "speed patch centre, fraction of height");
    v("min_patch_texture", min_patch_texture,
      "texture test: least mean neighbour difference / mean brightness of a patch (0: off)");
    v("hold_motion_when_flat", hold_motion_when_flat,
      "a flat patch reports the last textured motion (false: no motion)");
  }
};

// Visual templates, local view cells and visual expectation (Milford et al. 2011, eq. 5-8).
struct ViewTemplateParams {
  int template_size_px = 32;       // templates are template_size_px^2
  int subframe_px = 24;            // s
  int offset_range_px = 4;         // sigma
  double blur_radius_px = 5;       // Gaussian blur radius, applied at the odometry resolution
  double default_threshold = 0.06; // T_D (Milford et al. 2011 sweeps 0.03 - 0.15)
  double max_threshold_factor = 2; // T_M = factor * T_D
  bool expectation = true;
  int expectation_range = 5;       // mu
  double expectation_increment = 0.1;  // psi
  // false: psi is added to T as is (the papers' text); true: psi * T_D is added.
  bool expectation_increment_relative = false;
  double threshold_decay = 0.02;   // alpha, per frame
  // Corrupted-frame gate: a frame is corrupted when its contrast is too low (black, white,
  // uniform) or it differs by more than corrupt_threshold both from the previous frame and from
  // the last accepted one (so one bad frame does not also reject the good frame after it).
  bool corrupted_gate = true;
  double corrupt_threshold = 0.2;
  double min_contrast = 0.02;      // std of the blurred 32x32 image, intensities in [0, 1]
  // Share of the frame's intensity std that survives the blur and reduction to 32x32. Pixel
  // noise (interference "snow") keeps about 0.1 whatever its amplitude, a scene most of it.
  double min_structure = 0.2;

  template <class V>
  void Visit(V&& v) {
    v("template_size_px", template_size_px, "template side length");
    v("subframe_px", subframe_px, "s: template sub frame size");
    v("offset_range_px", offset_range_px, "sigma: template offset range");
    v("blur_radius_px", blur_radius_px, "Gaussian blur radius at odometry resolution");
    v("default_threshold", default_threshold, "T_D: default recognition threshold");
    v("max_threshold_factor", max_threshold_factor, "T_M / T_D");
    v("expectation", expectation, "visual expectation on/off");
    v("expectation_range", expectation_range, "mu: expectation range, templates");
    v("expectation_increment", expectation_increment, "psi: expectation increment per frame");
    v("expectation_increment_relative", expectation_increment_relative,
      "psi is relative to T_D");
    v("threshold_decay", threshold_decay, "alpha: per-frame threshold decay");
    v("corrupted_gate", corrupted_gate, "reject corrupted frames");
    v("corrupt_threshold", corrupt_threshold, "frame-to-frame difference that flags corruption");
    v("min_contrast", min_contrast, "minimum intensity std of an accepted frame");
    v("min_structure", min_structure, "minimum share of the frame's std left after blurring");
  }
};

// Pose cell attractor network (OpenRatSLAM defaults).
struct PoseCellParams {
  int dim_xy = 21;
  int dim_th = 36;
  double cell_size_m = 1.0;         // metres of travel per x'/y' cell
  int excite_dim = 7;               // excitatory kernel side, cells
  int inhibit_dim = 5;              // inhibitory kernel side, cells
  double excite_sigma_cells = 1.0;
  double inhibit_sigma_cells = 2.0;
  double global_inhibition = 0.00002;
  double inject_energy = 0.15;
  double view_active_decay = 1.0;   // decay added to a view cell each time it is re-activated
  double view_restore = 0.05;       // per-frame restore of that decay
  int inject_min_template_age = 10; // templates younger than this many templates do not inject
  int decode_radius_cells = 3;      // window of the circular-mean decoding around the peak

  template <class V>
  void Visit(V&& v) {
    v("dim_xy", dim_xy, "cells along x' and y'");
    v("dim_th", dim_th, "cells along theta'");
    v("cell_size_m", cell_size_m, "metres per x'/y' cell");
    v("excite_dim", excite_dim, "excitatory kernel size, cells");
    v("inhibit_dim", inhibit_dim, "inhibitory kernel size, cells");
    v("excite_sigma_cells", excite_sigma_cells, "excitatory Gaussian sigma, cells");
    v("inhibit_sigma_cells", inhibit_sigma_cells, "inhibitory Gaussian sigma, cells");
    v("global_inhibition", global_inhibition, "global inhibition per step");
    v("inject_energy", inject_energy, "energy injected by an active view cell");
    v("view_active_decay", view_active_decay, "view cell decay increment on re-activation");
    v("view_restore", view_restore, "view cell decay restore per frame");
    v("inject_min_template_age", inject_min_template_age,
      "templates younger than this many templates do not inject");
    v("decode_radius_cells", decode_radius_cells, "best-pose decoding window radius, cells");
  }
};

// Experience map (OpenRatSLAM defaults).
struct ExperienceMapParams {
  double delta_pc_threshold = 2.0;  // pose cell distance that makes a new experience, cells
  double correction = 0.5;          // relaxation gain per link
  int loops = 10;                   // relaxation iterations per frame
  // Above 0: the map counts as settled once a pass moves no pose by more than this (metres for
  // positions, radians for headings), and relaxation then runs no pass until an experience
  // or link is added, so a frame on a settled map costs nothing here however large it has grown.
  // 0: every frame relaxes until a pass moves no pose by a single bit (closed loops never get
  // there: they end in a cycle of the last bits). 1e-9 keeps every pose within about 0.2 um of
  // the bitwise map's on the CI scenarios (docs/benchmarks.md, "Relaxation").
  double settle_tolerance = 1e-9;
  // Link corrections a frame at most, over all its passes; 0: no limit. A map whose `loops`
  // passes need more goes on where the frame stopped (a pass then spans frames), so a frame's
  // relaxation costs at most this many corrections (~24 ns each) however large the map grows.
  // 100,000 keeps every pass of every shipped scenario at its own length (the largest,
  // suburb_weeks_later after suburb_day1, ends with 4,342 links: 86,840 a frame at 20 passes);
  // docs/benchmarks.md, "Growth with the work".
  int max_link_updates = 100000;

  template <class V>
  void Visit(V&& v) {
    v("delta_pc_threshold", delta_pc_threshold, "pose cell distance for a new experience");
    v("correction", correction, "graph relaxation correction gain");
    v("loops", loops, "graph relaxation iterations per frame");
    v("settle_tolerance", settle_tolerance,
      "largest pose move of a pass (m, rad) at which relaxation stops until the map grows (0: bitwise)");
    v("max_link_updates", max_link_updates,
      "link corrections a frame at most; a longer pass goes on next frame (0: no limit)");
  }
};

// One sensor of the multi-sensor fusion (the fusion paper): any sensor that delivers a fixed-length
// vector of readings. Readings are divided by max_reading and clamped to [0, 1] before matching, so
// a camera pixel (max 255) and a laser range (max 8 m) become comparable.
struct SensorSpec {
  std::string name;          // key of its readings in FrameInput::sensors: letters, digits, _ -
  int length = 0;            // values per reading
  double sthresh = 0.1;      // per-element mean absolute difference below which a match is familiar
  double max_reading = 1;    // largest possible reading, in the sensor's units

  template <class V>
  void Visit(V&& v) {
    v("name", name, "sensor name, the key of its readings");
    v("length", length, "values per reading");
    v("sthresh", sthresh, "sthresh: familiar below this mean absolute difference");
    v("max_reading", max_reading, "readings are divided by this");
  }
};

// The sensor list as one value, "name:length:sthresh:max_reading" entries joined by ',': the form
// JSON, scenario files, --set and printouts carry, so every consumer of the parameters can pass
// it on as a plain string. Numbers are written so that they read back exactly.
std::string FormatSensors(const std::vector<SensorSpec>& sensors);
// Throws std::invalid_argument naming the malformed entry.
std::vector<SensorSpec> ParseSensors(const std::string& text);

// The Pioneer robot of the fusion paper as the simulator's lab robot carries it: Kinect depth 12x9
// (0.5-4.5 m), SICK-like laser (181 beams, 8 m), 8 front sonars (5 m), Kinect RGB 12x9 grey; the
// paper's Table 1 sthresh.
std::vector<SensorSpec> PioneerLabSensors();

// Multi-sensor fusion with dynamic sensor weighting (the fusion paper; docs/fusion.md). When
// enabled, weighted super templates replace the visual templates as the local view cells.
struct FusionParams {
  bool enabled = false;
  bool dynamic_weights = true;    // false: every sensor weight stays 1 (the paper's comparison)
  bool expectation = true;        // template expectation v(i,j) in the coherence (paper: always)
  // false: every sensor learns a template every learn_interval_frames frames (the paper);
  // true: each sensor learns only when its reading is novel, cross-indexed (paper sec. 6.2).
  bool novelty_learning = false;
  int learn_interval_frames = 1;  // fixed learning rate
  // Novelty learning: a sensor learns when its nearest template is at least this fraction of its
  // sthresh away. Below 1 so that templates are dense enough for a match to say where it is.
  double novelty_fraction = 0.5;
  double k1 = 0.95;               // recognition rate filter
  double k2 = 0.95;               // sensor coherence filter
  double k3 = 0.95;               // sensor weight filter
  double super_threshold = 0.07;  // S: weighted mean difference above which a super template is learnt
  int recency_frames = 50;        // sigma: templates younger than this are not recognised
  double dthresh_m = 0.5;         // experience-map distance within which two matches agree
  double srecall = 0.15;          // expected and matched template agree below this difference
  // Below this best mean coherence no sensor has a consensus to be trusted over the others, and
  // weights drift to 1 as when most sensors see the unfamiliar.
  double min_coherence = 0.01;
  std::vector<SensorSpec> sensors = PioneerLabSensors();

  template <class V>
  void Visit(V&& v) {
    v("enabled", enabled, "super templates replace the visual templates");
    v("dynamic_weights", dynamic_weights, "weight sensors by coherence (false: all weights 1)");
    v("expectation", expectation, "template expectation v(i,j) in the coherence");
    v("novelty_learning", novelty_learning, "learn sensor templates only when novel");
    v("learn_interval_frames", learn_interval_frames, "fixed rate: a template every N frames");
    v("novelty_fraction", novelty_fraction, "novelty learning: learn beyond this share of sthresh");
    v("k1", k1, "k1: recognition rate filter");
    v("k2", k2, "k2: sensor coherence filter");
    v("k3", k3, "k3: sensor weight filter");
    v("super_threshold", super_threshold, "S: super template matching threshold");
    v("recency_frames", recency_frames, "sigma: recency threshold, frames");
    v("dthresh_m", dthresh_m, "dthresh: location match threshold");
    v("srecall", srecall, "srecall: recall check threshold");
    v("min_coherence", min_coherence, "best mean coherence below which weights drift to 1");
    v.List("sensors", sensors, "the fused sensors");
  }
};

struct PipelineParams {
  std::string preset = "aerial";
  VisualOdometryParams odometry;
  ViewTemplateParams templates;
  PoseCellParams pose_cells;
  ExperienceMapParams experience_map;
  FusionParams fusion;

  template <class V>
  void Visit(V&& v) {
    v("preset", preset, "preset the defaults came from");
    v.Group("odometry", odometry);
    v.Group("templates", templates);
    v.Group("pose_cells", pose_cells);
    v.Group("experience_map", experience_map);
    v.Group("fusion", fusion);
  }
};

// Milford et al. 2011 (quadrotor, 240x200, 5 loops).
PipelineParams AerialPreset();
// Milford & Wyeth 2010 (car windshield camera, 320x240), OpenRatSLAM's St Lucia back end.
PipelineParams RoadPreset();
// By name: "aerial" or "road". Throws std::invalid_argument naming the preset otherwise.
PipelineParams PresetByName(const std::string& name);
std::vector<std::string> PresetNames();

// Throws std::invalid_argument naming the first field out of range ("templates.subframe_px ...").
void Validate(const PipelineParams& params);
// The fusion group alone, fields named "fusion.k1", "fusion.sensors.laser.length", ...
void Validate(const FusionParams& params);

}  // namespace ratslam
