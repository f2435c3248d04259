// Scripted events: what a scenario's `events:` list changes, and when. The kinds are a closed set,
// named once in kEventKinds below; scenario files are parsed to EventKind where they are read.
//
//   EventSchedule schedule({Event{EventKind::kLightsOff, 10, 20}});
//   for (const Event* e : schedule.Active(t_s, lap)) { ... }
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "ratsim/sim/sensor_frame.h"

namespace ratsim::sim {

enum class EventKind : std::uint8_t {
  kLightsOff,     // every light off, real darkness (the sky too)
  kLightGain,     // every light times `value` (dimming; 0 is not darkness: see lights.h)
  kSun,           // light `target` points along (x, y, z) = vector, colour times value
  kInterference,  // radio-link interference knob = value (see RadioLinkConfig)
  kFrameFault,    // every camera frame gets fault `target` (a FrameFaultName), probability value
  kSilent,        // sensor `target` delivers nothing
};

// The one table of kinds and their names in scenario files (and in SensorFrame::active_events).
struct EventKindEntry {
  EventKind kind;
  const char* name;
};
inline constexpr EventKindEntry kEventKinds[] = {
    {EventKind::kLightsOff, "lights_off"},     {EventKind::kLightGain, "light_gain"},
    {EventKind::kSun, "sun"},                  {EventKind::kInterference, "interference"},
    {EventKind::kFrameFault, "frame_fault"},   {EventKind::kSilent, "silent"},
};

const char* EventKindName(EventKind kind);
// Every kind's name, in table order.
std::vector<std::string> EventKindNames();
// Throws SimError "event: unknown kind 'NAME' (lights_off, ...)".
EventKind EventKindByName(const std::string& name);
// Throws SimError for a name that is not a FrameFaultName (other than none).
FrameFault FrameFaultByName(const std::string& name);

// A scheduled change, in force for start <= t < end (seconds) or for laps [start, end) when
// by_lap.
struct Event {
  EventKind kind = EventKind::kLightsOff;
  double start = 0, end = 1e300;
  bool by_lap = false;
  double value = 0;
  std::string target;
  std::array<double, 3> vector = {0, 0, -1};
};

// "kind" or "kind:target", as SensorFrame::active_events lists an event.
std::string Label(const Event& event);

// The events of a stream and which of them are in force.
class EventSchedule {
 public:
  // Throws SimError for an event that does not end after its start or a frame_fault whose target
  // is no fault.
  explicit EventSchedule(std::vector<Event> events = {});
  // The events in force at time_s on lap `lap`, in list order (the order their effects and
  // random draws apply in).
  std::vector<const Event*> Active(double time_s, long lap) const;
  const std::vector<Event>& events() const { return events_; }

 private:
  std::vector<Event> events_;
};

// The sensors the active events silence (their `target`s).
std::vector<std::string> SilencedSensors(const std::vector<const Event*>& active);
// Whether `name` is among them.
bool IsSilenced(const std::vector<std::string>& silenced, const std::string& name);

}  // namespace ratsim::sim
