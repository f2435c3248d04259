#include "ratslam/experience_map.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace ratslam {


ExperienceMap::ExperienceMap(const ExperienceMapParams& params) : params_(params) {}

void ExperienceMap::Integrate(double translation_m, double rotation_rad) {
  // Turn, then move along the new heading: the order the odometry model of RatSLAM uses.
  heading_rad_ = WrapPi(heading_rad_ + rotation_rad);
  dx_m_ += translation_m * std::cos(heading_rad_);
  dy_m_ += translation_m * std::sin(heading_rad_);
}

void ExperienceMap::CurrentPose(double* x_m, double* y_m, double* th_rad) const {
  if (current_ < 0) {
    *x_m = dx_m_;
    *y_m = dy_m_;
  } else {
    *x_m = experiences_[current_].x_m + dx_m_;
    *y_m = experiences_[current_].y_m + dy_m_;
  }
  *th_rad = heading_rad_;
}

int ExperienceMap::Create(const PoseCellPose& pose_cells, int template_id) {
  Experience e;
  CurrentPose(&e.x_m, &e.y_m, &e.th_rad);
  e.pose_cells = pose_cells;
  e.template_id = template_id;
  experiences_.push_back(e);
  settled_ = false;
  pass_clean_ = false;
  const int id = size() - 1;
  if (current_ >= 0) AddLink(current_, id);
  current_ = id;
  dx_m_ = dy_m_ = 0;
  heading_rad_ = experiences_[id].th_rad;
  return id;
}

void ExperienceMap::MoveTo(int id) {
  if (id < 0 || id >= size()) throw std::out_of_range("experience id");
  if (id == current_) return;
  if (current_ >= 0 && !Linked(current_, id)) AddLink(current_, id);
  current_ = id;
  dx_m_ = dy_m_ = 0;
  heading_rad_ = experiences_[id].th_rad;
}

bool ExperienceMap::Linked(int a, int b) const {
  for (int l : experiences_[a].links) {
    if ((links_[l].from == a && links_[l].to == b) || (links_[l].from == b && links_[l].to == a)) {
      return true;
    }
  }
  return false;
}

void ExperienceMap::AddLink(int from, int to) {
  // The measurement is the dead reckoning since `from` was current, in from's frame.
  const Experience& f = experiences_[from];
  Link l;
  l.from = from;
  l.to = to;
  l.distance_m = std::hypot(dx_m_, dy_m_);
  l.heading_rad = l.distance_m > 0 ? WrapPi(std::atan2(dy_m_, dx_m_) - f.th_rad) : 0.0;
  l.facing_rad = WrapPi(heading_rad_ - f.th_rad);
  links_.push_back(l);
  settled_ = false;
  pass_clean_ = false;
  const int id = static_cast<int>(links_.size()) - 1;
  experiences_[from].links.push_back(id);
  experiences_[to].links.push_back(id);
}

namespace {
// Bitwise: +0.0 -> -0.0 is a change (0.0 == -0.0 would miss it).
uint64_t Bits(double v) {
  uint64_t u;
  std::memcpy(&u, &v, sizeof u);
  return u;
}
}  // namespace

void ExperienceMap::BeginPass() {
  pass_moved_bits_ = 0;
  pass_clean_ = true;
  if (params_.settle_tolerance > 0) {
    pass_start_.resize(experiences_.size());
    for (size_t i = 0; i < experiences_.size(); ++i) {
      pass_start_[i] = {experiences_[i].x_m, experiences_[i].y_m, experiences_[i].th_rad};
    }
  }
}

