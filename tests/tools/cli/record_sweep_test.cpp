#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "cli/batch.h"
#include "common/errors.h"
#include "cli/export.h"
#include "cli/jobs.h"
#include "cli/record.h"
#include "cli/run.h"
#include "cli/sweep.h"
#include "test_util.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::ScratchDir;

// A two-second lab scenario with lights going out for half a second: every sensor, an event.
fs::path WriteScenario(const fs::path& dir) {
  const fs::path f = dir / "lab_tiny.yaml";
  std::ofstream(f) << "world: {name: lab}\n"
                      "run: {duration_s: 2}\n"
                      "slam: {odometry: wheel}\n"
                      "events:\n  - {kind: lights_off, start: 1.5, end: 2.0}\n";
  return f;
}

// A scope run in another working directory (for relative --out paths), restored at its end.
class InFolder {
 public:
  explicit InFolder(const fs::path& dir) : previous_(fs::current_path()) { fs::current_path(dir); }
  ~InFolder() { fs::current_path(previous_); }
  InFolder(const InFolder&) = delete;
  InFolder& operator=(const InFolder&) = delete;

 private:
  fs::path previous_;
};

// True when the shell command exits 0.
bool ShellSucceeds(const std::string& command) { return std::system(command.c_str()) == 0; }

TEST(Record, ReplayGivesTheLiveRunsResultsByteForByte) {
  ScratchDir d;
  const fs::path scenario = WriteScenario(d.path());
  {
    RecordOptions ro;
    ro.scenario = scenario;
    ro.quiet = true;
    RunFolder folder(d / "rec");
    const auto r = RecordScenario(ro, folder);
    folder.Commit();
    EXPECT_EQ(r["frames"].get<int>(), 20);  // 2 s at 10 Hz
  }
  EXPECT_TRUE(fs::exists(d / "rec" / "frames.rlog"));
  EXPECT_TRUE(fs::exists(d / "rec" / "scenario.yaml"));
  auto run = [&](RunOptions o, const std::string& name) {
    o.quiet = true;
    RunFolder folder(d / name);
    RunLive(o, folder);
    folder.Commit();
  };
  RunOptions live;
  live.scenario = scenario;
  run(live, "live");
  RunOptions replay;
  replay.replay = d / "rec";
  run(replay, "replay");
  for (const char* f : {"frames.csv", "trajectory.txt", "groundtruth.txt", "experience_map.json",
                        "map_state.bin", "metrics.json", "frame_classes.csv", "scenario.yaml"}) {
    EXPECT_EQ(ReadFile(d / "live" / f), ReadFile(d / "replay" / f)) << f;
  }
  // Frames that cannot change in a replay are refused.
  replay.seed = 3;
  EXPECT_THROW(run(replay, "bad"), InputError);
  RunOptions missing;
  missing.replay = d / "nothing";
  EXPECT_THROW(run(missing, "bad2"), InputError);
}

TEST(Sweep, ParsesRangesAndListsIntoACartesianGrid) {
  const SweepParam td = ParseSweepParam("templates.default_threshold=0.02:0.05:0.01");
  EXPECT_EQ(td.field, "templates.default_threshold");
  EXPECT_EQ(td.values, (std::vector<std::string>{"0.02", "0.03", "0.04", "0.05"}));
  const SweepParam ex = ParseSweepParam("templates.expectation=true,false");
  EXPECT_EQ(ex.values, (std::vector<std::string>{"true", "false"}));
  const auto trials = SweepTrials({td, ex});
  ASSERT_EQ(trials.size(), 8u);
  EXPECT_EQ(trials[0].name, "000");
  EXPECT_EQ(trials[1].overrides[0], "templates.default_threshold=0.03");  // first varies fastest
  EXPECT_EQ(trials[4].group, "templates.expectation=false");
  EXPECT_EQ(trials[4].x, "0.02");
  for (const char* bad : {"templates.default_threshold", "=1", "a=1:2", "a=2:1:0.1", "a=0:1:0", "a=x:1:0.1", "a=1,,2"}) {
    EXPECT_THROW(ParseSweepParam(bad), InputError) << bad;
  }
}

