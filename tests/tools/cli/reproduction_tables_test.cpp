#include "cli/reproduction_tables.h"

#include <gtest/gtest.h>

#include <limits>

#include "common/errors.h"

namespace ratsim {
namespace {

using nlohmann::json;

// A run whose metrics.json holds precision, recall, loop-closure recall and map RMS (no coverage).
SeedRun Run(std::uint64_t seed, double precision, double recall, double lc, double rms_m) {
  SeedRun r;
  r.seed = seed;
  r.folder = "runs/x_s" + std::to_string(seed);
  r.metrics = {{"precision_recall", {{"precision", precision}, {"recall", recall}}},
               {"loop_closure", {{"recall", lc}}},
               {"map", {{"rms_error_m", rms_m}}}};
  return r;
}

scenarios::Bound Min(const std::string& metric, double v) { return {metric, v, 1e300}; }
scenarios::Bound Max(const std::string& metric, double v) { return {metric, -1e300, v}; }

// Two scenarios: `weeks` learnt after `loop`, own seed 2, three seeds; `loop` own seed 1, one run.
std::vector<ScenarioRuns> Suite() {
  ScenarioRuns loop;
  loop.name = "loop";
  loop.own_seed = 1;
  loop.bounds = {Min("precision_recall.precision", 0.95), Max("map.rms_error_m", 12)};
  loop.runs = {Run(1, 1.0, 0.9, 0.8, 9.5)};
  ScenarioRuns weeks;
  weeks.name = "weeks";
  weeks.after = "loop";
  weeks.own_seed = 2;
  weeks.bounds = {Min("loop_closure.recall", 0.9), Min("frames", 100)};
  weeks.runs = {Run(1, 0.98, 0.95, 0.93, 8.0), Run(2, 0.989, 0.991, 0.965, 8.834), Run(3, 1.0, 0.97, 0.95, 9.1)};
  weeks.runs[0].metrics["frames"] = 3000;
  weeks.runs[1].metrics["frames"] = 3296;
  weeks.runs[2].metrics["frames"] = 3100;
  return {loop, weeks};
}

TEST(ReproductionTables, CellsRoundAndShowMissingAsDash) {
  EXPECT_EQ(MetricCell(0.99079754601227, 3), "0.991");
  EXPECT_EQ(MetricCell(8.833721788038666, 2), "8.83");
  EXPECT_EQ(MetricCell(292, 0), "292");
  EXPECT_EQ(MetricCell(std::numeric_limits<double>::quiet_NaN(), 3), "-");
  const std::vector<scenarios::Bound> b = {Min("a", 0.9), Max("b", 15), {"c", 0.25, 1}};
  EXPECT_EQ(BoundCell(b, "a"), "min 0.9");
  EXPECT_EQ(BoundCell(b, "b"), "max 15");
  EXPECT_EQ(BoundCell(b, "c"), "0.25-1");
  EXPECT_EQ(BoundCell(b, "d"), "-");
}

TEST(ReproductionTables, SpreadIsWorstToBestOverTheSeedsThatHaveTheMetric) {
  const auto suite = Suite();
  const Spread lc = SpreadOf(suite[1], "loop_closure.recall");
  EXPECT_EQ(lc.runs, 3);
  EXPECT_DOUBLE_EQ(lc.min, 0.93);
  EXPECT_DOUBLE_EQ(lc.max, 0.965);
  EXPECT_NEAR(lc.spread, 0.035, 1e-12);
  // No run has coverage: no spread, shown as "-".
  const Spread cov = SpreadOf(suite[1], "coverage.recall_all_frames");
  EXPECT_EQ(cov.runs, 0);
  EXPECT_EQ(MetricCell(cov.min, 3), "-");
}

TEST(ReproductionTables, ChangeTableListsOnlyScenariosLearntAfterAnotherAtTheirOwnSeed) {
  const std::string t = ChangeTable(Suite());
  EXPECT_EQ(t,
            "| scenario | learnt first | seed | precision | recall | recall, all frames | frames lost | "
            "loop-closure recall | map RMS |\n"
            "|---|---|---|---|---|---|---|---|---|\n"
            "| `weeks` | `loop` | 2 | 0.989 | 0.991 | - | - | 0.965 | 8.83 m |\n");
}

TEST(ReproductionTables, SeedTableHasAColumnPerSeedOwnInBoldAndBoundedMetricsAfterTheKeyOnes) {
  const std::string t = SeedTable(Suite());
  EXPECT_EQ(t.substr(0, t.find('\n')),
            "| scenario | metric | seed 1 | seed 2 | seed 3 | min | max | spread | bound |");
  // loop ran at seed 1 only: the other seeds' cells are "-".
  EXPECT_NE(t.find("| `loop` | precision | **1.000** | - | - | 1.000 | 1.000 | 0.000 | min 0.95 |\n"),
            std::string::npos) << t;
  EXPECT_NE(t.find("|  | map RMS (m) | **9.50** | - | - | 9.50 | 9.50 | 0.00 | max 12 |\n"), std::string::npos) << t;
  EXPECT_NE(t.find("| `weeks` | precision | 0.980 | **0.989** | 1.000 | 0.980 | 1.000 | 0.020 | - |\n"),
            std::string::npos) << t;
  EXPECT_NE(t.find("|  | loop-closure recall | 0.930 | **0.965** | 0.950 | 0.930 | 0.965 | 0.035 | min 0.9 |\n"),
            std::string::npos) << t;
  // A bounded metric outside the key ones gets its own row, whole numbers as such.
  EXPECT_NE(t.find("|  | `frames` | 3000 | **3296** | 3100 | 3000 | 3296 | 296 | min 100 |\n"), std::string::npos) << t;
  // 2 scenarios x 6 key metrics + 1 bounded, a header and a rule.
  EXPECT_EQ(std::count(t.begin(), t.end(), '\n'), 2 * 6 + 1 + 2);
}

TEST(ReproductionTables, CsvHasARowPerRunAndMetricEmptyWhenMissing) {
  const std::string csv = ReproductionCsv(Suite());
  EXPECT_EQ(csv.rfind("scenario,seed,own_seed,metric,value\nloop,1,1,precision_recall.precision,1\n", 0), 0u) << csv;
  EXPECT_NE(csv.find("weeks,2,1,map.rms_error_m,8.834\n"), std::string::npos);
  EXPECT_NE(csv.find("weeks,3,0,coverage.frames_lost,\n"), std::string::npos);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 1 * 6 + 3 * 7);
}

TEST(ReproductionTables, JsonHoldsBoundsRunsAndSpreads) {
  const json j = ReproductionJson("ci", Suite());
  EXPECT_EQ(j["suite"], "ci");
  EXPECT_EQ(j["seeds"], json({1, 2, 3}));
  const json& w = j["scenarios"][1];
  EXPECT_EQ(w["after"], "loop");
  EXPECT_EQ(w["own_seed"], 2);
  EXPECT_EQ(w["bounds"][0], json({{"metric", "loop_closure.recall"}, {"min", 0.9}}));
  EXPECT_EQ(w["runs"][2]["metrics"]["map.rms_error_m"], 9.1);
  EXPECT_TRUE(w["runs"][2]["metrics"]["coverage.frames_lost"].is_null());
  EXPECT_EQ(w["spread"]["map.rms_error_m"]["max"], 9.1);
}

TEST(ReproductionTables, RegionsAreReplacedBetweenTheirMarkersOnly) {
  const std::string doc =
      "intro\n<!-- reproduce:ci begin -->\nold table\n<!-- reproduce:ci end -->\nmiddle\n"
      "<!-- reproduce:ci-seeds begin -->\n<!-- reproduce:ci-seeds end -->\nend\n";
  const std::string out = ReplaceDocRegions(doc, {{"ci", "A\n"}, {"ci-seeds", "B\nC\n"}}, "doc.md");
  EXPECT_EQ(out,
            "intro\n<!-- reproduce:ci begin -->\nA\n<!-- reproduce:ci end -->\nmiddle\n"
            "<!-- reproduce:ci-seeds begin -->\nB\nC\n<!-- reproduce:ci-seeds end -->\nend\n");
  EXPECT_EQ(DocRegion(out, "ci-seeds", "doc.md"), "B\nC\n");
  EXPECT_THROW(DocRegion(out, "full", "doc.md"), InputError);
  EXPECT_THROW(DocRegion("<!-- reproduce:ci end -->\n<!-- reproduce:ci begin -->\n", "ci", "doc.md"), InputError);
}

// The doc as `--write-doc` writes it from every seed's runs.
std::string FullDoc() {
  return ReplaceDocRegions(
      "x\n<!-- reproduce:ci begin -->\n<!-- reproduce:ci end -->\n<!-- reproduce:ci-seeds begin -->\n"
      "<!-- reproduce:ci-seeds end -->\n",
      DocRegions("ci", Suite()), "doc.md");
}

// What the doc test regenerates: each scenario at its own seed alone.
std::vector<ScenarioRuns> OwnSeedsOnly() {
  auto suite = Suite();
  for (auto& s : suite) {
    std::vector<SeedRun> own;
    for (const auto& r : s.runs) {
      if (r.seed == s.own_seed) own.push_back(r);
    }
    s.runs = own;
  }
  return suite;
}

TEST(ReproductionTables, DocWrittenFromEverySeedAgreesWithItsOwnSeedRunsAlone) {
  EXPECT_TRUE(CompareDoc(FullDoc(), "ci", Suite(), "doc.md").empty());
  const auto diffs = CompareDoc(FullDoc(), "ci", OwnSeedsOnly(), "doc.md");
  EXPECT_TRUE(diffs.empty()) << diffs.front();
}

TEST(ReproductionTables, DocCheckFindsAChangedOwnSeedValueAChangedBoundAndAStaleChangeRow) {
  // The weeks-later run now recalls less at its own seed (the stale-row case).
  auto changed = OwnSeedsOnly();
  changed[1].runs[0].metrics["precision_recall"]["recall"] = 0.989;
  auto diffs = CompareDoc(FullDoc(), "ci", changed, "doc.md");
  ASSERT_EQ(diffs.size(), 2u);
  EXPECT_NE(diffs[0].find("region reproduce:ci differs"), std::string::npos) << diffs[0];
  EXPECT_NE(diffs[1].find("weeks recall: seed 2 is '**0.991**', regenerated '**0.989**'"), std::string::npos)
      << diffs[1];

  // A bound edited in the scenario file but not in the doc.
  auto rebound = OwnSeedsOnly();
  rebound[0].bounds[1].max = 11;
  diffs = CompareDoc(FullDoc(), "ci", rebound, "doc.md");
  ASSERT_EQ(diffs.size(), 1u);
  EXPECT_NE(diffs[0].find("loop map RMS: bound 'max 12', the scenario file says 'max 11'"), std::string::npos)
      << diffs[0];

  // A scenario the doc does not list, and a row the suite lost.
  auto more = OwnSeedsOnly();
  more.push_back(more[0]);
  more.back().name = "new";
  more.erase(more.begin());
  diffs = CompareDoc(FullDoc(), "ci", more, "doc.md");
  ASSERT_EQ(diffs.size(), 2u);
  EXPECT_NE(diffs[0].find("no rows for new"), std::string::npos) << diffs[0];
  EXPECT_NE(diffs[1].find("rows for `loop`, not in the suite"), std::string::npos) << diffs[1];
}

TEST(ReproductionTables, DocCheckWithEverySeedAlsoComparesMinMaxAndSpread) {
  std::string doc = FullDoc();
  const std::string row = "| loop-closure recall | 0.930 | **0.965** | 0.950 | 0.930 | 0.965 | 0.035 |";
  const std::string typed = "| loop-closure recall | 0.930 | **0.965** | 0.950 | 0.930 | 0.965 | 0.030 |";
  ASSERT_NE(doc.find(row), std::string::npos) << doc;
  doc.replace(doc.find(row), row.size(), typed);
  // Own seeds alone cannot tell (the spread needs the other seeds); every seed can.
  EXPECT_TRUE(CompareDoc(doc, "ci", OwnSeedsOnly(), "doc.md").empty());
  const auto diffs = CompareDoc(doc, "ci", Suite(), "doc.md");
  ASSERT_EQ(diffs.size(), 1u);
  EXPECT_NE(diffs[0].find("weeks loop-closure recall: spread is '0.030', regenerated '0.035'"), std::string::npos)
      << diffs[0];
}

}  // namespace
}  // namespace ratsim
