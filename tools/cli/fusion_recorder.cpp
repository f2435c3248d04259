#include "cli/fusion_recorder.h"

#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "common/tum_line.h"
#include "ratsim/text/number_text.h"
#include "ratslam/fusion.h"

namespace ratsim {
namespace {

using nlohmann::json;

std::vector<std::string> Names(const ratslam::FusionParams& p) {
  std::vector<std::string> out;
  for (const auto& s : p.sensors) out.push_back(s.name);
  return out;
}

}  // namespace

FusionRecorder::FusionRecorder(const RunFolder& folder, const ratslam::FusionParams& params)
    : folder_(folder), names_(Names(params)) {
  csv_.open(folder / "fusion.csv", std::ios::binary);
  csv_ << "frame,timestamp_s,lap,lights_on,chi";
  for (const auto& n : names_) {
    csv_ << fmt::format(",{0}_template,{0}_distance,{0}_familiar,{0}_r,{0}_weight", n);
  }
  csv_ << ",super_id,super_learnt,super_best_id,super_distance\n";
}

void FusionRecorder::Add(const ratslam::FrameResult& r, long lap, bool lights_on) {
  const ratslam::FusionResult& u = r.fusion;
  if (u.sensors.size() != names_.size()) throw std::logic_error("FusionRecorder: sensor count");
  csv_ << fmt::format("{},{},{},{:d},{:d}", r.frame, ExactNumber(r.timestamp_s), lap, lights_on,
                      u.majority_familiar);
  for (const auto& m : u.sensors) {
    csv_ << fmt::format(",{},{},{:d},{},{}", m.template_id, ExactNumber(m.distance), m.familiar,
                        ExactNumber(m.recognition), ExactNumber(m.weight));
  }
  csv_ << fmt::format(",{},{:d},{},{}\n", u.super_id, u.super_learnt, u.super_best_id,
                      ExactNumber(u.super_distance));
  ++n_;
}

json FusionRecorder::Finish(const scenarios::FusionMetrics& metrics) {
  csv_.close();
  if (!csv_) throw std::runtime_error("cannot write fusion.csv");
  const json out = scenarios::ToJson(metrics);
  WriteTextFile(folder_ / "fusion.json", out.dump(2) + "\n");
  return out;
}

}  // namespace ratsim
