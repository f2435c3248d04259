// Figures of a finished run, read back from its run folder (run_data.h), so any run folder can be
// drawn again later; and the figures of a threshold sweep (trials.h). Drawn with OpenCV only,
// through a small chart helper (chart.h); one file per figure in figures/.
#pragma once

#include <filesystem>
#include <vector>

#include "report/chart.h"
#include "report/run_data.h"
#include "report/trials.h"

namespace ratsim::plots {

// Writes the run's figures into out_dir and returns their paths (in page order):
// trajectory.png, templates.png, recall_error.png, template_graph.png (the latter two only with
// ground truth), fusion_weights.png and fusion_super_templates.png (runs with fusion: sensor
// weights and the super template graph per frame from fusion.csv).
std::vector<std::filesystem::path> WriteRunPlots(const RunData& run,
                                                 const std::filesystem::path& out_dir);

// sweep_precision_recall.png (Milford & Wyeth 2010, Fig. 7/11), sweep_error_recall.png (Milford et al. 2011, Fig. 6) and
// sweep_radius_recall.png (Milford et al. 2011, Fig. 7): one curve per group in order of increasing td.
// Returns the paths.
std::vector<std::filesystem::path> WriteSweepPlots(const std::filesystem::path& trials_csv,
                                                   const std::filesystem::path& out_dir);

}  // namespace ratsim::plots
