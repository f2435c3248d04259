// cv::parallel_for_ for the simulator's own loop bodies, with the hand-offs to and from OpenCV's
// threads made visible to ThreadSanitizer.
//
// OpenCV here runs its loops on TBB, which is not built with TSan: TSan sees our body's writes on
// a TBB worker and the caller's reads afterwards with nothing ordering them, and reports every
// pixel as a race (slow enough to time a test out). In a TSan build the body's object is released
// before the loop and acquired at each chunk's start, and each chunk's end is released and
// acquired after the loop: the edges TBB's own synchronisation makes. Races inside the body are
// still reported. Elsewhere this is plain cv::parallel_for_.
#pragma once

#include <opencv2/core/utility.hpp>

// GCC's macro for a TSan build, and clang's feature test (as tools/common/sanitizers.h, which
// sim, below tools, cannot include).
#if defined(__SANITIZE_THREAD__)
#define RATSIM_TSAN_ANNOTATE 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define RATSIM_TSAN_ANNOTATE 1
#endif
#endif
#ifdef RATSIM_TSAN_ANNOTATE
#include <sanitizer/tsan_interface.h>
#endif

namespace ratsim::sim::detail {

template <class Body>
void ParallelRows(const cv::Range& range, const Body& body) {
#ifdef RATSIM_TSAN_ANNOTATE
  // A ParallelLoopBody, not a lambda: OpenCV's lambda wrapper reads its std::function on the
  // worker before any code of ours could acquire.
  class Annotated : public cv::ParallelLoopBody {
   public:
    explicit Annotated(const Body& body) : body_(body) {}
    void operator()(const cv::Range& r) const override {
      __tsan_acquire(const_cast<Annotated*>(this));
      body_(r);
      __tsan_release(const_cast<Annotated*>(this));
    }

   private:
    const Body& body_;
  };
  Annotated annotated(body);
  __tsan_release(&annotated);
  cv::parallel_for_(range, annotated);
  __tsan_acquire(&annotated);
#else
  cv::parallel_for_(range, body);
#endif
}

}  // namespace ratsim::sim::detail
