// The link and fault part of the Simulation: each frame's fate per camera (the radio link's
// drops and degradations, scripted frame faults, silent cameras) and the faults applied to the
// delivered images. Two engines of its own: the link's, and one for scripted faults and fault
// pixels, drawn in event order and then in camera order.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "ratsim/sim/events.h"
#include "ratsim/sim/faults.h"
#include "ratsim/sim/world.h"

namespace ratsim::sim {

// What the fault model needs of a camera.
struct LinkedCamera {
  std::string name;
  bool radio_link = false;  // its frames travel over the radio link
};

class LinkFaults {
 public:
  // `link`: the radio link's settings (none: no link), its engine seeded with link_seed;
  // fault_seed seeds the engine of scripted faults and fault pixels.
  LinkFaults(std::optional<RadioLinkConfig> link, std::uint64_t link_seed,
             FrameFaultRates degradations, std::uint64_t fault_seed,
             std::vector<LinkedCamera> cameras);
  // Advances the link by one frame (interference from the events, else the configured one) and
  // decides every camera's fault: the link's for linked cameras, then a scripted frame fault
  // (one draw per active frame_fault event, in order; the last hit wins), then dropped for a
  // silenced camera. `blocked`: the line of sight to the base station this frame.
  std::vector<FrameFault> Decide(bool blocked, const std::vector<const Event*>& active,
                                 const std::vector<std::string>& silenced);
  // Applies camera i's fault to its (noisy) image, which then becomes the camera's last
  // delivered frame (for tearing and freezing). Call for the delivered cameras in camera order.
  void Apply(size_t camera, FrameFault fault, cv::Mat* bgr);
  // Whether the line of sight from the vehicle to the base station is blocked (false without a
  // link: nothing to block).
  bool LineOfSightBlocked(const World& world, const std::array<double, 3>& vehicle_m) const {
    return link_ && link_->LineOfSightBlocked(world, vehicle_m);
  }
  // Null without a link.
  const RadioLink* link() const { return link_.get(); }

 private:
  std::unique_ptr<RadioLink> link_;
  double configured_interference_ = 1.0;
  FrameFaultRates degradations_;
  std::mt19937_64 fault_rng_;
  std::vector<LinkedCamera> cameras_;
  std::vector<cv::Mat> last_delivered_;
};

}  // namespace ratsim::sim
