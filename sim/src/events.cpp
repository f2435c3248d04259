#include "ratsim/sim/events.h"

#include <algorithm>
#include <iterator>

#include "ratsim/sim/world.h"

namespace ratsim::sim {
namespace {

std::string KnownKinds() {
  std::string known;
  for (const EventKindEntry& k : kEventKinds) {
    known += (known.empty() ? "" : ", ") + std::string(k.name);
  }
  return known;
}

}  // namespace

const char* EventKindName(EventKind kind) {
  for (const EventKindEntry& k : kEventKinds) {
    if (k.kind == kind) return k.name;
  }
  return "unknown";
}

std::vector<std::string> EventKindNames() {
  std::vector<std::string> names;
  for (const EventKindEntry& k : kEventKinds) names.emplace_back(k.name);
  return names;
}

EventKind EventKindByName(const std::string& name) {
  for (const EventKindEntry& k : kEventKinds) {
    if (name == k.name) return k.kind;
  }
  throw SimError("event: unknown kind '" + name + "' (" + KnownKinds() + ")");
}

FrameFault FrameFaultByName(const std::string& name) {
  for (FrameFault f : {FrameFault::kDropped, FrameFault::kNoiseBands, FrameFault::kTearing,
                       FrameFault::kFrozen, FrameFault::kColourShift, FrameFault::kSnow}) {
    if (name == FrameFaultName(f)) return f;
  }
  throw SimError("event frame_fault: unknown fault '" + name +
                 "' (dropped, noise_bands, tearing, frozen, colour_shift, snow)");
}

std::string Label(const Event& e) {
  return EventKindName(e.kind) + (e.target.empty() ? "" : ":" + e.target);
}

EventSchedule::EventSchedule(std::vector<Event> events) : events_(std::move(events)) {
  for (const Event& e : events_) {
    if (!(e.end > e.start)) {
      throw SimError(std::string("event ") + EventKindName(e.kind) + ": end must be after start");
    }
    if (e.kind == EventKind::kFrameFault) FrameFaultByName(e.target);
  }
}

std::vector<const Event*> EventSchedule::Active(double time_s, long lap) const {
  std::vector<const Event*> active;
  for (const Event& e : events_) {
    const double at = e.by_lap ? static_cast<double>(lap) : time_s;
    if (at >= e.start && at < e.end) active.push_back(&e);
  }
  return active;
}

std::vector<std::string> SilencedSensors(const std::vector<const Event*>& active) {
  std::vector<std::string> silent;
  for (const Event* e : active) {
    if (e->kind == EventKind::kSilent) silent.push_back(e->target);
  }
  return silent;
}

bool IsSilenced(const std::vector<std::string>& silenced, const std::string& name) {
  return std::find(silenced.begin(), silenced.end(), name) != silenced.end();
}

}  // namespace ratsim::sim