TEST(Sweep, LocalTrialsAndEmittedJobsMergeToTheSameTable) {
  ScratchDir d;
  const fs::path scenario = WriteScenario(d.path());
  SweepOptions o;
  o.scenario = scenario;
  o.params = {ParseSweepParam("templates.default_threshold=0.03,0.06")};
  o.jobs = 2;
  o.quiet = true;
  const auto local = RunSweep(o, d / "local");
  EXPECT_EQ(local["trials"].get<int>(), 2);
  EXPECT_EQ(local["missing"].get<int>(), 0);
  for (const char* f : {"trials.csv", "sweep.json", "plan.json", "plots/sweep_precision_recall.png"}) {
    EXPECT_TRUE(fs::exists(d / "local" / f)) << f;
  }
  // Emitting writes the job list (one line per trial) and runs nothing; merging before the jobs
  // ran reports them missing.
  o.recording = d / "local" / "recording";
  o.emit = "slurm";
  RunSweep(o, d / "emitted");
  const std::string jobs = ReadFile(d / "emitted" / "jobs.txt");
  EXPECT_EQ(std::count(jobs.begin(), jobs.end(), '\n'), 2);
  EXPECT_NE(ReadFile(d / "emitted" / "sweep.slurm").find("#SBATCH --array=0-1"), std::string::npos);
  EXPECT_EQ(MergeSweep(d / "emitted", 0.99)["missing"].get<int>(), 2);
  // Emitted into a relative folder, the jobs and the merge still name absolute paths: Slurm and
  // GNU parallel start them from their own working directory.
  {
    InFolder in(d.path());
    const auto text = RunSweep(o, "relative")["text"].get<std::string>();
    EXPECT_NE(text.find("sweep --merge " + ShellQuote((d / "relative").string())), std::string::npos) << text;
  }
  const std::string relative_jobs = ReadFile(d / "relative" / "jobs.txt");
  EXPECT_NE(relative_jobs.find("--replay " + ShellQuote((d / "relative" / "recording").string()) + " "),
            std::string::npos)
      << relative_jobs;
  EXPECT_NE(relative_jobs.find("--out " + ShellQuote((d / "relative" / "trials" / "001").string()) + "\n"),
            std::string::npos)
      << relative_jobs;
  EXPECT_NE(ReadFile(d / "relative" / "sweep.slurm").find("#SBATCH --chdir=\"" + (d / "relative").string() + "\"\n"),
            std::string::npos);
  // A re-sweep of a folder's own recording keeps the recording; another sweep folder may not
  // hold the recording it reads.
  o.emit = "gnu-parallel";
  RunSweep(o, d / "local");
  EXPECT_TRUE(fs::exists(d / "local" / "recording" / "frames.rlog"));
  o.recording = d / "emitted" / "inner";
  fs::create_directories(o.recording);
  std::ofstream(o.recording / "scenario.yaml") << "x";
  EXPECT_THROW(RunSweep(o, d / "emitted"), InputError);
  EXPECT_TRUE(fs::exists(d / "emitted" / "jobs.txt"));
  o.recording = d / "local" / "recording";
  // A folder that is not a sweep's is never overwritten.
  fs::create_directories(d / "data");
  std::ofstream(d / "data" / "keep.txt") << "x";
  EXPECT_THROW(RunSweep(o, d / "data"), InputError);
  EXPECT_TRUE(fs::exists(d / "data" / "keep.txt"));
}

TEST(Export, WritesADatasetFromARecordingAndNamesBadSources) {
  ScratchDir d;
  const fs::path scenario = WriteScenario(d.path());
  {
    RecordOptions ro;
    ro.scenario = scenario;
    ro.quiet = true;
    RunFolder folder(d / "rec");
    RecordScenario(ro, folder);
    folder.Commit();
  }
  ExportCommandOptions e;
  e.source = d / "rec";
  e.format = "euroc";
  e.out = d / "euroc";
  e.quiet = true;
  const auto r = RunExport(e);
  EXPECT_EQ(r["frames"].get<int>(), 20);
  EXPECT_TRUE(fs::exists(d / "euroc" / "mav0" / "cam0" / "data.csv"));
  EXPECT_TRUE(fs::exists(d / "euroc" / "mav0" / "state_groundtruth_estimate0" / "data.csv"));
  e.format = "betamax";
  EXPECT_THROW(RunExport(e), InputError);
  e.format = "tum";
  e.source = d / "euroc";  // a folder, but not a recording
  EXPECT_THROW(RunExport(e), InputError);
}

