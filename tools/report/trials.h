// A sweep folder's trials.csv read back, for the sweep figures and the report's table.
#pragma once

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

namespace ratsim::plots {

// One row of trials.csv: label,group,td,precision,recall,mean_error_m,template_radius_m and,
// when the column is there, recall_all_frames (lost revisit frames as misses; sweeps written
// before it have none). Empty or "nan" fields are NaN.
struct Trial {
  std::string label, group;
  double td = NAN, precision = NAN, recall = NAN, mean_error_m = NAN, template_radius_m = NAN;
  double recall_all_frames = NAN;
};
// Throws InputError naming the file and line when it is missing or malformed.
std::vector<Trial> ReadTrials(const std::filesystem::path& trials_csv);

}  // namespace ratsim::plots
