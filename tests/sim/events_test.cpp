// Typed events: the one table of kinds, and the schedule's windows (half-open, in seconds or in
// laps) and order.
#include "ratsim/sim/events.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "ratsim/sim/world.h"
#include "test_events.h"

namespace ratsim::sim {
namespace {

using test::MakeEvent;

std::string What(const std::string& name) {
  try {
    EventKindByName(name);
  } catch (const SimError& e) {
    return e.what();
  }
  return "";
}

TEST(EventKinds, EveryNameParsesBackToItsKind) {
  const std::vector<std::string> names = EventKindNames();
  EXPECT_EQ(names, (std::vector<std::string>{"lights_off", "light_gain", "sun", "interference",
                                             "frame_fault", "silent"}));
  for (const EventKindEntry& k : kEventKinds) {
    EXPECT_EQ(EventKindByName(k.name), k.kind) << k.name;
    EXPECT_STREQ(EventKindName(k.kind), k.name);
  }
}

TEST(EventKinds, UnknownNameIsAnErrorListingTheKnownOnes) {
  EXPECT_EQ(What("earthquake"),
            "event: unknown kind 'earthquake' (lights_off, light_gain, sun, interference, "
            "frame_fault, silent)");
  EXPECT_NE(What("Lights_Off"), "");  // names are exact
  EXPECT_NE(What(""), "");
}

TEST(EventSchedule, WindowsAreHalfOpenInSecondsOrLaps) {
  const EventSchedule s({MakeEvent(EventKind::kLightsOff, 1.0, 2.0),
                         MakeEvent(EventKind::kFrameFault, 1, 3, 0, "snow", /*by_lap=*/true),
                         MakeEvent(EventKind::kSilent, 0, 1e300, 0, "laser")});
  const std::vector<Event>& e = s.events();
  using Active = std::vector<const Event*>;
  EXPECT_EQ(s.Active(0.999, 0), (Active{&e[2]}));
  EXPECT_EQ(s.Active(1.0, 0), (Active{&e[0], &e[2]}));  // start is in
  // In list order, whichever started first.
  EXPECT_EQ(s.Active(1.5, 1), (Active{&e[0], &e[1], &e[2]}));
  EXPECT_EQ(s.Active(2.0, 2), (Active{&e[1], &e[2]}));  // end is out
  EXPECT_EQ(s.Active(1.5, 3), (Active{&e[0], &e[2]}));  // lap 3 is past [1, 3)
  // A lap window ignores the time and a time window the lap.
  EXPECT_EQ(s.Active(500, 2), (Active{&e[1], &e[2]}));
}

TEST(EventSchedule, LabelsAndSilencedSensors) {
  const EventSchedule s({MakeEvent(EventKind::kLightsOff, 0, 1),
                         MakeEvent(EventKind::kFrameFault, 0, 1, 0, "snow"),
                         MakeEvent(EventKind::kSilent, 0, 1, 0, "sonar"),
                         MakeEvent(EventKind::kSilent, 0.5, 1, 0, "kinect")});
  EXPECT_EQ(Label(s.events()[0]), "lights_off");
  EXPECT_EQ(Label(s.events()[1]), "frame_fault:snow");
  EXPECT_EQ(SilencedSensors(s.Active(0.2, 0)), (std::vector<std::string>{"sonar"}));
  EXPECT_EQ(SilencedSensors(s.Active(0.7, 0)), (std::vector<std::string>{"sonar", "kinect"}));
  EXPECT_TRUE(SilencedSensors(s.Active(1.0, 0)).empty());
}

TEST(EventSchedule, BadEventsAreClearErrors) {
  try {
    EventSchedule({MakeEvent(EventKind::kLightGain, 2, 2)});
    FAIL();
  } catch (const SimError& e) {
    EXPECT_STREQ(e.what(), "event light_gain: end must be after start");
  }
  try {
    EventSchedule({MakeEvent(EventKind::kFrameFault, 0, 1, 0, "melted")});
    FAIL();
  } catch (const SimError& e) {
    EXPECT_NE(std::string(e.what()).find("'melted'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(EventSchedule({MakeEvent(EventKind::kFrameFault, 0, 1, 0, "none")}), SimError);
  EXPECT_EQ(FrameFaultByName("tearing"), FrameFault::kTearing);
}

}  // namespace
}  // namespace ratsim::sim