void ExperienceMap::EndPass() {
  ++relax_passes_;
  link_cursor_ = 0;
  // The pass is a function of the poses alone: unchanged poses repeat it exactly. With a
  // tolerance, the net move of each pose over the pass counts (a loop whose links disagree
  // keeps correcting every link by the same amount both ways at its balance). A pass the map
  // grew during (one spanning frames) settles nothing: its start lacks the new poses.
  const double tolerance = params_.settle_tolerance;
  bool within = pass_clean_ && tolerance > 0 && pass_start_.size() == experiences_.size();
  for (size_t i = 0; within && i < experiences_.size(); ++i) {
    const Experience& e = experiences_[i];
    const std::array<double, 3>& s0 = pass_start_[i];
    within = std::abs(e.x_m - s0[0]) <= tolerance && std::abs(e.y_m - s0[1]) <= tolerance &&
             std::abs(WrapPi(e.th_rad - s0[2])) <= tolerance;
  }
  settled_ = pass_clean_ && (pass_moved_bits_ == 0 || within);
}

void ExperienceMap::Relax(int loops) {
  if (loops <= 0) return;
  const int64_t n = static_cast<int64_t>(links_.size());
  // This frame's work in link corrections: `loops` whole passes, or the budget.
  int64_t work = loops * std::max<int64_t>(n, 1);
  const int64_t budget = params_.max_link_updates;
  if (budget > 0 && work > budget) {
    work = budget;
    ++relax_frames_limited_;
  }
  const double c = params_.correction;
  int passes = 0;  // completed this frame
  while (work > 0) {
    if (settled_) {
      relax_passes_skipped_ += std::max(0, loops - passes);
      return;
    }
    if (link_cursor_ == 0) BeginPass();
    const int64_t end = std::min(n, link_cursor_ + work);
    work -= std::max<int64_t>(end - link_cursor_, 1);  // a map without links: an empty pass
    uint64_t moved = pass_moved_bits_;  // OR of old ^ new bits of every pose value this pass
    for (; link_cursor_ < end; ++link_cursor_) {
      const Link& l = links_[link_cursor_];
      Experience& a = experiences_[l.from];
      Experience& b = experiences_[l.to];
      // Where the link says b should be, and how far b is from it.
      const double px = a.x_m + l.distance_m * std::cos(a.th_rad + l.heading_rad);
      const double py = a.y_m + l.distance_m * std::sin(a.th_rad + l.heading_rad);
      const double ex = (b.x_m - px) * c, ey = (b.y_m - py) * c;
      const double ax = a.x_m + ex, ay = a.y_m + ey;
      moved |= (Bits(ax) ^ Bits(a.x_m)) | (Bits(ay) ^ Bits(a.y_m));
      a.x_m = ax;
      a.y_m = ay;
      const double bx = b.x_m - ex, by = b.y_m - ey;
      moved |= (Bits(bx) ^ Bits(b.x_m)) | (Bits(by) ^ Bits(b.y_m));
      b.x_m = bx;
      b.y_m = by;
      const double eth = WrapPi(b.th_rad - (a.th_rad + l.facing_rad)) * c;
      const double ath = WrapPi(a.th_rad + eth);
      moved |= Bits(ath) ^ Bits(a.th_rad);
      a.th_rad = ath;
      const double bth = WrapPi(b.th_rad - eth);
      moved |= Bits(bth) ^ Bits(b.th_rad);
      b.th_rad = bth;
    }
    pass_moved_bits_ = moved;
    if (link_cursor_ == n) {
      EndPass();
      ++passes;
    }
  }
}

size_t ExperienceMap::MemoryBytes() const {
  size_t bytes = experiences_.capacity() * sizeof(Experience) + links_.capacity() * sizeof(Link);
  for (const Experience& e : experiences_) bytes += e.links.capacity() * sizeof(int);
  bytes += pass_start_.capacity() * sizeof(pass_start_[0]);
  return bytes;
}

