#include "cli/mcap_recorder.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <fmt/format.h>

namespace ratsim {
namespace {

using mcap::Time;

// Map publishing: the whole map (relaxation moves every node), at most this often.
constexpr std::uint64_t kMapPeriodNs = 1000000000;
constexpr double kNodeSizeM = 0.3;

mcap::SensorStreamOptions RunStreamOptions() {
  mcap::SensorStreamOptions o;
  // JPEG: a 640x480 frame encodes in ~2 ms where PNG takes ~15; a run is watched, not measured.
  o.image = mcap::SensorStreamOptions::Image::kJpeg;
  // Half resolution, JPEG 80: full-size images and depth cost a 640x480 run ~20 % of its time.
  o.jpeg_quality = 80;
  o.image_step = o.depth_step = 2;
  return o;
}


std::string Color(double r, double g, double b) {
  return fmt::format(R"({{"r":{},"g":{},"b":{},"a":1}})", r, g, b);
}

std::string Point(double x, double y) {
  return fmt::format(R"({{"x":{},"y":{},"z":0}})", JsonNumberText(x), JsonNumberText(y));
}

std::string Line(const std::string& points, const std::string& color) {
  return fmt::format(R"({{"type":2,"pose":{},"thickness":0.05,"scale_invariant":false,"points":[{}],)"
                     R"("color":{},"colors":[],"indices":[]}})",
                     mcap::Pose(geometry::Pose3{}), points, color);
}

std::string Entity(std::uint64_t ns, const std::string& id, const std::string& body) {
  return fmt::format(R"({{"timestamp":{},"frame_id":"map","id":"{}","lifetime":{{"sec":0,"nsec":0}},)"
                     R"("frame_locked":false,"metadata":[],{}}})",
                     Time(ns), id, body);
}

}  // namespace

OrderedWorker::OrderedWorker(std::size_t depth) : depth_(depth), thread_([this] { Loop(); }) {}

OrderedWorker::~OrderedWorker() {
  try {
    Finish();
  } catch (...) {
    // The run failed already, or Finish() reported it.
  }
}

void OrderedWorker::Post(std::function<void()> task) {
  std::unique_lock<std::mutex> lock(m_);
  full_.wait(lock, [&] { return q_.size() < depth_ || error_; });
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  q_.push_back(std::move(task));
  ready_.notify_one();
}

void OrderedWorker::Finish() {
  {
    std::lock_guard<std::mutex> lock(m_);
    done_ = true;
    ready_.notify_one();
  }
  if (thread_.joinable()) thread_.join();
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void OrderedWorker::Loop() {
  for (;;) {
    std::function<void()> task;
    {
      std::unique_lock<std::mutex> lock(m_);
      ready_.wait(lock, [&] { return !q_.empty() || done_; });
      if (q_.empty()) return;
      task = std::move(q_.front());
      q_.pop_front();
      full_.notify_one();
    }
    try {
      task();
    } catch (...) {
      std::lock_guard<std::mutex> lock(m_);
      if (!error_) error_ = std::current_exception();
      q_.clear();  // what follows would write after the failure
      full_.notify_one();
    }
  }
}

McapRecorder::McapRecorder(const std::filesystem::path& file, const scenarios::Scenario& scenario,
                           const scenarios::RatSlamSystem* ratslam)
    : loop_link_min_frames_(scenario.evaluation.loop_link_min_frames),
      ratslam_(ratslam),
      writer_(file),
      topics_(writer_),
      sensors_(topics_, RunStreamOptions()) {}

void McapRecorder::StreamOpened(const scenarios::Phase&, const sim::StreamInfo& info) {
  // A copy: the worker may still write this phase's frames after its source is gone.
  info_ = std::make_shared<const sim::StreamInfo>(info);
  frame_period_ns_ = info.frame_rate_hz > 0 ? mcap::Nanoseconds(1 / info.frame_rate_hz) : 100000000;
  worker_.Post([this] { sensors_.ResetMounts(); });
  phase_start_ = true;
}

void McapRecorder::FrameArrived(const scenarios::Phase&, const sim::SensorFrame& frame) {
  // A later phase restarts its clock: its times are moved to follow the previous phase's.
  if (phase_start_ && any_frame_ && Ns(frame.time_s) <= last_ns_) {
    offset_ns_ = last_ns_ + frame_period_ns_ - mcap::Nanoseconds(std::max(0.0, frame.time_s));
    worker_.Post([this, ns = offset_ns_] { sensors_.set_time_offset_ns(ns); });
  }
  phase_start_ = false;
  if (!map_placed_) {
    // RatSLAM's map starts at its origin, heading 0, where the vehicle starts.
    const sim::TruthState& v = frame.vehicle;
    worker_.Post([this, T = geometry::PlanarPose3(v.x_m, v.y_m, v.z_m, v.yaw_rad())] { sensors_.AddTransform("world", "map", T); });
    map_placed_ = true;
  }
  // Encoding and compression run on the worker; the frame is copied, pixels included (~2 MB at
  // 640x480 RGB-D), since the simulator owns its buffers.
  auto copy = std::make_shared<sim::SensorFrame>(frame);
  for (sim::CameraSample& c : copy->cameras) {
    c.bgr = c.bgr.clone();
    c.depth_m = c.depth_m.clone();
  }
  worker_.Post([this, copy, info = info_] { sensors_.Frame(*copy, *info); });
  any_frame_ = true;
  last_ns_ = std::max(last_ns_, Ns(frame.time_s));  // IMU samples are no later than their frame
}

void McapRecorder::FrameDecided(const scenarios::FrameContext& c) {
  const std::uint64_t ns = Ns(c.frame.time_s);
  Decision(c, ns);
  MapOutputs(c, ns);
}

void McapRecorder::Decision(const scenarios::FrameContext& c, std::uint64_t ns) {
  const scenarios::PlaceDecision& d = c.decision;
  int template_id = d.place_id, experience = -1, templates = -1, experiences = -1, links = -1;
  bool learnt = d.new_place, created = false;
  double score = NAN, threshold = NAN;
  if (ratslam_) {
    const ratslam::FrameResult& r = ratslam_->last_result();
    template_id = r.view.id;
    learnt = r.view.learnt;
    score = r.view.score;
    threshold = r.view.threshold;
    experience = r.experience_id;
    created = r.experience_created;
    templates = r.templates, experiences = r.experiences, links = r.links;
  }
  const bool recalled = !d.undecided && template_id >= 0 && !learnt;
  Write("/ratslam/decision", "ratsim.PlaceDecision", ns,
        fmt::format(R"({{"timestamp":{},"frame":{},"stream_index":{},"place_id":{},"new_place":{},)"
                    R"("undecided":{},"template_id":{},"template_learnt":{},"recalled":{},)"
                    R"("template_score":{},"template_threshold":{},"experience_id":{},)"
                    R"("experience_created":{},"templates":{},"experiences":{},"links":{}}})",
                    Time(ns), c.observation.frame, c.frame.index, d.place_id, d.new_place,
                    d.undecided, template_id, learnt, recalled, JsonNumberText(score),
                    JsonNumberText(threshold), experience, created, templates, experiences, links));
}

void McapRecorder::MapOutputs(const scenarios::FrameContext& c, std::uint64_t ns) {
  std::optional<scenarios::PoseEstimate> pose = c.decision.pose;
  if (ratslam_) {
    const ratslam::FrameResult& r = ratslam_->last_result();
    pose = scenarios::PoseEstimate{r.map_x_m, r.map_y_m, r.map_th_rad};
    if (r.experience_created && r.experience_id >= 0) {
      created_frame_.resize(std::max<std::size_t>(created_frame_.size(), r.experience_id + 1), -1);
      created_frame_[r.experience_id] = c.observation.frame;
    }
    LoopClosures(ns);
    map_dirty_ = map_dirty_ || r.experience_created || ratslam_->pipeline().experience_map().links().size() != links_seen_;
  }
  if (pose) {
    Write("/ratslam/pose", "foxglove.PoseInFrame", ns,
                  fmt::format(R"({{"timestamp":{},"frame_id":"map","pose":{}}})", Time(ns),
                              mcap::Pose(geometry::PlanarPose3(pose->x_m, pose->y_m, 0, pose->yaw_rad))));
  }
  if (map_dirty_ && (!map_published_ || ns >= map_published_ns_ + kMapPeriodNs)) PublishMap(ns);
}

// Links new since the last frame: one joining experiences created far apart is a loop closure
// (the evaluation's rule, loop_link_min_frames).
void McapRecorder::LoopClosures(std::uint64_t ns) {
  const auto& links = ratslam_->pipeline().experience_map().links();
  for (; loop_link_.size() < links.size();) {
    const ratslam::Link& l = links[loop_link_.size()];
    const auto created = [&](int id) { return id >= 0 && id < int(created_frame_.size()) ? created_frame_[id] : -1; };
    const std::int64_t a = created(l.from), b = created(l.to);
    const bool loop = a >= 0 && b >= 0 && std::llabs(a - b) >= loop_link_min_frames_;
    loop_link_.push_back(loop);
    if (!loop) continue;
    Write("/ratslam/events", "foxglove.Log", ns,
                  mcap::LogJson(ns, mcap::LogLevel::kInfo,
                                fmt::format("loop closure: experience {} -> {} (created at frames {} and {})", l.from,
                                            l.to, a, b),
                                "ratsim.ratslam"));
  }
}

// The whole map as two entities: experiences (spheres; red where a loop closes) and links.
void McapRecorder::PublishMap(std::uint64_t ns) {
  const ratslam::ExperienceMap& map = ratslam_->pipeline().experience_map();
  std::vector<bool> on_loop(map.experiences().size(), false);
  std::string odometric, loops;
  for (std::size_t i = 0; i < map.links().size(); ++i) {
    const ratslam::Link& l = map.links()[i];
    const auto& a = map.experience(l.from);
    const auto& b = map.experience(l.to);
    std::string& out = i < loop_link_.size() && loop_link_[i] ? loops : odometric;
    out += (out.empty() ? "" : ",") + Point(a.x_m, a.y_m) + "," + Point(b.x_m, b.y_m);
    if (&out == &loops) on_loop[l.from] = on_loop[l.to] = true;
  }
  std::string spheres;
  for (std::size_t i = 0; i < map.experiences().size(); ++i) {
    const auto& e = map.experiences()[i];
    spheres += fmt::format(R"({}{{"pose":{},"size":{{"x":{},"y":{},"z":{}}},"color":{}}})", spheres.empty() ? "" : ",",
                           mcap::Pose(geometry::PlanarPose3(e.x_m, e.y_m, 0, e.th_rad)), kNodeSizeM, kNodeSizeM, kNodeSizeM,
                           on_loop[i] ? Color(0.9, 0.1, 0.1) : Color(0.1, 0.4, 0.9));
  }
  const std::string lines = Line(odometric, Color(0.6, 0.6, 0.6)) + "," + Line(loops, Color(0.9, 0.1, 0.1));
  Write("/ratslam/experience_map", "foxglove.SceneUpdate", ns,
                fmt::format(R"({{"deletions":[],"entities":[{},{}]}})",
                            Entity(ns, "experiences", fmt::format(R"("spheres":[{}],"cubes":[],"lines":[])", spheres)),
                            Entity(ns, "links", fmt::format(R"("spheres":[],"cubes":[],"lines":[{}])", lines))));
  links_seen_ = map.links().size();
  map_dirty_ = false;
  map_published_ = true;
  map_published_ns_ = ns;
}

void McapRecorder::Write(const char* topic, const char* schema, std::uint64_t ns, std::string json) {
  worker_.Post([this, topic, schema, ns, json = std::move(json)] { topics_.Write(topic, schema, ns, json); });
}

void McapRecorder::AddMetrics(const scenarios::RunResult&, nlohmann::json*) {
  if (ratslam_ && (map_dirty_ || !map_published_) && any_frame_) PublishMap(last_ns_);
  worker_.Finish();
  writer_.Close();
}

std::string McapRecorder::Summary() const {
  return fmt::format("mcap: {} ({} messages, {:.1f} MB; open in Foxglove)\n", writer_.path().filename().string(),
                     writer_.messages(), writer_.bytes_written() / 1e6);
}

}  // namespace ratsim
