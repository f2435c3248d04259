// The figures of the report, one per file in this folder, and the pieces several of them share.
// Each returns the picture; plots.cpp writes them as PNG. Internal to ratsim_report.
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "report/chart.h"
#include "report/run_data.h"
#include "report/trials.h"

namespace ratsim::plots {

// ---- The figures ----
// 1. Ground truth with the aligned experience map and its loop closures.
cv::Mat TrajectoryFigure(const RunData& run);
// 2. Template id, score and threshold over the frames; a strip of conditions below.
cv::Mat TemplatesFigure(const RunData& run);
// 3. Recall error per recalled frame against the tolerance, and its cumulative distribution.
cv::Mat RecallErrorFigure(const RunData& run);
// 4. The frames' classes on the ground-truth path, one panel per class.
cv::Mat ClassMapFigure(const RunData& run);
// 5. Fusion (the fusion paper, Fig. 9): each sensor's weight and recognition rate per frame (fusion.csv).
cv::Mat FusionWeightsFigure(const RunData& run, const std::filesystem::path& csv);
// 6. Super template graph (the fusion paper, Fig. 10/11) from fusion.csv.
cv::Mat FusionSuperTemplatesFigure(const RunData& run, const std::filesystem::path& csv);
// 7. profile.csv (run --profile): resident memory, per-frame CPU and wall time and the map's size
// over frames.
cv::Mat ProfileFigure(const std::filesystem::path& csv);
// 8. A sweep: one curve per group through its trials, y = y_scale * trial.*y_field over recall.
cv::Mat SweepFigure(const std::vector<Trial>& trials, const std::string& title,
                    const std::string& y_label, double y_scale, double Trial::*y_field);

// ---- Shared pieces (figure_parts.cpp) ----
// A fraction as "12.3 %", "n/a" when not finite.
std::string Percent(double v);
// Frames where a lap begins (after the first).
std::vector<std::pair<double, int>> LapStarts(const RunData& run);
// Lap starts as grey lines, phase starts (a scenario run after another) as dark ones.
void DrawLaps(Chart& c, const RunData& run, bool labels);
// Fault kinds get palette colours other than the four class colours.
cv::Scalar FaultColor(size_t k);
// Dots large enough to see in short runs, small enough not to merge in long ones.
int DotRadius(size_t n);
// "1 frame", "2 frames".
std::string Frames(size_t n);
// The classes a run's frames use, in legend order.
std::vector<Class> ClassesInUse(const RunData& run);
// A class's legend text, with the recall tolerance where it matters.
std::string ClassLegend(Class c, double tolerance_m);
// Where the frames' classes came from, for a figure's note.
std::string ClassSourceNote(const RunData& run);
// Frames of class c.
size_t Count(const RunData& run, Class c);
// Where each template was first learnt (truth position), by template id.
std::map<int, std::array<double, 2>> LearntAt(const RunData& run);
// The truth path over all frames, NaN where a frame has no truth (breaks the line).
void TruthPath(const RunData& run, std::vector<double>& x, std::vector<double>& y);

}  // namespace ratsim::plots
