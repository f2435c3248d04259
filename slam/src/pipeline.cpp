#include "ratslam/pipeline.h"

#include <time.h>

#include <cmath>
#include <istream>
#include <ostream>
#include <stdexcept>

#include "ratslam/image.h"
#include "params_binary.h"

namespace ratslam {
namespace {

// CPU time of the calling thread, ms (FrameResult::cpu_ms).
double ThreadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

}  // namespace

Pipeline::Pipeline(const PipelineParams& params)
    : params_((Validate(params), params)),
      templates_(params.templates),
      search_(params.templates),
      fusion_(params.fusion),
      vo_(params.odometry),
      pose_cells_(params.pose_cells),
      map_(params.experience_map) {}

FrameResult Pipeline::Process(const FrameInput& input) {
  if (input.odometry && (!std::isfinite(input.odometry->translation_m) ||
                         !std::isfinite(input.odometry->rotation_rad))) {
    throw std::invalid_argument("odometry is not finite");
  }
  FrameResult r;
  r.frame = frame_;
  r.timestamp_s = input.timestamp_s;

  // 1. Local view: gate, recall or learn.
  cv::Mat gray;
  const bool timed = input.measure_stage_cpu;
  double t = timed ? ThreadCpuMs() : 0;
  // Adds the CPU time since the last mark to *stage_ms.
  auto mark = [&t, timed](double* stage_ms) {
    if (!timed) return;
    const double now = ThreadCpuMs();
    *stage_ms += now - t;
    t = now;
  };
  if (!params_.fusion.enabled) {
    gray = ToGray(input.image, params_.odometry.image_width_px, params_.odometry.image_height_px);
    const PreparedFrame prepared = templates_.Prepare(gray);
    mark(&r.cpu_ms.view_prepare);
    r.view = templates_.Process(prepared, frame_, &search_);
    r.corrupted = r.view.corrupted;
    r.frame_difference = r.view.frame_difference;
  } else {
    // Fused super templates. The visual corrupted-frame gate does not apply: a sensor that
    // delivers nonsense is what the weighting is for.
    if (!input.image.empty()) {
      gray = ToGray(input.image, params_.odometry.image_width_px, params_.odometry.image_height_px);
    } else if (!input.odometry) {
      throw std::invalid_argument("fusion: a frame needs an image (visual odometry) or odometry");
    }
    r.fusion = fusion_.Process(input.sensors, [this](int id, double* x, double* y) {
      if (id < 0 || id >= map_.size()) return false;
      *x = map_.experience(id).x_m;
      *y = map_.experience(id).y_m;
      return true;
    });
    r.view.id = r.fusion.super_id;
    r.view.learnt = r.fusion.super_learnt;
    r.view.best_id = r.fusion.super_best_id;
    r.view.score = r.fusion.super_distance;
    r.view.threshold = params_.fusion.super_threshold;
  }
  mark(&r.cpu_ms.view_match);

  // 2. Self-motion. A corrupted frame is not shown to visual odometry, so the next good frame
  // is compared with the last good one.
  if (!r.corrupted && !gray.empty()) {
    if (input.odometry && !input.measure_visual_odometry) {
      vo_.Observe(gray);  // unused: remember the frame only
    } else {
      const VisualOdometryResult vo = vo_.Process(gray);
      r.vo_valid = vo.valid;
      r.vo = vo.odometry;
      if (vo.valid) {
        r.vo_texture_a = vo.patch_a_texture;
        r.vo_texture_b = vo.patch_b_texture;
        r.vo_flat_a = vo.patch_a_flat;
        r.vo_flat_b = vo.patch_b_flat;
      }
    }
  }
  r.external_odometry = input.odometry.has_value();
  r.odometry = r.external_odometry ? *input.odometry : r.vo;
  mark(&r.cpu_ms.odometry);

  // 3. Pose cells: view injection, attractor dynamics, path integration, decoding.
  for (ViewCell& cell : view_cells_) {
    cell.decay = std::max(params_.pose_cells.view_active_decay,
                          cell.decay - params_.pose_cells.view_restore);
  }
  if (!r.corrupted && !r.view.learnt) InjectView(r.view.id);
  pose_cells_.Step();
  pose_cells_.PathIntegrate(r.odometry.translation_m, r.odometry.rotation_rad);
  r.pose_cells = pose_cells_.BestPose();
  mark(&r.cpu_ms.pose_cells);

  // 4. Experience map.
  map_.Integrate(r.odometry.translation_m, r.odometry.rotation_rad);
  if (!r.corrupted) {
    if (r.view.learnt) {
      view_cells_.push_back({r.pose_cells, params_.pose_cells.view_active_decay, {}});
    }
    UpdateExperience(r.view.id, r.pose_cells, &r);
    current_view_ = r.view.id;
  }
  // Sensor templates learnt this frame belong to the experience the frame ended in.
  if (params_.fusion.enabled) fusion_.LinkLearnt(map_.current());
  map_.Relax(params_.experience_map.loops);

  r.experience_id = map_.current();
  if (r.experience_id >= 0) {
    const Experience& e = map_.experience(r.experience_id);
    r.experience_x_m = e.x_m, r.experience_y_m = e.y_m, r.experience_th_rad = e.th_rad;
  }
  map_.CurrentPose(&r.map_x_m, &r.map_y_m, &r.map_th_rad);
  r.templates = ViewCount();
  r.experiences = map_.size();
  r.links = static_cast<int>(map_.links().size());
  mark(&r.cpu_ms.map);
  ++frame_;
  return r;
}

int Pipeline::ViewCount() const {
  return params_.fusion.enabled ? fusion_.super_templates() : templates_.size();
}

void Pipeline::InjectView(int template_id) {
  // Recently learnt templates do not inject: their pose-cell link is what the packet already
  // says. A view that stays active fades (OpenRatSLAM's decay), so a robot parked in front of
  // one scene does not pin the packet forever.
  if (template_id >= ViewCount() - params_.pose_cells.inject_min_template_age) return;
  ViewCell& cell = view_cells_[template_id];
  if (template_id == current_view_) cell.decay += params_.pose_cells.view_active_decay;
  const double energy =
      params_.pose_cells.inject_energy * (30.0 - std::exp(1.2 * cell.decay)) / 30.0;
  if (energy > 0) pose_cells_.Inject(cell.pose, energy);
}

void Pipeline::UpdateExperience(int template_id, const PoseCellPose& best, FrameResult* r) {
  ViewCell& cell = view_cells_[template_id];
  const double threshold = params_.experience_map.delta_pc_threshold;
  auto create = [&] {
    const int id = map_.Create(best, template_id);
    cell.experiences.push_back(id);
    r->experience_created = true;
  };
  if (map_.current() < 0 || cell.experiences.empty()) {
    create();
    return;
  }
  const Experience& current = map_.experience(map_.current());
  if (template_id == current_view_ && pose_cells_.Distance(best, current.pose_cells) <= threshold) {
    return;  // same view, same place: stay
  }
  // Closest experience of this view in pose-cell space, other than the current one.
  int closest = -1;
  double closest_distance = std::numeric_limits<double>::infinity();
  for (int id : cell.experiences) {
    if (id == map_.current()) continue;
    const double d = pose_cells_.Distance(best, map_.experience(id).pose_cells);
    if (d < closest_distance) {
      closest_distance = d;
      closest = id;
    }
  }
  if (closest >= 0 && closest_distance < threshold) {
    map_.MoveTo(closest);
  } else {
    create();
  }
}

namespace {
// 2: parameters and state of the multi-sensor fusion added. 3: sections with CRCs.
constexpr char kMagicPrefix[] = "RATSLAM-STATE-";
constexpr char kMagic[] = "RATSLAM-STATE-3\n";
constexpr char kWhat[] = "map state";

// Builds a section with fill(BinaryWriter&) and writes it.
template <class Fill>
void Section(std::ostream& out, const char (&tag)[5], Fill fill) {
  SectionBuilder b;
  fill(b.writer());
  WriteSection(out, tag, b.payload());
}

// Reads the next section and parses it with parse(BinaryReader&), which must use all of it.
template <class Parse>
void Section(std::istream& in, const char (&tag)[5], Parse parse) {
  SectionParser p(ReadSection(in, tag, kWhat), tag);
  parse(p.reader());
  p.Done();
}
}  // namespace

void Pipeline::Save(std::ostream& out) const {
  out.write(kMagic, sizeof(kMagic) - 1);
  Section(out, "PARA", [&](BinaryWriter& w) {
    PipelineParams p = params_;
    WriteParams(w, p);
  });
  Section(out, "HEAD", [&](BinaryWriter& w) {
    w.Write(frame_);
    w.Write<int32_t>(current_view_);
  });
  Section(out, "TMPL", [&](BinaryWriter& w) { templates_.Save(w); });
  Section(out, "FUSN", [&](BinaryWriter& w) { fusion_.Save(w); });
  Section(out, "VIEW", [&](BinaryWriter& w) {
    w.Write<uint64_t>(view_cells_.size());
    for (const ViewCell& c : view_cells_) {
      w.Write(c.pose.x); w.Write(c.pose.y); w.Write(c.pose.th); w.Write(c.decay);
      std::vector<int32_t> ids(c.experiences.begin(), c.experiences.end());
      w.WriteVector(ids);
    }
  });
  Section(out, "VODO", [&](BinaryWriter& w) { vo_.Save(w); });
  Section(out, "PCEL", [&](BinaryWriter& w) { pose_cells_.Save(w); });
  Section(out, "EMAP", [&](BinaryWriter& w) { map_.Save(w); });
  WriteSection(out, "END.", "");
  if (!out) throw std::runtime_error("could not write map state");
}

Pipeline Pipeline::Load(std::istream& in) {
  std::string magic(sizeof(kMagic) - 1, '\0');
  in.read(magic.data(), static_cast<std::streamsize>(magic.size()));
  if (!in || magic.rfind(kMagicPrefix, 0) != 0) throw std::runtime_error("not a RatSLAM map state file");
  if (magic != kMagic) {
    throw std::runtime_error("map state format " + magic.substr(sizeof(kMagicPrefix) - 1, 1) +
                             " (from another ratsim version); this one reads format 3");
  }
  PipelineParams params;
  Section(in, "PARA", [&](BinaryReader& r) { ReadParams(r, params); });
  try {
    Validate(params);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("map state parameters: ") + e.what());
  }
  Pipeline p(params);
  Section(in, "HEAD", [&](BinaryReader& r) {
    r.Read(p.frame_);
    p.current_view_ = r.Read<int32_t>();
  });
  Section(in, "TMPL", [&](BinaryReader& r) { p.templates_.Load(r); });
  Section(in, "FUSN", [&](BinaryReader& r) { p.fusion_.Load(r); });
  Section(in, "VIEW", [&](BinaryReader& r) {
    p.view_cells_.assign(r.Count(32), ViewCell{});
    for (ViewCell& c : p.view_cells_) {
      r.Read(c.pose.x); r.Read(c.pose.y); r.Read(c.pose.th); r.Read(c.decay);
      const std::vector<int32_t> ids = r.ReadVector<int32_t>();
      c.experiences.assign(ids.begin(), ids.end());
    }
  });
  Section(in, "VODO", [&](BinaryReader& r) { p.vo_.Load(r); });
  Section(in, "PCEL", [&](BinaryReader& r) { p.pose_cells_.Load(r); });
  Section(in, "EMAP", [&](BinaryReader& r) { p.map_.Load(r); });
  if (!ReadSection(in, "END.", kWhat).empty()) throw std::runtime_error("map state corrupt: end section not empty");
  if (in.peek() != std::char_traits<char>::eof()) throw std::runtime_error("map state corrupt: bytes after the end");
  if (static_cast<int>(p.view_cells_.size()) != p.ViewCount() || p.current_view_ >= p.ViewCount()) {
    throw std::runtime_error("map state corrupt: view cells disagree with templates");
  }
  for (const ViewCell& c : p.view_cells_) {
    for (int id : c.experiences) {
      if (id < 0 || id >= p.map_.size()) throw std::runtime_error("map state corrupt: experience id");
    }
  }
  for (int i = 0; i < p.fusion_.sensor_count(); ++i) {
    for (int t = 0; t < p.fusion_.templates(i); ++t) {
      const int id = p.fusion_.template_experience(i, t);
      if (id < -1 || id >= p.map_.size()) {
        throw std::runtime_error("map state corrupt: fusion template experience id");
      }
    }
  }
  return p;
}

}  // namespace ratslam