void ExperienceMap::Save(BinaryWriter& w) const {
  w.Tag("EM03");  // EM02 (EM01 with the settled flag) with the pass in progress
  w.Write<uint64_t>(experiences_.size());
  for (const Experience& e : experiences_) {
    w.Write(e.x_m); w.Write(e.y_m); w.Write(e.th_rad);
    w.Write(e.pose_cells.x); w.Write(e.pose_cells.y); w.Write(e.pose_cells.th);
    w.Write<int32_t>(e.template_id);
  }
  w.Write<uint64_t>(links_.size());
  for (const Link& l : links_) {
    w.Write<int32_t>(l.from); w.Write<int32_t>(l.to);
    w.Write(l.distance_m); w.Write(l.heading_rad); w.Write(l.facing_rad);
  }
  w.Write<int32_t>(current_);
  w.Write(dx_m_); w.Write(dy_m_); w.Write(heading_rad_);
  w.Write<uint8_t>(settled_ ? 1 : 0);
  // A pass the budget cut short (max_link_updates): where it stopped, and what it has seen.
  w.Write<uint64_t>(static_cast<uint64_t>(link_cursor_));
  w.Write<uint8_t>(pass_clean_ ? 1 : 0);
  w.Write<uint64_t>(pass_moved_bits_);
  const size_t starts = link_cursor_ > 0 ? pass_start_.size() : 0;
  w.Write<uint64_t>(starts);
  for (size_t i = 0; i < starts; ++i) {
    w.Write(pass_start_[i][0]); w.Write(pass_start_[i][1]); w.Write(pass_start_[i][2]);
  }
}

void ExperienceMap::Load(BinaryReader& r) {
  r.ExpectTag("EM03");
  settled_ = false;
  experiences_.assign(r.Count(64), Experience{});
  for (Experience& e : experiences_) {
    r.Read(e.x_m); r.Read(e.y_m); r.Read(e.th_rad);
    r.Read(e.pose_cells.x); r.Read(e.pose_cells.y); r.Read(e.pose_cells.th);
    e.template_id = r.Read<int32_t>();
  }
  links_.assign(r.Count(32), Link{});
  const int n = size();
  for (Link& l : links_) {
    l.from = r.Read<int32_t>(); l.to = r.Read<int32_t>();
    r.Read(l.distance_m); r.Read(l.heading_rad); r.Read(l.facing_rad);
    if (l.from < 0 || l.from >= n || l.to < 0 || l.to >= n) {
      throw std::runtime_error("map state corrupt: link to a missing experience");
    }
  }
  for (size_t i = 0; i < links_.size(); ++i) {
    experiences_[links_[i].from].links.push_back(static_cast<int>(i));
    experiences_[links_[i].to].links.push_back(static_cast<int>(i));
  }
  current_ = r.Read<int32_t>();
  if (current_ < -1 || current_ >= n) throw std::runtime_error("map state corrupt: current experience");
  r.Read(dx_m_); r.Read(dy_m_); r.Read(heading_rad_);
  const auto settled = r.Read<uint8_t>();
  if (settled > 1) throw std::runtime_error("map state corrupt: settled flag");
  settled_ = settled == 1;
  const uint64_t cursor = r.Read<uint64_t>();
  if (cursor >= links_.size() && cursor != 0) {
    throw std::runtime_error("map state corrupt: relaxation cursor past the links");
  }
  link_cursor_ = static_cast<int64_t>(cursor);
  const auto clean = r.Read<uint8_t>();
  if (clean > 1) throw std::runtime_error("map state corrupt: pass flag");
  pass_clean_ = clean == 1;
  pass_moved_bits_ = r.Read<uint64_t>();
  pass_start_.assign(r.Count(24), {});
  // A clean pass under way has every pose's start; one the map grew during, fewer.
  const bool clean_pass = link_cursor_ > 0 && pass_clean_ && params_.settle_tolerance > 0;
  const bool sizes_ok = clean_pass ? pass_start_.size() == experiences_.size()
                                   : pass_start_.size() <= experiences_.size();
  if (!sizes_ok || (link_cursor_ == 0 && !pass_start_.empty())) {
    throw std::runtime_error("map state corrupt: pass start poses");
  }
  for (auto& p : pass_start_) {
    r.Read(p[0]); r.Read(p[1]); r.Read(p[2]);
  }
}

}  // namespace ratslam
