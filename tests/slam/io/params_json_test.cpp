#include "ratslam/io/params_json.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace ratslam {
namespace {

using nlohmann::json;

// Message of the std::invalid_argument ApplyJson throws, or "" when it accepts.
std::string JsonError(const json& j, PipelineParams* p, const std::string& source = "test.json") {
  try {
    ApplyJson(j, p, source);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

PipelineParams Modified() {
  PipelineParams p = AerialPreset();
  p.odometry.yaw_gain_deg_per_px = 0.33;
  p.odometry.patch_b_center_y = 0.8;
  p.odometry.min_patch_texture = 0.02;
  p.odometry.hold_motion_when_flat = false;
  p.templates.subframe_px = 20;
  p.templates.default_threshold = 0.0725;
  p.templates.expectation = false;
  p.templates.expectation_increment_relative = true;
  p.pose_cells.dim_th = 24;
  p.pose_cells.global_inhibition = 1.25e-5;
  p.experience_map.loops = 3;
  return p;
}

TEST(ParamsJson, ToJsonHasEveryGroupAndField) {
  const json j = ToJson(AerialPreset());
  EXPECT_EQ(j.at("preset"), "aerial");
  EXPECT_EQ(j.at("templates").at("subframe_px"), 24);
  EXPECT_EQ(j.at("templates").at("expectation"), true);
  EXPECT_DOUBLE_EQ(j.at("odometry").at("yaw_gain_deg_per_px").get<double>(), 0.67);
  EXPECT_EQ(j.at("pose_cells").at("dim_xy"), 21);
  EXPECT_DOUBLE_EQ(j.at("experience_map").at("correction").get<double>(), 0.5);
  EXPECT_EQ(j.at("templates").size(), 15u);
  EXPECT_EQ(j.at("odometry").size(), 12u);
  EXPECT_DOUBLE_EQ(j.at("odometry").at("min_patch_texture").get<double>(), 0.0);  // off
}

TEST(ParamsJson, RoundTripRestoresEveryField) {
  const PipelineParams original = Modified();
  const json j = ToJson(original);
  PipelineParams loaded = AerialPreset();
  ASSERT_EQ(JsonError(j, &loaded), "");
  EXPECT_EQ(ToJson(loaded), j);
  // Without the preset key, starting from the other preset: every field must still be set.
  json fields = j;
  fields.erase("preset");
  PipelineParams from_road = RoadPreset();
  ASSERT_EQ(JsonError(fields, &from_road), "");
  EXPECT_EQ(from_road.preset, "road");
  from_road.preset = original.preset;
  EXPECT_EQ(ToJson(from_road), j);
  EXPECT_EQ(loaded.templates.subframe_px, 20);
  EXPECT_EQ(loaded.templates.default_threshold, 0.0725);
  EXPECT_FALSE(loaded.templates.expectation);
  EXPECT_TRUE(loaded.templates.expectation_increment_relative);
  EXPECT_EQ(loaded.pose_cells.global_inhibition, 1.25e-5);
  EXPECT_EQ(loaded.experience_map.loops, 3);
  // Through text as well: doubles survive serialisation exactly.
  PipelineParams reparsed;
  ASSERT_EQ(JsonError(json::parse(j.dump()), &reparsed), "");
  EXPECT_EQ(ToJson(reparsed), j);
}

TEST(ParamsJson, PartialOverrideTouchesOnlyGivenFields) {
  PipelineParams p = AerialPreset();
  ASSERT_EQ(JsonError({{"templates", {{"subframe_px", 22}}}, {"experience_map", {{"loops", 7}}}}, &p), "");
  PipelineParams expected = AerialPreset();
  expected.templates.subframe_px = 22;
  expected.experience_map.loops = 7;
  EXPECT_EQ(ToJson(p), ToJson(expected));
}

TEST(ParamsJson, PresetKeyResetsBeforeFieldsApply) {
  PipelineParams p = Modified();
  ASSERT_EQ(JsonError({{"preset", "road"}, {"templates", {{"expectation_range", 12}}}}, &p), "");
  PipelineParams expected = RoadPreset();
  expected.templates.expectation_range = 12;
  EXPECT_EQ(ToJson(p), ToJson(expected));
  EXPECT_NE(JsonError({{"preset", "boat"}}, &p).find("boat"), std::string::npos);
}

TEST(ParamsJson, RejectsUnknownKeysWithTheirPath) {
  PipelineParams p = AerialPreset();
  const json before = ToJson(p);
  std::string e = JsonError({{"templates", {{"subframe", 22}}}}, &p, "my.json");
  EXPECT_NE(e.find("templates.subframe"), std::string::npos) << e;
  EXPECT_NE(e.find("my.json"), std::string::npos) << e;
  e = JsonError({{"pose_cell", {{"dim_xy", 22}}}}, &p);
  EXPECT_NE(e.find("pose_cell"), std::string::npos) << e;
  EXPECT_NE(e.find("not a known parameter"), std::string::npos) << e;
  EXPECT_EQ(ToJson(p), before) << "a rejected file must leave the parameters untouched";
}

TEST(ParamsJson, RejectsWrongTypesWithTheFieldName) {
  PipelineParams p = AerialPreset();
  const json before = ToJson(p);
  struct Case {
    json j;
    const char* field;
  };
  const Case cases[] = {
      {{{"templates", {{"subframe_px", "24"}}}}, "templates.subframe_px"},
      {{{"templates", {{"subframe_px", 24.5}}}}, "templates.subframe_px"},
      {{{"templates", {{"expectation", 1}}}}, "templates.expectation"},
      {{{"odometry", {{"yaw_gain_deg_per_px", "fast"}}}}, "odometry.yaw_gain_deg_per_px"},
      {{{"pose_cells", 5}}, "pose_cells"},
      {{{"preset", 3}}, "preset"},
  };
  for (const Case& c : cases) {
    const std::string e = JsonError(c.j, &p);
    EXPECT_NE(e.find(c.field), std::string::npos) << c.j.dump() << " -> '" << e << "'";
  }
  EXPECT_NE(JsonError(json::array({1, 2}), &p), "");
  EXPECT_EQ(ToJson(p), before);
}

TEST(ParamsJson, RejectsIntegersOutsideTheFieldsType) {
  PipelineParams p = AerialPreset();
  for (const json& big : {json(4294967296LL), json(-4294967296LL), json(18446744073709551615ULL)}) {
    const std::string e = JsonError({{"pose_cells", {{"dim_xy", big}}}}, &p);
    EXPECT_NE(e.find("pose_cells.dim_xy is out of range"), std::string::npos) << big << " -> " << e;
  }
  EXPECT_EQ(p.pose_cells.dim_xy, 21);
}

TEST(ParamsJson, AcceptsIntegerForDoubleField) {
  PipelineParams p = AerialPreset();
  ASSERT_EQ(JsonError({{"experience_map", {{"delta_pc_threshold", 3}}}}, &p), "");
  EXPECT_EQ(p.experience_map.delta_pc_threshold, 3.0);
}

TEST(ParamsJson, RejectsOutOfRangeValuesViaValidate) {
  PipelineParams p = AerialPreset();
  const std::string e = JsonError({{"templates", {{"offset_range_px", 5}}}}, &p, "cfg.json");
  EXPECT_NE(e.find("templates.subframe_px"), std::string::npos) << e;  // 24 + 10 > 32
  EXPECT_NE(e.find("cfg.json"), std::string::npos) << e;
  EXPECT_EQ(p.templates.offset_range_px, 4);
}

TEST(ParamsJson, ApplyOverride) {
  PipelineParams p = AerialPreset();
  ApplyOverride("templates.default_threshold=0.08", &p);
  EXPECT_EQ(p.templates.default_threshold, 0.08);
  ApplyOverride("templates.expectation=false", &p);
  EXPECT_FALSE(p.templates.expectation);
  ApplyOverride("pose_cells.dim_xy=25", &p);
  EXPECT_EQ(p.pose_cells.dim_xy, 25);
  // Everything else is untouched.
  PipelineParams expected = AerialPreset();
  expected.templates.default_threshold = 0.08;
  expected.templates.expectation = false;
  expected.pose_cells.dim_xy = 25;
  EXPECT_EQ(ToJson(p), ToJson(expected));
  // A bare word is taken as a string.
  ApplyOverride("preset=road", &p);
  EXPECT_EQ(ToJson(p), ToJson(RoadPreset()));
}

TEST(ParamsJson, ApplyOverrideRejectsBadAssignments) {
  PipelineParams p = AerialPreset();
  const json before = ToJson(p);
  EXPECT_THROW(ApplyOverride("templates.default_threshold", &p), std::invalid_argument);
  EXPECT_THROW(ApplyOverride("=3", &p), std::invalid_argument);
  try {
    ApplyOverride("templates.subframe_px=big", &p);
    FAIL() << "string accepted for an integer";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("templates.subframe_px"), std::string::npos) << e.what();
  }
  try {
    ApplyOverride("templates.treshold=0.1", &p);
    FAIL() << "misspelt field accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("templates.treshold"), std::string::npos) << e.what();
  }
  EXPECT_EQ(ToJson(p), before);
}

// nlohmann::json keeps the last of two equal keys: a repeated group would silently drop the first.
TEST(ParamsJson, StrictParseRejectsRepeatedKeysAndNamesSyntaxErrors) {
  EXPECT_NO_THROW(ParseJsonStrict(R"({"templates": {"default_threshold": 0.1}, "pose_cells": {"dim_xy": 21}})", "p.json"));
  const std::pair<const char*, const char*> bad[] = {
      {R"({"templates": {"default_threshold": 0.1}, "templates": {"expectation": false}})", "key 'templates' appears twice"},
      {R"({"templates": {"default_threshold": 0.1, "default_threshold": 0.2}})", "key 'templates.default_threshold' appears twice"},
      {R"({"a": [{"x": 1, "x": 2}]})", "key 'a.x' appears twice"},
      {R"({"templates": {"default_threshold": 0.1})", "p.json: not valid JSON: line 1"},
  };
  for (const auto& [text, fragment] : bad) {
    try {
      ParseJsonStrict(text, "p.json");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
  // Siblings in different objects may share names.
  EXPECT_NO_THROW(ParseJsonStrict(R"({"a": {"x": 1}, "b": {"x": 2}})", "p.json"));
  EXPECT_THROW(ReadJsonFile("/no/such/params.json"), std::invalid_argument);
}

// Size and count parameters have upper limits, so no value can make the core allocate without
// bound (dim_xy = 2000 took 4.6 GB; 100000 died in bad_alloc).
TEST(ParamsJson, SizeParametersAreBounded) {
  PipelineParams p = AerialPreset();
  for (const char* set : {"pose_cells.dim_xy=100000", "pose_cells.dim_xy=2000", "pose_cells.dim_th=100000",
                          "odometry.image_width_px=1000000", "odometry.offset_range_px=2147483647",
                          "templates.subframe_px=2147483647", "templates.offset_range_px=2147483647",
                          "pose_cells.decode_radius_cells=2147483647", "experience_map.loops=2000000000",
                          "templates.blur_radius_px=100000"}) {
    EXPECT_THROW(ApplyOverride(set, &p), std::invalid_argument) << set;
  }
  EXPECT_NO_THROW(ApplyOverride("pose_cells.dim_xy=128", &p));
  EXPECT_NO_THROW(ApplyOverride("pose_cells.dim_th=180", &p));
}

TEST(ParamsJson, ToTextListsQualifiedFields) {
  const std::string text = ToText(AerialPreset());
  EXPECT_NE(text.find("templates.subframe_px = 24"), std::string::npos) << text;
  EXPECT_NE(text.find("# s: template sub frame size"), std::string::npos);
  EXPECT_NE(text.find("templates.expectation = true"), std::string::npos);
  EXPECT_NE(text.find("odometry.yaw_gain_deg_per_px = 0.67"), std::string::npos);
  EXPECT_NE(text.find("experience_map.loops = 10"), std::string::npos);
}

TEST(ParamsJson, SeqSlamOverridesGoThroughItsFieldListAndValidation) {
  SeqSlamParams p;
  ApplyOverride("seqslam.sequence_length=5", &p);
  ApplyOverride("uniqueness_threshold=0.9", &p);
  EXPECT_EQ(p.sequence_length, 5);
  EXPECT_DOUBLE_EQ(p.uniqueness_threshold, 0.9);
  const json j = ToJson(p);
  EXPECT_EQ(j.size(), 11u);
  EXPECT_EQ(j.at("sequence_length"), 5);
  auto message = [&](const std::string& a) {
    try {
      ApplyOverride(a, &p);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("seqslam.bogus=1").find("seqslam.bogus"), std::string::npos);
  EXPECT_NE(message("seqslam.sequence_length=x").find("must be an integer"), std::string::npos);
  EXPECT_NE(message("seqslam.sequence_length=0").find("sequence_length"), std::string::npos);
  EXPECT_NE(message("seqslam.a.b=1").find("expected seqslam.field=value"), std::string::npos);
  EXPECT_EQ(p.sequence_length, 5);  // a rejected override changes nothing
}

}  // namespace
}  // namespace ratslam
