// The sequence-matching baseline (ratslam::SeqSlam, Milford & Wyeth 2012; docs/seqslam.md) as a
// system under test: the SLAM camera's images only, no odometry, no pose estimate, no map.
#pragma once

#include <string>

#include "ratslam/seqslam.h"
#include "ratsim/scenarios/system.h"

namespace ratsim::scenarios {

class SeqSlamSystem : public SystemUnderTest {
 public:
  explicit SeqSlamSystem(const ratslam::SeqSlamParams& params) : seqslam_(params) {}
  std::string name() const override { return "seqslam"; }
  PlaceDecision Process(const Observation& observation) override {
    last_ = seqslam_.Process(observation.slam_camera().bgr);
    PlaceDecision d;
    d.place_id = last_.place_id;
    d.new_place = last_.new_place;
    return d;
  }
  const ratslam::SeqSlam& seqslam() const { return seqslam_; }
  const ratslam::SeqSlamMatch& last_match() const { return last_; }

 private:
  ratslam::SeqSlam seqslam_;
  ratslam::SeqSlamMatch last_;
};

}  // namespace ratsim::scenarios
