// Figures and report.html from hand-made run folders: sizes, curve colours where they belong,
// embedded images only, stable bytes, errors naming the file and line; the sweep figures.
#include "ratsim/geometry/angles.h"
#include "report/report.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <sstream>

#include "common/errors.h"
#include "report/plots.h"
#include "test_util.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::ScratchDir;
using testing::WriteFile;

using ratsim::geometry::kPi;
constexpr int kLapFrames = 20;

// Where frame i of either lap is: 20 places on a circle of 10 m.
std::array<double, 2> Place(int i) {
  const double a = 2 * kPi * (i % kLapFrames) / kLapFrames;
  return {10 * std::cos(a), 10 * std::sin(a)};
}

const char* kHeader =
    "frame,timestamp_s,image,corrupted,frame_difference,vo_valid,vo_translation_m,"
    "vo_rotation_rad,odometry_translation_m,odometry_rotation_rad,external_odometry,template_id,"
    "template_learnt,template_score,template_threshold,best_template_id,shift_x_px,shift_y_px,"
    "pc_x,pc_y,pc_th,experience_id,experience_created,map_x_m,map_y_m,map_th_rad,templates,"
    "experiences,links,gt_x_m,gt_y_m,gt_yaw_rad,recall_error_m,lap,camera_fault,lights_on,events";

// Two laps of the circle: lap 0 learns templates 0..19 (TN), lap 1 recalls them (TP) except
// frame 30, which recalls template 0 learnt 20 m away (FP). Frames 24..27 are dark, frame 33 has
// a camera fault. A loop-closure link joins experiences 19 and 0. metrics.json holds the counts
// the evaluation gives for these frames.
void WriteRunFolder(const fs::path& dir, bool images = false, int metrics_fp = 1) {
  fs::create_directories(dir);
  WriteFile(dir / ".ratsim-run", "written by ratsim\n");
  std::string csv = std::string(kHeader) + "\n";
  for (int i = 0; i < 2 * kLapFrames; ++i) {
    const int lap = i / kLapFrames;
    const bool learnt = lap == 0;
    const int tid = i == 30 ? 0 : i % kLapFrames;
    const auto p = Place(i);
    const auto l = Place(tid);
    const double err = learnt ? NAN : std::hypot(p[0] - l[0], p[1] - l[1]);
    const std::string err_text = std::isnan(err) ? "" : fmt::format("{}", err);
    csv += fmt::format(
        "{},{},{:06d}.png,0,0.01,1,0.3,0,0.3,0,0,{},{:d},{},0.05,{},0,0,1,1,1,{},{:d},{},{},0,{},{}"
        ",{},{},{},0,{},{},"
        "{},{},{}\n",
        i, 0.1 * i, i, tid, learnt, learnt ? 0.07 : 0.02, tid, i % kLapFrames, learnt, p[0], p[1],
        std::min(i + 1, kLapFrames), std::min(i + 1, kLapFrames), std::min(i, kLapFrames), p[0],
        p[1], err_text, lap, i == 33 ? "tearing" : "none", i >= 24 && i <= 27 ? 0 : 1, "");
  }
  WriteFile(dir / "frames.csv", csv);
  std::string exps, links;
  for (int i = 0; i < kLapFrames; ++i) {
    const auto p = Place(i);
    exps += fmt::format("{}{{\"id\":{},\"x_m\":{},\"y_m\":{},\"th_rad\":0,\"template_id\":{}}}",
                        i ? "," : "", i, p[0], p[1], i);
    links += fmt::format("{{\"from\":{},\"to\":{}}},", i, (i + 1) % kLapFrames);
  }
  links.pop_back();
  WriteFile(dir / "experience_map.json",
            "{\"experiences\":[" + exps + "],\"links\":[" + links + "],\"current\":0}\n");
  std::string metrics = R"({
 "config": {"er_distance_m": 5, "er_heading_deg": 180, "revisit_gap_s": 30, "revisit_gap_path_m": 0,
            "loop_gap_s": 30, "pr_distance_m": 5, "pr_heading_deg": 180, "link_tolerance_m": 0,
            "loop_link_min_frames": 10},
 "frames": 40,
 "precision_recall": {"tp": 19, "fp": 1, "tn": 20, "fn": 0, "skipped": 0, "precision": 0.95, "recall": 1.0},
 "error_recall": {"tp": 19, "fp": @FP@, "tn": 20, "fn": 0, "skipped": 0, "precision": 0.95, "recall": 1.0,
                  "mean_error_m": 1.0, "mean_error_tp_m": 0.0, "max_error_m": 20.0,
                  "mean_template_radius_m": null, "templates_recalled_twice": 1, "templates": 20},
 "loop_closure": {"revisit_frames": 20, "recalled_earlier": 19, "recall": 0.95, "used_passes": true},
 "map": {"experiences": 20, "links": 20, "aligned_experiences": 20, "scale": 1, "rotation_deg": 0,
         "translation_m": [0, 0], "rms_error_m": 0.125, "max_error_m": null, "link_tolerance_m": 5}
})";
  metrics.replace(metrics.find("@FP@"), 4, std::to_string(metrics_fp));
  WriteFile(dir / "metrics.json", metrics);
  WriteFile(
      dir / "summary.json",
      R"({"command": "ratsim run --world park <b>&amp;", "world": "park", "seed": 3, "frames": 40})");
  WriteFile(dir / "params.json", R"({"templates": {"default_threshold": 0.05}})");
  if (images) {
    fs::create_directories(dir / "input" / "images");
    for (int i = 0; i < 2 * kLapFrames; ++i) {
      cv::Mat img(48, 64, CV_8UC3, cv::Scalar(10 * (i % kLapFrames), 100, 200));
      cv::imwrite((dir / "input" / "images" / fmt::format("{:06d}.png", i)).string(), img);
    }
  }
}

