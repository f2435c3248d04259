// Hand-made scenario events for the tests of the event schedule and the parts that read it.
#pragma once

#include <string>
#include <utility>

#include "ratsim/sim/events.h"

namespace ratsim::sim::test {

// An event of `kind` in force over [start, end) (seconds, or laps with by_lap).
inline Event MakeEvent(EventKind kind, double start, double end, double value = 0,
                       std::string target = "", bool by_lap = false) {
  Event e;
  e.kind = kind;
  e.start = start;
  e.end = end;
  e.value = value;
  e.target = std::move(target);
  e.by_lap = by_lap;
  return e;
}

}  // namespace ratsim::sim::test