// The array script as a real Slurm runs it (tests/slurm/ submits one to a real cluster): task N
// runs line N + 1 of jobs.txt, found by its absolute path from any working directory; an index
// past the list fails instead of running nothing.
TEST(Jobs, SlurmArrayTaskRunsItsOwnLineFromAnyFolder) {
  ScratchDir d;
  fs::create_directories(d / "sweep");
  fs::create_directories(d / "elsewhere");
  const std::string a = ShellQuote((d / "a.txt").string()), b = ShellQuote((d / "b.txt").string());
  std::string text;
  {
    InFolder in(d.path());
    text = EmitJobs("sweep", "sweep", {"echo first > " + a, "echo second > " + b}, "slurm", "echo merged");
  }
  const fs::path script = d / "sweep" / "sweep.slurm";
  EXPECT_NE(text.find("submit with `sbatch " + ShellQuote(script.string()) + "`, then run `echo merged`"),
            std::string::npos)
      << text;
  const std::string s = ReadFile(script);
  const std::string folder = (d / "sweep").string();
  const std::vector<std::string> lines = {"#SBATCH --array=0-1", "#SBATCH --chdir=\"" + folder + "\"",
                                          "#SBATCH --output=\"" + folder + "/slurm-%a.log\"",
                                          "# When every task is done: echo merged"};
  for (const auto& line : lines) EXPECT_NE(s.find("\n" + line + "\n"), std::string::npos) << line << " in\n" << s;
  // Task `index` as sbatch starts it, from another folder ("" : outside an array).
  auto task = [&](const std::string& index) {
    return ShellSucceeds("cd " + ShellQuote((d / "elsewhere").string()) + " && env -u SLURM_ARRAY_TASK_ID " +
                         (index.empty() ? "" : "SLURM_ARRAY_TASK_ID=" + index) + " bash " +
                         ShellQuote(script.string()) + " 2> /dev/null");
  };
  EXPECT_TRUE(task("1"));
  EXPECT_EQ(ReadFile(d / "b.txt"), "second\n");
  EXPECT_FALSE(fs::exists(d / "a.txt"));
  EXPECT_FALSE(task("2"));
  EXPECT_FALSE(task(""));
  EXPECT_THROW(EmitJobs(d / "sweep", "sweep", {}, "slurm", ""), InputError);
  EXPECT_THROW(EmitJobs(d / "sweep", "sweep", {"true"}, "pbs", ""), InputError);
  fs::create_directories(d / "a\"b");
  EXPECT_THROW(EmitJobs(d / "a\"b", "sweep", {"true"}, "slurm", ""), InputError);
  EXPECT_FALSE(fs::exists(d / "a\"b" / "jobs.txt"));
}

TEST(Batch, ScenariosTimesSeedsTimesVariantsBecomeDatasets) {
  ScratchDir d;
  WriteScenario(d.path());
  std::ofstream(d / "manifest.yaml") << "format: folder\n"
                                        "scenarios: [lab_tiny.yaml]\n"
                                        "seeds: [1, 2]\n"
                                        "variants:\n"
                                        "  clean: {}\n"
                                        "  drops: {events: [{kind: frame_fault, target: dropped, value: 0.5}]}\n";
  BatchOptions o;
  o.manifest = d / "manifest.yaml";
  o.emit = "gnu-parallel";
  const auto emitted = RunBatch(o, d / "jobs");
  EXPECT_EQ(emitted["datasets"].get<int>(), 4);
  const std::string jobs = ReadFile(d / "jobs" / "jobs.txt");
  EXPECT_EQ(std::count(jobs.begin(), jobs.end(), '\n'), 4);
  // Emitted into a relative folder, each export names its scenario and dataset absolutely.
  {
    InFolder in(d.path());
    RunBatch(o, "relative");
  }
  const std::string relative_jobs = ReadFile(d / "relative" / "jobs.txt");
  const fs::path scenario = d / "relative" / "scenarios" / "lab_tiny_s1_clean.yaml";
  const fs::path dataset = d / "relative" / "datasets" / "lab_tiny_s1_clean";
  EXPECT_NE(relative_jobs.find(" export " + ShellQuote(scenario.string()) + " --format folder --quiet --out " +
                               ShellQuote(dataset.string()) + "\n"),
            std::string::npos)
      << relative_jobs;
  // The derived scenario keeps the base's events and gains the variant's, with its seed.
  const std::string derived = ReadFile(d / "jobs" / "scenarios" / "lab_tiny_s2_drops.yaml");
  EXPECT_NE(derived.find("random_seed: 2"), std::string::npos);
  EXPECT_NE(derived.find("lights_off"), std::string::npos);
  EXPECT_NE(derived.find("dropped"), std::string::npos);
  // Run locally: one dataset per combination.
  o.emit.clear();
  o.quiet = true;
  o.jobs = 2;
  RunBatch(o, d / "local");
  for (const char* n : {"lab_tiny_s1_clean", "lab_tiny_s1_drops", "lab_tiny_s2_clean", "lab_tiny_s2_drops"}) {
    EXPECT_TRUE(fs::exists(d / "local" / "datasets" / n / "README.md")) << n;
  }
  // A bad variant is named with the manifest.
  std::ofstream(d / "bad.yaml") << "scenarios: [lab_tiny.yaml]\nvariants:\n  odd: {sensors: {frame_rate_hz: -3}}\n";
  o.manifest = d / "bad.yaml";
  try {
    RunBatch(o, d / "bad");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("variants.odd"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ratsim
