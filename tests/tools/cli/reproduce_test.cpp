// `ratsim reproduce` on the real executable, over a two-scenario suite of 1-second lab runs.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "test_util.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::ReadFile;
using testing::ScratchDir;
using testing::WriteFile;

// Exit code of `ratsim ARGS` run in dir (stdout and stderr to dir/out.txt).
int Ratsim(const std::string& args, const ScratchDir& d) {
  const std::string cmd = "cd '" + d.path().string() + "' && " + RATSIM_EXE + " " + args + " > out.txt 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// suite/ci/short.yaml (own seed 2) and suite/stress/later.yaml (after short.yaml, own seed 7).
void WriteSuite(const ScratchDir& d) {
  fs::create_directories(d / "suite" / "ci");
  fs::create_directories(d / "suite" / "stress");
  WriteFile(d / "suite" / "ci" / "short.yaml",
            "random_seed: 2\nworld: {name: lab}\nrun: {duration_s: 1}\n"
            "bounds:\n  frames: {min: 1}\n  map.rms_error_m: {max: 100}\n");
  WriteFile(d / "suite" / "stress" / "later.yaml",
            "random_seed: 7\nworld: {name: lab}\nrun: {duration_s: 0.5}\nafter: ../ci/short.yaml\n"
            "bounds:\n  frames: {min: 1}\n");
}

TEST(Reproduce, RejectsBadInputWithExitCode2) {
  ScratchDir d;
  WriteSuite(d);
  EXPECT_EQ(Ratsim("reproduce --help", d), 0);
  EXPECT_EQ(Ratsim("reproduce --out o --scenarios suite", d), 2) << ReadFile(d / "out.txt");       // no suite
  EXPECT_EQ(Ratsim("reproduce --ci --full --out o --scenarios suite", d), 2);
  EXPECT_EQ(Ratsim("reproduce --ci --scenarios suite", d), 2);                                     // no --out
  EXPECT_EQ(Ratsim("reproduce --ci --out o --scenarios suite --seeds 1,x", d), 2);
  EXPECT_NE(ReadFile(d / "out.txt").find("--seeds: 'x' is not a whole number"), std::string::npos);
  EXPECT_EQ(Ratsim("reproduce --full --out o --scenarios nowhere", d), 2);
  EXPECT_EQ(Ratsim("reproduce --ci --scenarios suite --seeds own --from-runs suite", d), 2);       // no runs there
  EXPECT_NE(ReadFile(d / "out.txt").find("no run of short at seed 2"), std::string::npos) << ReadFile(d / "out.txt");
  EXPECT_FALSE(fs::exists(d / "o"));
}

TEST(Reproduce, RunsEverySeedPlusTheOwnWritesTablesAndChecksTheDoc) {
  ScratchDir d;
  WriteSuite(d);
  const std::string run = "reproduce --ci --scenarios suite --seeds 1 --jobs 2 --quiet --out rep";
  ASSERT_EQ(Ratsim(run, d), 0) << ReadFile(d / "out.txt");
  for (const char* f : {"runs/short_s1/metrics.json", "runs/short_s2/metrics.json", "runs/later_s1/metrics.json",
                        "runs/later_s7/metrics.json", "reproduction_ci.json", "reproduction_ci.csv",
                        "reproduction_ci.md", ".ratsim-reproduction"}) {
    EXPECT_TRUE(fs::exists(d / "rep" / f)) << f;
  }
  EXPECT_FALSE(fs::exists(d / "rep" / "runs" / "later_s2"));
  // Each run is `ratsim run FILE --seed N`: its summary says so and carries the seed.
  const json summary = json::parse(ReadFile(d / "rep" / "runs" / "later_s1" / "summary.json"));
  EXPECT_EQ(summary["command"], "ratsim run suite/stress/later.yaml --seed 1 --quiet --out rep/runs/later_s1");
  EXPECT_EQ(summary["random_seed"], 1);
  EXPECT_EQ(summary["phases"].size(), 2u);  // short.yaml learnt first
  const json table = json::parse(ReadFile(d / "rep" / "reproduction_ci.json"));
  EXPECT_EQ(table["seeds"], json({1, 2, 7}));
  EXPECT_EQ(table["scenarios"][1]["after"], "short");
  const std::string md = ReadFile(d / "rep" / "reproduction_ci.md");
  EXPECT_NE(md.find("| `later` | `short` | 7 |"), std::string::npos) << md;

  // The same seeds again: the same bytes.
  const std::string tables[] = {ReadFile(d / "rep" / "reproduction_ci.json"), ReadFile(d / "rep" / "reproduction_ci.csv"), md,
                                ReadFile(d / "rep" / "runs" / "short_s2" / "metrics.json"),
                                ReadFile(d / "rep" / "runs" / "short_s2" / "frames.csv")};
  ASSERT_EQ(Ratsim(run, d), 0) << ReadFile(d / "out.txt");
  EXPECT_EQ(ReadFile(d / "rep" / "reproduction_ci.json"), tables[0]);
  EXPECT_EQ(ReadFile(d / "rep" / "reproduction_ci.csv"), tables[1]);
  EXPECT_EQ(ReadFile(d / "rep" / "reproduction_ci.md"), tables[2]);
  EXPECT_EQ(ReadFile(d / "rep" / "runs" / "short_s2" / "metrics.json"), tables[3]);
  EXPECT_EQ(ReadFile(d / "rep" / "runs" / "short_s2" / "frames.csv"), tables[4]);

  // --resume keeps the finished runs: nothing is run again.
  ASSERT_EQ(Ratsim(run + " --resume", d), 0);
  EXPECT_NE(ReadFile(d / "out.txt").find("4 runs (0 run now, 4 kept)"), std::string::npos) << ReadFile(d / "out.txt");

  // The doc written from every seed agrees with the own-seed runs alone; a changed cell does not.
  WriteFile(d / "doc.md", "# doc\n<!-- reproduce:ci begin -->\n<!-- reproduce:ci end -->\ntext\n"
                          "<!-- reproduce:ci-seeds begin -->\n<!-- reproduce:ci-seeds end -->\n");
  ASSERT_EQ(Ratsim("reproduce --ci --scenarios suite --seeds 1 --from-runs rep --write-doc doc.md", d), 0)
      << ReadFile(d / "out.txt");
  const std::string doc = ReadFile(d / "doc.md");
  EXPECT_NE(doc.find("| `short` | precision |"), std::string::npos) << doc;
  EXPECT_EQ(Ratsim("reproduce --ci --scenarios suite --seeds own --from-runs rep --check-doc doc.md", d), 0)
      << ReadFile(d / "out.txt");
  // A seed not run: an input error, or with --allow-missing a "-" (never for the own seed).
  EXPECT_EQ(Ratsim("reproduce --ci --scenarios suite --seeds 1,3 --from-runs rep", d), 2);
  ASSERT_EQ(Ratsim("reproduce --ci --scenarios suite --seeds 1,3 --from-runs rep --allow-missing --out part", d), 0)
      << ReadFile(d / "out.txt");
  EXPECT_NE(ReadFile(d / "out.txt").find("2 runs missing, shown as \"-\": short seed 3, later seed 3"), std::string::npos)
      << ReadFile(d / "out.txt");
  EXPECT_NE(ReadFile(d / "part" / "reproduction_ci.md").find("| seed 1 | seed 2 | seed 7 |"), std::string::npos);
  const size_t at = doc.find("|  | `frames` | ");  // short's row: the first scenario listed
  ASSERT_NE(at, std::string::npos) << doc;
  std::string edited = doc;
  edited.replace(doc.find("| **", at), 4, "| **9");  // the own seed's frame count, now with a leading 9
  WriteFile(d / "doc.md", edited);
  EXPECT_EQ(Ratsim("reproduce --ci --scenarios suite --seeds own --from-runs rep --check-doc doc.md", d), 1);
  EXPECT_NE(ReadFile(d / "out.txt").find("short frames: seed 2 is '**9"), std::string::npos) << ReadFile(d / "out.txt");
}

TEST(Reproduce, FullSuiteIsTheTopLevelScenarioFiles) {
  ScratchDir d;
  WriteSuite(d);
  fs::copy_file(d / "suite" / "ci" / "short.yaml", d / "suite" / "top.yaml");
  ASSERT_EQ(Ratsim("reproduce --full --scenarios suite --seeds own --quiet --out rep", d), 0) << ReadFile(d / "out.txt");
  const json table = json::parse(ReadFile(d / "rep" / "reproduction_full.json"));
  ASSERT_EQ(table["scenarios"].size(), 1u);
  EXPECT_EQ(table["scenarios"][0]["scenario"], "top");
  EXPECT_TRUE(fs::exists(d / "rep" / "runs" / "top_s2" / "report.html"));
}

}  // namespace
}  // namespace ratsim
