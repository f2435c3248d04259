// The Simulation's link and fault part: per-frame camera fates from the radio link, scripted
// frame faults and silenced cameras, at their rates for a fixed seed, and the faults applied to
// delivered images.
#include "link_faults.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "ratsim/sim/seeded_random.h"
#include "test_events.h"

namespace ratsim::sim {
namespace {

using test::MakeEvent;

// A link that never enters its bad state and never degrades: each frame is lost with drop_good.
RadioLinkConfig GoodOnly(double drop) {
  RadioLinkConfig c;
  c.drop_good = drop;
  c.degrade_good = 0;
  c.enter_bad_clear = c.enter_bad_blocked = 0;
  return c;
}

TEST(LinkFaults, WithoutLinkOrEventsEveryFrameIsClean) {
  LinkFaults faults(std::nullopt, 1, {}, 2, {{"front", true}, {"back", false}});
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(faults.Decide(false, {}, {}),
              (std::vector<FrameFault>{FrameFault::kNone, FrameFault::kNone}));
  }
  EXPECT_EQ(faults.link(), nullptr);
}

TEST(LinkFaults, LinkDropsOnlyLinkedCamerasAtItsRate) {
  const std::uint64_t link_seed = 17;
  LinkFaults faults(GoodOnly(0.2), link_seed, {}, 5, {{"front", true}, {"back", false}});
  // The part adds no draws of its own to the link's: a bare link with the seed gives the same.
  RadioLink bare(GoodOnly(0.2), link_seed);
  const int n = 4000;
  int dropped = 0;
  for (int i = 0; i < n; ++i) {
    const std::vector<FrameFault> f = faults.Decide(false, {}, {});
    EXPECT_EQ(f[0], bare.Next(false, {})) << i;
    EXPECT_EQ(f[1], FrameFault::kNone);  // not on the link
    dropped += f[0] == FrameFault::kDropped;
  }
  // 0.2 +- 4 sigma, sigma = sqrt(0.2 * 0.8 / 4000) = 0.0063.
  EXPECT_NEAR(double(dropped) / n, 0.2, 0.025);
}

TEST(LinkFaults, InterferenceEventScalesTheLinkOnlyWhileInForce) {
  LinkFaults faults(GoodOnly(0.2), 3, {}, 4, {{"front", true}});
  const Event knob = MakeEvent(EventKind::kInterference, 0, 1, 2.5);  // 0.2 * 2.5 = 0.5
  const int n = 4000;
  int during = 0, after = 0;
  for (int i = 0; i < n; ++i) {
    during += faults.Decide(false, {&knob}, {})[0] == FrameFault::kDropped;
  }
  for (int i = 0; i < n; ++i) after += faults.Decide(false, {}, {})[0] == FrameFault::kDropped;
  EXPECT_NEAR(double(during) / n, 0.5, 0.032);  // 4 sigma, sigma = 0.0079
  EXPECT_NEAR(double(after) / n, 0.2, 0.025);   // back to the configured knob
  EXPECT_EQ(faults.link()->config().interference, 1.0);
}

TEST(LinkFaults, ScriptedFaultHitsEveryCameraWithItsProbability) {
  const std::uint64_t fault_seed = 9;
  LinkFaults faults(std::nullopt, 1, {}, fault_seed, {{"front", false}, {"back", false}});
  const Event snow = MakeEvent(EventKind::kFrameFault, 0, 1, 0.3, "snow");
  // One uniform draw per frame against the probability, from the fault engine.
  std::mt19937_64 replica(fault_seed);
  const int n = 3000;
  int hits = 0;
  for (int i = 0; i < n; ++i) {
    const bool hit = Uniform01(replica) < 0.3;
    const std::vector<FrameFault> f = faults.Decide(false, {&snow}, {});
    const FrameFault want = hit ? FrameFault::kSnow : FrameFault::kNone;
    ASSERT_EQ(f[0], want) << i;
    ASSERT_EQ(f[1], want) << i;
    hits += hit;
  }
  EXPECT_NEAR(double(hits) / n, 0.3, 0.034);  // 4 sigma, sigma = 0.0084
}

TEST(LinkFaults, SilencedCameraIsDroppedWhateverElseHappens) {
  LinkFaults faults(GoodOnly(0), 1, {}, 2, {{"front", true}, {"back", true}});
  const Event snow = MakeEvent(EventKind::kFrameFault, 0, 1, 1.0, "snow");
  const std::vector<FrameFault> f = faults.Decide(false, {&snow}, {"back", "laser"});
  EXPECT_EQ(f, (std::vector<FrameFault>{FrameFault::kSnow, FrameFault::kDropped}));
}

TEST(LinkFaults, FrozenFrameRepeatsTheLastDeliveredOne) {
  LinkFaults faults(std::nullopt, 1, {}, 2, {{"front", false}, {"back", false}});
  cv::Mat first(4, 6, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::Mat second(4, 6, CV_8UC3, cv::Scalar(200, 100, 50));
  cv::Mat other(4, 6, CV_8UC3, cv::Scalar(1, 2, 3));
  faults.Apply(0, FrameFault::kNone, &first);
  faults.Apply(1, FrameFault::kNone, &other);
  EXPECT_EQ(first.at<cv::Vec3b>(0, 0), cv::Vec3b(10, 20, 30));
  faults.Apply(0, FrameFault::kFrozen, &second);
  // Camera 0's own last frame, not camera 1's.
  EXPECT_EQ(cv::norm(second, first, cv::NORM_INF), 0);
}

}  // namespace
}  // namespace ratsim::sim
