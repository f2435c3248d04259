#include "link_faults.h"

#include <algorithm>

#include "ratsim/sim/seeded_random.h"

namespace ratsim::sim {

LinkFaults::LinkFaults(std::optional<RadioLinkConfig> link, std::uint64_t link_seed,
                       FrameFaultRates degradations, std::uint64_t fault_seed,
                       std::vector<LinkedCamera> cameras)
    : degradations_(degradations), fault_rng_(fault_seed), cameras_(std::move(cameras)),
      last_delivered_(cameras_.size()) {
  if (link) {
    configured_interference_ = link->interference;
    link_ = std::make_unique<RadioLink>(*link, link_seed);
  }
}

std::vector<FrameFault> LinkFaults::Decide(bool blocked, const std::vector<const Event*>& active,
                                           const std::vector<std::string>& silenced) {
  double interference = configured_interference_;
  std::optional<FrameFault> forced;
  for (const Event* e : active) {
    if (e->kind == EventKind::kInterference) {
      interference = e->value;
    } else if (e->kind == EventKind::kFrameFault) {
      if (Uniform01(fault_rng_) < e->value) forced = FrameFaultByName(e->target);
    }
  }
  // The radio link decides this frame's fate once for all cameras on it.
  FrameFault link_fault = FrameFault::kNone;
  if (link_) {
    link_->set_interference(interference);
    link_fault = link_->Next(blocked, degradations_);
  }
  std::vector<FrameFault> faults(cameras_.size(), FrameFault::kNone);
  for (size_t i = 0; i < cameras_.size(); ++i) {
    FrameFault fault = cameras_[i].radio_link ? link_fault : FrameFault::kNone;
    if (forced) fault = *forced;
    if (IsSilenced(silenced, cameras_[i].name)) fault = FrameFault::kDropped;
    faults[i] = fault;
  }
  return faults;
}

void LinkFaults::Apply(size_t camera, FrameFault fault, cv::Mat* bgr) {
  ApplyFrameFault(fault, last_delivered_[camera], bgr, fault_rng_);
  last_delivered_[camera] = *bgr;
}

}  // namespace ratsim::sim
