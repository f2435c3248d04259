#include "ratsim/sim/prefetch_source.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

namespace ratsim::sim {
namespace {

// Where a hand-made source was made, read and destroyed, and how far it was read.
struct Trace {
  std::thread::id made_on, destroyed_on;
  std::vector<std::thread::id> read_on;
  std::atomic<int> frames_made{0};
};

// Frames 0..count-1 with index and time set; throws std::runtime_error instead of frame throw_at.
class CountingSource : public FrameSource {
 public:
  CountingSource(int count, int throw_at, Trace* trace) : count_(count), throw_at_(throw_at), trace_(trace) {
    trace_->made_on = std::this_thread::get_id();
    info_.world = "counting";
    info_.frame_rate_hz = 10;
  }
  ~CountingSource() override { trace_->destroyed_on = std::this_thread::get_id(); }
  const StreamInfo& info() const override { return info_; }
  std::optional<SensorFrame> Next() override {
    trace_->read_on.push_back(std::this_thread::get_id());
    if (next_ == throw_at_) throw std::runtime_error("frame " + std::to_string(next_) + " failed");
    if (next_ >= count_) return std::nullopt;
    SensorFrame f;
    f.index = next_;
    f.time_s = 0.1 * next_;
    ++next_;
    ++trace_->frames_made;
    return f;
  }

 private:
  int count_, throw_at_, next_ = 0;
  Trace* trace_;
  StreamInfo info_;
};

PrefetchSource::Factory Counting(int count, int throw_at, Trace* trace) {
  return [=] { return std::make_unique<CountingSource>(count, throw_at, trace); };
}

TEST(PrefetchSource, GivesTheInnerFramesInOrderThenTheEndForEveryDepth) {
  for (int ahead : {1, 2, 5}) {
    Trace trace;
    PrefetchSource source(Counting(7, -1, &trace), ahead);
    EXPECT_EQ(source.info().world, "counting");
    for (int i = 0; i < 7; ++i) {
      const std::optional<SensorFrame> f = source.Next();
      ASSERT_TRUE(f) << "ahead " << ahead << " frame " << i;
      EXPECT_EQ(f->index, i);
      EXPECT_DOUBLE_EQ(f->time_s, 0.1 * i);
    }
    EXPECT_FALSE(source.Next());
    EXPECT_FALSE(source.Next());  // the end stays the end
  }
}

TEST(PrefetchSource, MakesReadsAndDestroysTheInnerSourceOnOneOtherThread) {
  Trace trace;
  {
    PrefetchSource source(Counting(3, -1, &trace), 1);
    while (source.Next()) {
    }
  }
  EXPECT_NE(trace.made_on, std::this_thread::get_id());
  EXPECT_EQ(trace.destroyed_on, trace.made_on);
  ASSERT_EQ(trace.read_on.size(), 4u);  // three frames and the end
  for (const auto& id : trace.read_on) EXPECT_EQ(id, trace.made_on);
}

TEST(PrefetchSource, ReadsNoFurtherAheadThanAsked) {
  Trace trace;
  PrefetchSource source(Counting(100, -1, &trace), 2);
  ASSERT_TRUE(source.Next());
  // One frame taken, two waiting: the thread stops at 3 made until the caller takes another.
  for (int k = 0; k < 200 && trace.frames_made < 3; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(trace.frames_made.load(), 3);
}

TEST(PrefetchSource, AnErrorOfTheInnerNextReachesTheCallerAfterTheFramesBeforeIt) {
  Trace trace;
  PrefetchSource source(Counting(10, 2, &trace), 3);
  EXPECT_EQ(source.Next()->index, 0);
  EXPECT_EQ(source.Next()->index, 1);
  EXPECT_THROW(source.Next(), std::runtime_error);
  EXPECT_FALSE(source.Next());
}

TEST(PrefetchSource, AFactoryThatThrowsThrowsFromTheConstructor) {
  const PrefetchSource::Factory failing = []() -> std::unique_ptr<FrameSource> {
    throw std::invalid_argument("no world");
  };
  EXPECT_THROW(PrefetchSource source(failing), std::invalid_argument);
  EXPECT_THROW(PrefetchSource source([] { return std::unique_ptr<FrameSource>(); }), std::invalid_argument);
}

TEST(PrefetchSource, DestroyedMidStreamStopsAndDestroysTheInnerSource) {
  Trace trace;
  {
    PrefetchSource source(Counting(1000, -1, &trace), 4);
    EXPECT_EQ(source.Next()->index, 0);
  }
  EXPECT_EQ(trace.destroyed_on, trace.made_on);
  EXPECT_LE(trace.frames_made.load(), 6);  // at most the frame taken, four ahead and one being made
}

}  // namespace
}  // namespace ratsim::sim
