#include "report/plots.h"

#include "common/png_file.h"
#include "report/figures/figures.h"

namespace ratsim::plots {

namespace fs = std::filesystem;

std::vector<fs::path> WriteRunPlots(const RunData& run, const fs::path& out_dir) {
  std::vector<fs::path> out;
  auto write = [&](const cv::Mat& img, const char* name) {
    WritePng(out_dir / name, img);
    out.push_back(out_dir / name);
  };
  write(TrajectoryFigure(run), "trajectory.png");
  write(TemplatesFigure(run), "templates.png");
  if (run.has_truth) {
    write(RecallErrorFigure(run), "recall_error.png");
    write(ClassMapFigure(run), "template_graph.png");
  }
  if (fs::exists(run.folder / "fusion.csv")) {
    write(FusionWeightsFigure(run, run.folder / "fusion.csv"), "fusion_weights.png");
    write(FusionSuperTemplatesFigure(run, run.folder / "fusion.csv"), "fusion_super_templates.png");
  }
  if (fs::exists(run.folder / "profile.csv")) write(ProfileFigure(run.folder / "profile.csv"), "profile.png");
  return out;
}

std::vector<fs::path> WriteSweepPlots(const fs::path& trials_csv, const fs::path& out_dir) {
  const auto trials = ReadTrials(trials_csv);
  std::vector<fs::path> out;
  auto write = [&](const cv::Mat& img, const char* name) {
    WritePng(out_dir / name, img);
    out.push_back(out_dir / name);
  };
  write(SweepFigure(trials, "precision-recall over the TD sweep (Milford & Wyeth 2010, Fig. 7, 11)",
                    "precision (%)", 100, &Trial::precision),
        "sweep_precision_recall.png");
  write(SweepFigure(trials, "mean recall error over recall (Milford et al. 2011, Fig. 6)",
                    "mean recall error (m)", 1, &Trial::mean_error_m),
        "sweep_error_recall.png");
  write(SweepFigure(trials, "template radius over recall (Milford et al. 2011, Fig. 7)",
                    "mean template radius (m)", 1, &Trial::template_radius_m),
        "sweep_radius_recall.png");
  return out;
}

}  // namespace ratsim::plots