// Pixels exactly of colour c.
int CountColor(const cv::Mat& img, const cv::Scalar& c) {
  cv::Mat mask;
  cv::inRange(img, c, c, mask);
  return cv::countNonZero(mask);
}

// Pixels exactly of colour c inside r.
int CountColorIn(const cv::Mat& img, const cv::Rect& r, const cv::Scalar& c) {
  return CountColor(img(r), c);
}

// Mean column of the pixels of colour c (-1 without any).
double MeanColumn(const cv::Mat& img, const cv::Scalar& c) {
  cv::Mat mask;
  cv::inRange(img, c, c, mask);
  const cv::Moments m = cv::moments(mask, true);
  return m.m00 > 0 ? m.m10 / m.m00 : -1;
}

std::string Message(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(NiceTicks, RoundStepsCoverTheRange) {
  EXPECT_EQ(plots::NiceTicks(0, 1, 5),
            (std::vector<double>{0, 0.2, 0.4, 0.6000000000000001, 0.8, 1}));
  const auto t = plots::NiceTicks(-3, 17, 4);
  EXPECT_EQ(t, (std::vector<double>{0, 5, 10, 15}));
  EXPECT_TRUE(plots::NiceTicks(2, 2).empty());
  EXPECT_EQ(plots::TickLabel(0.25, 0.05), "0.25");
  EXPECT_EQ(plots::TickLabel(1000, 500), "1000");
  EXPECT_EQ(plots::TickLabel(-1e-17, 0.1), "0.0");
}

TEST(Chart, DrawsDataWhereItsCoordinatesSay) {
  cv::Mat img = plots::Canvas(400, 300);
  plots::Chart c(img, {0, 0, 400, 300}, {"title", "x", "y"});
  c.SetRange(0, 10, 0, 10);
  c.DrawAxes();
  c.Line({0, 10}, {0, 10}, plots::color::kRed, 3);
  c.Dots({8}, {2}, plots::color::kGreen, 4);
  const auto at = [&](double x, double y) { return cv::Scalar(img.at<cv::Vec3b>(c.ToPx(x, y))); };
  EXPECT_EQ(at(5, 5), plots::color::kRed);
  EXPECT_EQ(at(8, 2), plots::color::kGreen);
  EXPECT_EQ(at(3, 7), cv::Scalar(255, 255, 255));
  // The plot area lies inside the canvas, below the title and right of the y label.
  EXPECT_GT(c.plot_area().x, 40);
  EXPECT_GT(c.plot_area().y, 20);
}

TEST(Chart, EqualAspectKeepsMetresSquare) {
  cv::Mat img = plots::Canvas(500, 300);
  plots::Chart c(img, {0, 0, 500, 300}, {"", "", "", /*equal_aspect=*/true});
  c.SetRange(0, 10, 0, 1);
  const int dx = c.ToPx(10, 0).x - c.ToPx(0, 0).x, dy = c.ToPx(0, 0).y - c.ToPx(0, 10).y;
  EXPECT_NEAR(dx, dy, 1);
  EXPECT_LE(c.y0(), 0);
  EXPECT_GE(c.y1(), 1);
}

TEST(ReadRunFolder, ReadsFramesMapAndRecomputesClasses) {
  ScratchDir d;
  WriteRunFolder(d.path());
  const auto run = plots::ReadRunFolder(d.path());
  ASSERT_EQ(run.frames.size(), 40u);
  EXPECT_TRUE(run.has_truth && run.has_lap && run.has_lights && run.has_fault);
  // The evaluation rerun on frames.csv reproduces metrics.json's counts, so its classes are used.
  EXPECT_EQ(run.class_source, "recomputed");
  EXPECT_EQ(run.frames[3].cls, plots::Class::kTn);
  EXPECT_EQ(run.frames[25].cls, plots::Class::kTp);
  EXPECT_EQ(run.frames[30].cls, plots::Class::kFp);
  EXPECT_NEAR(run.frames[30].recall_error_m, 20, 1e-9);
  EXPECT_EQ(run.experiences.size(), 20u);
  EXPECT_EQ(run.experiences[7].created_frame, 7);
  EXPECT_EQ(run.links.size(), 20u);
  EXPECT_EQ(run.alignment_source, "metrics.json");
  EXPECT_EQ(run.loop_link_min_frames, 10);
  EXPECT_EQ(run.tolerance_m, 5);
}

TEST(ReadRunFolder, ClassesFallBackWhenCountsDisagreeAndComeFromAClassColumn) {
  ScratchDir d;
  WriteRunFolder(d.path(), false, /*metrics_fp=*/2);
  auto run = plots::ReadRunFolder(d.path());
  EXPECT_EQ(run.class_source, "tolerance");
  EXPECT_EQ(run.frames[3].cls, plots::Class::kLearnt);
  EXPECT_EQ(run.frames[25].cls, plots::Class::kRecalledNear);
  EXPECT_EQ(run.frames[30].cls, plots::Class::kRecalledFar);

  // A `class` column, when the recorder writes one, wins.
  std::string csv = ReadFile(d / "frames.csv"), out;
  std::istringstream in(csv);
  std::string line;
  for (int n = 0; std::getline(in, line); ++n)
    out += line + (n == 0 ? ",class" : n == 4 ? ",FN" : ",TN") + "\n";
  WriteFile(d / "frames.csv", out);
  run = plots::ReadRunFolder(d.path());
  EXPECT_EQ(run.class_source, "frames.csv");
  EXPECT_EQ(run.frames[3].cls, plots::Class::kFn);
  EXPECT_EQ(run.frames[4].cls, plots::Class::kTn);
}

TEST(ReadRunFolder, FrameClassesCsvAndPhases) {
  ScratchDir d;
  WriteRunFolder(d.path());
  // The recorder's frame_classes.csv: frames 0..4 are history (not scored), the rest as computed.
  std::string classes = "frame,pr_class,er_class,scored\n";
  for (int i = 0; i < 2 * kLapFrames; ++i) {
    const char* c = i < 5 ? "skipped" : i < kLapFrames ? "TN" : i == 30 ? "FP" : "TP";
    classes += fmt::format("{},{},{},{:d}\n", i, c, c, i >= 5);
  }
  WriteFile(d / "frame_classes.csv", classes);
  // Two phases: the first five frames belong to a scenario run first.
  std::string csv = ReadFile(d / "frames.csv"), out;
  std::istringstream in(csv);
  std::string line;
  for (int n = 0; std::getline(in, line); ++n)
    out += line + (n == 0 ? ",phase" : n <= 5 ? ",first" : ",second") + "\n";
  WriteFile(d / "frames.csv", out);
  WriteFile(d / "scenario.yaml", "name: second\nafter: first.yaml\n");
  const auto run = plots::ReadRunFolder(d.path());
  EXPECT_EQ(run.class_source, "frame_classes.csv");
  EXPECT_TRUE(run.has_phases);
  EXPECT_FALSE(run.frames[2].scored);
  EXPECT_EQ(run.frames[2].cls, plots::Class::kSkipped);
  EXPECT_EQ(run.frames[7].cls, plots::Class::kTn);
  EXPECT_EQ(run.frames[30].cls, plots::Class::kFp);
  EXPECT_EQ(run.frames[7].phase, "second");
  plots::WriteRunPlots(run, d / "plots");
  // One more strip row (phase) than the run without phases.
  EXPECT_EQ(cv::imread((d / "plots" / "templates.png").string()).rows, 850 + 22);
  // History frames are drawn in light grey, apart from the scored classes.
  const cv::Mat tmpl = cv::imread((d / "plots" / "templates.png").string());
  EXPECT_GT(CountColorIn(tmpl, cv::Rect(110, 300, 150, 120), plots::color::kLightGrey),
            20);  // below the legend
  EXPECT_NE(ReadFile(WriteRunReport(d.path())).find("after: first.yaml"), std::string::npos);

  WriteFile(d / "frame_classes.csv", "frame,pr_class,er_class,scored\n0,TN,TN,1\n1,TN,maybe,1\n");
  const std::string m = Message([&] { plots::ReadRunFolder(d.path()); });
  EXPECT_NE(
      m.find(
          "frame_classes.csv: line 3: column er_class: 'maybe' is not TP, FP, TN, FN or skipped"),
      std::string::npos)
      << m;
}

TEST(RunPlots, FiguresHaveTheirSizesAndCurveColours) {
  ScratchDir d;
  WriteRunFolder(d.path());
  const auto run = plots::ReadRunFolder(d.path());
  const auto files = plots::WriteRunPlots(run, d / "plots");
  ASSERT_EQ(files.size(), 4u);
  const cv::Mat traj = cv::imread((d / "plots" / "trajectory.png").string());
  const cv::Mat tmpl = cv::imread((d / "plots" / "templates.png").string());
  const cv::Mat err = cv::imread((d / "plots" / "recall_error.png").string());
  const cv::Mat classes = cv::imread((d / "plots" / "template_graph.png").string());
  EXPECT_EQ(traj.size(), cv::Size(1000, 1000));
  EXPECT_EQ(tmpl.size(), cv::Size(1200, 850));  // with the strip of lap, lights, faults
  EXPECT_EQ(err.size(), cv::Size(1200, 480));
  EXPECT_EQ(classes.size(), cv::Size(1200, 1240));

  // Trajectory: experiences and links in blue, the one loop closure (created 19 frames apart,
  // 3.1 m apart in truth, within the 5 m link tolerance) in green.
  EXPECT_GT(CountColor(traj, plots::color::kBlue), 500);
  EXPECT_GT(CountColor(traj, plots::color::kGreen), 20);
  EXPECT_EQ(CountColor(traj, plots::color::kRed), 0);
  // Known points. The plot is 907 x 918 px at (75, 32); the data spans +-10 m, +-4 % margin,
  // so x is the binding axis at 907 / 21.6 px/m and (0, 0) is the plot's centre.
  const double px_per_m = 907 / 21.6;
  auto px = [&](double x, double y) {
    return cv::Point2d(75 + 907 / 2.0 + x * px_per_m, 32 + 918 / 2.0 - y * px_per_m);
  };
  auto near = [&](double x, double y) {
    return cv::Rect(cv::Point(px(x, y)) - cv::Point(6, 6), cv::Size(13, 13));
  };
  const auto e1 = Place(1), mid_loop = std::array<double, 2>{(Place(19)[0] + Place(0)[0]) / 2,
                                                             (Place(19)[1] + Place(0)[1]) / 2};
  EXPECT_GT(CountColorIn(traj, near(e1[0], e1[1]), plots::color::kBlue), 5);  // experience 1
  EXPECT_GT(CountColorIn(traj, near(mid_loop[0], mid_loop[1]), plots::color::kGreen),
            5);                                                       // loop link
  EXPECT_EQ(CountColorIn(traj, near(0, 0), plots::color::kBlue), 0);  // the centre

  // Templates (plot from x = 110, 1072 px for frames 0..39): TN (blue) on the frames of lap 0,
  // TP (green) on lap 1, and the one FP (red) at frame 30, template 0 (the panel's lower half).
  const double left = 110, width = 1200 - 110 - 18;
  const cv::Rect lap0(400, 40, 240, 380), lap1(680, 40, 500, 380);  // clear of the legend
  EXPECT_GT(CountColorIn(tmpl, lap0, plots::color::kTn), 20);
  EXPECT_EQ(CountColorIn(tmpl, lap0, plots::color::kTp), 0);
  EXPECT_GT(CountColorIn(tmpl, lap1, plots::color::kTp), 20);
  EXPECT_EQ(CountColorIn(tmpl, lap1, plots::color::kTn), 0);
  const int fp_x = static_cast<int>(left + width * 30 / 39.0);
  EXPECT_GT(CountColorIn(tmpl, cv::Rect(fp_x - 8, 240, 17, 180), plots::color::kFp), 5);
  // The strip marks the dark frames 24..27 in its lights row.
  const cv::Mat strip = tmpl(cv::Rect(0, 700, 1200, 150));
  EXPECT_NEAR(MeanColumn(strip, cv::Scalar(60, 40, 40)), left + width * 26 / 39.0, 10);

  // Recall error: the FP (frame 30, 20 m; plot 727 x 398 px at (75, 32), 0..22 m) in red, the
  // others in green.
  const cv::Point fp(75 + 727 * 30 / 39, 32 + int(398 * (1 - 20 / 22.0)));
  EXPECT_GT(CountColorIn(err, cv::Rect(fp - cv::Point(8, 8), cv::Size(17, 17)), plots::color::kFp),
            5);
  EXPECT_GT(CountColor(err, plots::color::kTp), 100);
  // Class map: one panel per class, all present.
  for (const auto& c : {plots::color::kTp, plots::color::kFp, plots::color::kTn})
    EXPECT_GT(CountColor(classes, c), 10);
}

// fusion.csv beside the run folder's frames: lap 0 learns super templates 0..19 with the lights
// on; lap 1 recalls them, except that dark frame 25 learns template 20 and dark frame 26 recalls
// it, and frame 30 recalls template 0, learnt 20 m away.
TEST(RunPlots, FusionFiguresClassifyWhatEachSuperTemplateRecallMeans) {
  ScratchDir d;
  WriteRunFolder(d.path());
  std::string csv =
      "frame,timestamp_s,lap,lights_on,chi,camera_template,camera_distance,camera_familiar,camera_r,"
      "camera_weight,super_id,super_learnt,super_best_id,super_distance\n";
  for (int i = 0; i < 2 * kLapFrames; ++i) {
    const bool dark = i >= 24 && i <= 27;
    const bool learnt = i < kLapFrames || i == 25;
    const int id = i == 25 || i == 26 ? 20 : i == 30 ? 0 : i % kLapFrames;
    csv += fmt::format("{},{},{},{:d},1,{},0.01,1,0.9,{},{},{:d},{},0.01\n", i, 0.1 * i, i / kLapFrames, !dark, id,
                       dark ? 0.1 : 1.0, id, learnt, id);
  }
  WriteFile(d / "fusion.csv", csv);
  const auto run = plots::ReadRunFolder(d.path());
  const auto files = plots::WriteRunPlots(run, d / "plots");
  ASSERT_EQ(files.size(), 6u);
  EXPECT_EQ(files[4].filename(), "fusion_weights.png");
  EXPECT_EQ(files[5].filename(), "fusion_super_templates.png");
  const cv::Mat img = cv::imread(files[5].string());
  ASSERT_EQ(img.size(), cv::Size(1200, 560));
  // Recalls of lit templates near (green) and far (red, frame 30 only), the dark-learnt template
  // (purple) and its recall (blue), learnt lit templates in black; the dark frames shaded.
  const double left = 110, width = 1200 - 110 - 18;
  auto column = [&](double frame) { return static_cast<int>(left + width * frame / 39.0); };
  const cv::Rect plot(111, 40, 1070, 470);
  EXPECT_GT(CountColorIn(img, plot, plots::color::kTp), 20);
  EXPECT_GT(CountColorIn(img, plot, plots::color::kBlack), 20);
  EXPECT_GT(CountColorIn(img, cv::Rect(column(30) - 6, 40, 13, 470), plots::color::kFp), 0);
  EXPECT_EQ(CountColorIn(img, cv::Rect(column(0), 200, column(29) - column(0), 310), plots::color::kFp), 0);  // below the legend
  EXPECT_GT(CountColorIn(img, cv::Rect(column(25) - 6, 40, 13, 470), plots::color::kPurple), 0);
  EXPECT_GT(CountColorIn(img, cv::Rect(column(26) - 6, 40, 13, 470), plots::color::kBlue), 0);
  EXPECT_GT(CountColorIn(img, cv::Rect(column(25.5) - 3, 300, 7, 20), cv::Scalar(225, 225, 225)), 0);
}

TEST(RunReport, HtmlIsSelfContainedWithTheMetricsAndStable) {
  ScratchDir d;
  WriteRunFolder(d.path(), /*images=*/true);
  const fs::path page = WriteRunReport(d.path());
  EXPECT_EQ(page, d / "report.html");
  const std::string html = ReadFile(page);
  // Metric values, NaN/null as n/a, the scenario.
  EXPECT_NE(html.find("<td>0.95</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>0.125</td>"), std::string::npos);
  EXPECT_NE(html.find("<th>mean_template_radius_m</th><td>n/a</td>"), std::string::npos);
  EXPECT_NE(html.find("ratsim run: park, seed 3"), std::string::npos);
  // Text is escaped.
  EXPECT_NE(html.find("--world park &lt;b&gt;&amp;amp;"), std::string::npos);
  EXPECT_EQ(html.find("<b>"), std::string::npos);
  // Four figures and six sample frames (three of them recalls, shown with their learning frame).
  const std::regex png("data:image/png;base64,"), jpeg("data:image/jpeg;base64,");
  EXPECT_EQ(
      std::distance(std::sregex_iterator(html.begin(), html.end(), png), std::sregex_iterator()),
      4);
  EXPECT_EQ(
      std::distance(std::sregex_iterator(html.begin(), html.end(), jpeg), std::sregex_iterator()),
      9);
  // Nothing outside the page.
  EXPECT_FALSE(std::regex_search(html, std::regex(R"(src\s*=\s*"(?!data:))")));
  EXPECT_EQ(html.find("href"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("http"), std::string::npos);

  // The same folder gives the same bytes, figures included.
  const std::string traj = ReadFile(d / "plots" / "trajectory.png");
  WriteRunReport(d.path());
  EXPECT_EQ(ReadFile(page), html);
  EXPECT_EQ(ReadFile(d / "plots" / "trajectory.png"), traj);
}

TEST(RunReport, OldMinimalFolderWithoutTruth) {
  ScratchDir d;
  WriteFile(d / ".ratsim-run", "");
  WriteFile(d / "frames.csv", "frame,template_id,template_learnt\n0,0,1\n1,1,1\n2,0,0\n3,1,0\n");
  WriteRunReport(d.path());
  EXPECT_TRUE(fs::exists(d / "plots" / "trajectory.png"));
  EXPECT_TRUE(fs::exists(d / "plots" / "templates.png"));
  EXPECT_FALSE(fs::exists(d / "plots" / "recall_error.png"));  // needs ground truth
  const cv::Mat tmpl = cv::imread((d / "plots" / "templates.png").string());
  EXPECT_GT(CountColor(tmpl, plots::ClassColor(plots::Class::kLearnt)), 10);
  EXPECT_GT(CountColor(tmpl, plots::ClassColor(plots::Class::kRecalled)), 10);
  EXPECT_NE(ReadFile(d / "report.html").find("No metrics.json"), std::string::npos);
}

TEST(RunReport, ErrorsNameTheFileAndLine) {
  ScratchDir d;
  EXPECT_NE(Message([&] { WriteRunReport(d.path()); }).find("not a run or sweep folder"), std::string::npos);
  WriteFile(d / ".ratsim-run", "");
  std::string m = Message([&] { WriteRunReport(d.path()); });
  EXPECT_NE(m.find("frames.csv: missing"), std::string::npos) << m;

  WriteFile(d / "frames.csv", "frame,template_id,template_learnt\n0,0,1\n1,1,1\n2,1\n");
  m = Message([&] { WriteRunReport(d.path()); });
  EXPECT_NE(m.find((d / "frames.csv").string() + ": line 4: 2 fields, the header has 3"),
            std::string::npos)
      << m;
  WriteFile(d / "frames.csv", "frame,template_id,template_learnt\n0,0,1\n1,x1,1\n");
  m = Message([&] { WriteRunReport(d.path()); });
  EXPECT_NE(m.find("frames.csv: line 3: column template_id: 'x1' is not a number"),
            std::string::npos)
      << m;
  WriteFile(d / "frames.csv", "frame,template\n");
  m = Message([&] { WriteRunReport(d.path()); });
  EXPECT_NE(m.find("frames.csv: line 1: no column 'template_id'"), std::string::npos) << m;
  WriteFile(d / "frames.csv", "frame,template_id,template_learnt\n0,0,1\n");
  WriteFile(d / "metrics.json", "{\"config\": ");
  m = Message([&] { WriteRunReport(d.path()); });
  EXPECT_NE(m.find("metrics.json: not valid JSON"), std::string::npos) << m;
  EXPECT_FALSE(fs::exists(d / "report.html"));
}

void WriteTrials(const fs::path& csv) {
  std::string s = "label,group,td,precision,recall,mean_error_m,template_radius_m\n";
  for (int i = 0; i < 8; ++i) {
    const double td = 0.03 + 0.01 * i;
    s += fmt::format("e{},expectation,{},{},{},{},{}\n", i, td, 1 - 0.01 * i, 0.5 + 0.06 * i,
                     0.3 + 0.1 * i, 1 + 0.5 * i);
    s += fmt::format("n{},no expectation,{},{},{},{},{}\n", i, td, 1 - 0.04 * i, 0.45 + 0.05 * i,
                     0.5 + 0.4 * i, 2 + 1.5 * i);
  }
  WriteFile(csv, s);
}

TEST(Sweep, FiguresOneCurvePerGroup) {
  ScratchDir d;
  WriteTrials(d / "trials.csv");
  const auto trials = plots::ReadTrials(d / "trials.csv");
  ASSERT_EQ(trials.size(), 16u);
  EXPECT_EQ(trials[1].group, "no expectation");
  EXPECT_DOUBLE_EQ(trials[1].precision, 1.0);
  const auto files = plots::WriteSweepPlots(d / "trials.csv", d / "out");
  ASSERT_EQ(files.size(), 3u);
  for (const auto& f : files) {
    const cv::Mat img = cv::imread(f.string());
    EXPECT_EQ(img.size(), cv::Size(900, 650)) << f;
    EXPECT_GT(CountColor(img, plots::PaletteColor(0)), 300) << f;
    EXPECT_GT(CountColor(img, plots::PaletteColor(1)), 300) << f;
  }
  // Precision-recall: "expectation" keeps a higher precision, so its curve lies above the other.
  const cv::Mat pr = cv::imread((d / "out" / "sweep_precision_recall.png").string());
  cv::Mat blue, orange;
  cv::inRange(pr, plots::PaletteColor(0), plots::PaletteColor(0), blue);
  cv::inRange(pr, plots::PaletteColor(1), plots::PaletteColor(1), orange);
  EXPECT_LT(cv::moments(blue, true).m01 / cv::moments(blue, true).m00,
            cv::moments(orange, true).m01 / cv::moments(orange, true).m00);

  const std::string html = SweepHtmlSection(d / "trials.csv", d / "out");
  EXPECT_NE(html.find("<td>no expectation</td>"), std::string::npos);
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);

  // A sweep folder needs no frames.csv.
  WriteFile(d / ".ratsim-run", "");
  const std::string page = ReadFile(WriteRunReport(d.path()));
  EXPECT_NE(page.find("<h2>Sweep</h2>"), std::string::npos);
}

TEST(Sweep, MalformedTrialsNameTheLine) {
  ScratchDir d;
  WriteTrials(d / "trials.csv");
  std::string s = ReadFile(d / "trials.csv");
  s += "bad,expectation,0.1,high,0.5,1,1\n";
  WriteFile(d / "trials.csv", s);
  const std::string m = Message([&] { plots::ReadTrials(d / "trials.csv"); });
  EXPECT_NE(m.find("trials.csv: line 18: column precision: 'high' is not a number"),
            std::string::npos)
      << m;
  WriteFile(d / "trials.csv", "label,group,td\n");
  EXPECT_NE(Message([&] { plots::ReadTrials(d / "trials.csv"); }).find("no column 'precision'"),
            std::string::npos);
}

// The subcommand: exit 0 and a page for a run folder, exit 2 and one line for anything else.
TEST(ReportCommand, ExitCodes) {
  ScratchDir d;
  WriteRunFolder(d / "run");
  auto run = [&](const std::string& args) {
    const std::string cmd =
        std::string(RATSIM_EXE) + " report " + args + " > /dev/null 2> " + (d / "err.txt").string();
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  EXPECT_EQ(run((d / "run").string()), 0);
  EXPECT_TRUE(fs::exists(d / "run" / "report.html"));
  fs::create_directories(d / "other");
  EXPECT_EQ(run((d / "other").string()), 2);
  const std::string err = ReadFile(d / "err.txt");
  EXPECT_NE(err.find("ratsim report: error: " + (d / "other").string() + ": not a run or sweep folder"),
            std::string::npos)
      << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1);
  EXPECT_EQ(run(""), 2);
}

}  // namespace
}  // namespace ratsim
