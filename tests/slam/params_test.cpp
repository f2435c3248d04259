#include "ratslam/params.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ratslam {
namespace {

// Message of the std::invalid_argument Validate throws, or "" when it accepts.
std::string ValidationError(const PipelineParams& p) {
  try {
    Validate(p);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Params, AerialPresetIsAerialPaperTable) {
  const PipelineParams p = AerialPreset();
  EXPECT_EQ(p.preset, "aerial");
  EXPECT_EQ(p.odometry.image_width_px, 240);
  EXPECT_EQ(p.odometry.image_height_px, 200);
  EXPECT_EQ(p.odometry.patch_size_px, 32);
  EXPECT_EQ(p.odometry.offset_range_px, 10);
  EXPECT_DOUBLE_EQ(p.odometry.yaw_gain_deg_per_px, 0.67);
  EXPECT_DOUBLE_EQ(p.odometry.speed_gain_m_per_px, 0.05);
  EXPECT_EQ(p.templates.template_size_px, 32);
  EXPECT_EQ(p.templates.subframe_px, 24);
  EXPECT_EQ(p.templates.offset_range_px, 4);
  EXPECT_EQ(p.templates.expectation_range, 5);
  EXPECT_DOUBLE_EQ(p.templates.expectation_increment, 0.1);
  EXPECT_DOUBLE_EQ(p.templates.threshold_decay, 0.02);
  EXPECT_DOUBLE_EQ(p.templates.max_threshold_factor, 2.0);
  EXPECT_GE(p.templates.default_threshold, 0.03);  // inside Milford et al. 2011's sweep
  EXPECT_LE(p.templates.default_threshold, 0.15);
  EXPECT_NO_THROW(Validate(p));
}

TEST(Params, RoadPresetIsRoadPaperTable) {
  const PipelineParams p = RoadPreset();
  EXPECT_EQ(p.preset, "road");
  EXPECT_EQ(p.odometry.image_width_px, 320);
  EXPECT_EQ(p.odometry.image_height_px, 240);
  EXPECT_EQ(p.odometry.patch_size_px, 32);
  EXPECT_EQ(p.odometry.offset_range_px, 10);
  EXPECT_DOUBLE_EQ(p.odometry.yaw_gain_deg_per_px, 0.19);
  EXPECT_DOUBLE_EQ(p.odometry.speed_gain_m_per_px, 0.21);
  EXPECT_EQ(p.templates.subframe_px, 30);
  EXPECT_EQ(p.templates.offset_range_px, 1);
  EXPECT_EQ(p.templates.expectation_range, 20);
  EXPECT_DOUBLE_EQ(p.templates.expectation_increment, 0.1);
  EXPECT_DOUBLE_EQ(p.templates.threshold_decay, 0.02);
  EXPECT_DOUBLE_EQ(p.templates.default_threshold, 0.045);
  EXPECT_NO_THROW(Validate(p));
}

TEST(Params, PresetsDifferOnlyWhereThePapersDo) {
  const PipelineParams a = AerialPreset(), r = RoadPreset();
  EXPECT_NE(a.templates.subframe_px, r.templates.subframe_px);
  EXPECT_NE(a.templates.offset_range_px, r.templates.offset_range_px);
  EXPECT_NE(a.templates.expectation_range, r.templates.expectation_range);
  EXPECT_NE(a.odometry.image_width_px, r.odometry.image_width_px);
  // Shared by both papers' tables.
  EXPECT_EQ(a.templates.template_size_px, r.templates.template_size_px);
  EXPECT_EQ(a.odometry.patch_size_px, r.odometry.patch_size_px);
  EXPECT_EQ(a.odometry.offset_range_px, r.odometry.offset_range_px);
  EXPECT_EQ(a.templates.expectation_increment, r.templates.expectation_increment);
  EXPECT_EQ(a.templates.threshold_decay, r.templates.threshold_decay);
}

TEST(Params, PresetByName) {
  for (const std::string& name : PresetNames()) {
    EXPECT_EQ(PresetByName(name).preset, name);
  }
  EXPECT_EQ(PresetByName("road").templates.subframe_px, RoadPreset().templates.subframe_px);
  EXPECT_EQ(PresetNames().size(), 2u);
  try {
    PresetByName("submarine");
    FAIL() << "unknown preset accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("submarine"), std::string::npos) << e.what();
  }
}

TEST(Params, ValidateRejectsSubframeLargerThanTemplate) {
  PipelineParams p = AerialPreset();
  p.templates.subframe_px = 26;  // 26 + 2 * 4 = 34 > 32
  const std::string error = ValidationError(p);
  EXPECT_NE(error.find("templates.subframe_px"), std::string::npos) << error;
  EXPECT_NE(error.find("34"), std::string::npos) << error;
  p.templates.subframe_px = 24;  // 24 + 8 = 32 fits exactly
  EXPECT_EQ(ValidationError(p), "");
}

TEST(Params, ValidateNamesTheOffendingField) {
  struct Case {
    const char* field;
    void (*mutate)(PipelineParams&);
  };
  const Case cases[] = {
      {"odometry.patch_size_px", [](PipelineParams& p) { p.odometry.patch_size_px = 190; }},
      {"templates.default_threshold", [](PipelineParams& p) { p.templates.default_threshold = 0; }},
      {"templates.threshold_decay", [](PipelineParams& p) { p.templates.threshold_decay = 1.5; }},
      {"templates.max_threshold_factor",
       [](PipelineParams& p) { p.templates.max_threshold_factor = 0.5; }},
      {"pose_cells.excite_dim", [](PipelineParams& p) { p.pose_cells.excite_dim = 6; }},
      {"pose_cells.cell_size_m", [](PipelineParams& p) { p.pose_cells.cell_size_m = -1; }},
      {"experience_map.correction", [](PipelineParams& p) { p.experience_map.correction = 0.7; }},
      {"experience_map.loops", [](PipelineParams& p) { p.experience_map.loops = -1; }},
      {"experience_map.settle_tolerance",
       [](PipelineParams& p) { p.experience_map.settle_tolerance = -1e-9; }},
      {"experience_map.settle_tolerance",
       [](PipelineParams& p) { p.experience_map.settle_tolerance = std::nan(""); }},
      {"experience_map.max_link_updates",
       [](PipelineParams& p) { p.experience_map.max_link_updates = -1; }},
      // Non-finite values are named with their group like every other field.
      {"templates.default_threshold",
       [](PipelineParams& p) { p.templates.default_threshold = std::nan(""); }},
      {"odometry.yaw_gain_deg_per_px",
       [](PipelineParams& p) {
         p.odometry.yaw_gain_deg_per_px = std::numeric_limits<double>::infinity();
       }},
  };
  for (const Case& c : cases) {
    PipelineParams p = AerialPreset();
    c.mutate(p);
    const std::string error = ValidationError(p);
    EXPECT_NE(error.find(c.field), std::string::npos) << "expected '" << c.field << "' in '" << error << "'";
  }
}

// Reproduced with tests/fuzz/params_json_fuzz.cpp: sizes without an upper bound passed
// validation and made Pipeline allocate gigabytes ({"pose_cells": {"dim_xy": 5000}}: 7.2 GB of
// cells; a 100000-pixel odometry image with a 40000-pixel search range: 6.4e9 offsets).
TEST(Params, ValidateBoundsWhatThePipelineAllocates) {
  PipelineParams p = AerialPreset();
  p.pose_cells.dim_xy = 5000;
  std::string error = ValidationError(p);
  EXPECT_NE(error.find("pose_cells.dim_xy must be in [3, 128], got 5000"), std::string::npos) << error;
  p.pose_cells.dim_xy = 128;  // with dim_th 180: 2.9 M cells, the largest network taken
  p.pose_cells.dim_th = 180;
  EXPECT_EQ(ValidationError(p), "");
  p.pose_cells.dim_th = 181;
  EXPECT_NE(ValidationError(p).find("pose_cells.dim_th"), std::string::npos);
  p = AerialPreset();
  p.odometry.image_width_px = p.odometry.image_height_px = 100000;
  EXPECT_NE(ValidationError(p).find("odometry.image_width_px/height_px"), std::string::npos);
  p.odometry.image_width_px = p.odometry.image_height_px = 4096;
  p.odometry.offset_range_px = 257;
  EXPECT_NE(ValidationError(p).find("odometry.offset_range_px"), std::string::npos);
  p.odometry.offset_range_px = 256;
  EXPECT_EQ(ValidationError(p), "");
}

TEST(Params, ValidateRejectsOdometryPatchThatDoesNotFit) {
  PipelineParams p = RoadPreset();
  p.odometry.image_height_px = 48;  // 32 + 2 * 10 = 52 > 48
  EXPECT_NE(ValidationError(p).find("odometry.patch_size_px"), std::string::npos);
  p.odometry.image_height_px = 52;
  EXPECT_EQ(ValidationError(p), "");
}

}  // namespace
}  // namespace ratslam
