// The ratsim executable as a user meets it: exit codes and one-line errors.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "test_util.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string err;
};

// `shell_prefix` runs first in the same shell (e.g. a ulimit).
Result RunRatsim(const std::string& args, const testing::ScratchDir& d, const std::string& shell_prefix = "") {
  const std::string err_file = (d / "stderr.txt").string();
  const std::string cmd = shell_prefix + std::string(RATSIM_EXE) + " " + args + " > /dev/null 2> " + err_file;
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, testing::ReadFile(err_file)};
}

TEST(CommandLine, HelpExitsZero) {
  testing::ScratchDir d;
  EXPECT_EQ(RunRatsim("--help", d).code, 0);
  EXPECT_EQ(RunRatsim("replay --help", d).code, 0);
  EXPECT_EQ(RunRatsim("sample --help", d).code, 0);
  EXPECT_EQ(RunRatsim("params --preset road", d).code, 0);
}

TEST(CommandLine, BadInputExitsTwoWithOneLine) {
  testing::ScratchDir d;
  const auto missing = RunRatsim("replay " + (d / "nope").string() + " --out " + (d / "run").string(), d);
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("nope: no such file or folder"), std::string::npos) << missing.err;
  EXPECT_EQ(std::count(missing.err.begin(), missing.err.end(), '\n'), 1) << missing.err;
  EXPECT_FALSE(fs::exists(d / "run"));

  EXPECT_EQ(RunRatsim("replay", d).code, 2);                       // no --out
  EXPECT_EQ(RunRatsim("params --preset bogus", d).code, 2);
  EXPECT_EQ(RunRatsim("no-such-command", d).code, 2);
  testing::WriteSlidingSequence(d / "img", 3, 3);
  const auto bad_set = RunRatsim("replay " + (d / "img").string() + " --out " +
                                     (d / "run").string() + " --set templates.default_threshold=-1",
                                 d);
  EXPECT_EQ(bad_set.code, 2);
  EXPECT_NE(bad_set.err.find("templates.default_threshold"), std::string::npos) << bad_set.err;
}

// `run --system`: an unknown system, a baseline parameter without the baseline, and a misspelt
// one are bad input, rejected before anything is simulated, and leave no run folder.
TEST(CommandLine, SystemAndItsParametersAreChecked) {
  testing::ScratchDir d;
  const std::string run = "run --world lab --duration 1 --quiet --out " + (d / "run").string();
  const auto unknown = RunRatsim(run + " --system nope", d);
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.err.find("--system"), std::string::npos) << unknown.err;
  const auto without = RunRatsim(run + " --set seqslam.sequence_length=5", d);
  EXPECT_EQ(without.code, 2);
  EXPECT_NE(without.err.find("only with --system seqslam"), std::string::npos) << without.err;
  const auto misspelt = RunRatsim(run + " --system seqslam --set seqslam.sequence_lenght=5", d);
  EXPECT_EQ(misspelt.code, 2);
  EXPECT_NE(misspelt.err.find("seqslam.sequence_lenght"), std::string::npos) << misspelt.err;
  EXPECT_EQ(std::count(misspelt.err.begin(), misspelt.err.end(), '\n'), 1) << misspelt.err;
  const auto out_of_range = RunRatsim(run + " --system seqslam --set seqslam.sequence_length=0", d);
  EXPECT_EQ(out_of_range.code, 2);
  EXPECT_NE(out_of_range.err.find("sequence_length"), std::string::npos) << out_of_range.err;
  EXPECT_FALSE(fs::exists(d / "run"));
}

// CLI11's own errors come out as ratsim's one line, naming the subcommand; so does an empty --out.
TEST(CommandLine, ParseErrorsAreOneLineExitTwo) {
  testing::ScratchDir d;
  for (const std::string args : {"replay --no-such-flag x --out y", "no-such-command", "run --seed abc --out y",
                                 "render park --top-view-px 5 --out y"}) {
    const Result r = RunRatsim(args, d);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("ratsim", 0), 0u) << r.err;
  }
  testing::WriteSlidingSequence(d / "img", 3, 3);
  const Result empty = RunRatsim("replay " + (d / "img").string() + " --out ''", d);
  EXPECT_EQ(empty.code, 2) << empty.err;
  EXPECT_NE(empty.err.find("--out: empty path"), std::string::npos) << empty.err;
}

// A fake ratsim folder of a kind: its marker and one file that must survive.
void FakeFolder(const fs::path& dir, const std::string& marker) {
  fs::create_directories(dir);
  testing::WriteFile(dir / marker, "written by ratsim\n");
  testing::WriteFile(dir / "precious.txt", "keep me");
}

// --out never replaces a folder of another kind, nor one that is or holds the command's input.
TEST(CommandLine, OutNeverDestroysInputOrAnotherKind) {
  testing::ScratchDir d;
  const std::string rec = (d / "rec").string(), run = (d / "run").string();
  FakeFolder(rec, ".ratsim-recording");
  FakeFolder(run, ".ratsim-run");

  // The recording is the input: refused even with --force.
  for (const char* force : {"", " --force"}) {
    const Result r = RunRatsim("run --replay " + rec + " --out " + rec + force, d);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("is this command's input"), std::string::npos) << r.err;
    EXPECT_EQ(testing::ReadFile(d / "rec" / "precious.txt"), "keep me");
  }
  // A run folder is not a dataset: refused unless --force.
  const Result kind = RunRatsim("export " + rec + " --format folder --out " + run, d);
  EXPECT_EQ(kind.code, 2) << kind.err;
  EXPECT_NE(kind.err.find("holds a ratsim run folder, not a dataset"), std::string::npos) << kind.err;
  EXPECT_NE(kind.err.find("--force"), std::string::npos) << kind.err;
  EXPECT_EQ(testing::ReadFile(d / "run" / "precious.txt"), "keep me");
  // A recording is not a run folder either.
  testing::WriteSlidingSequence(d / "img", 3, 3);
  const Result over_rec = RunRatsim("replay " + (d / "img").string() + " --out " + rec, d);
  EXPECT_EQ(over_rec.code, 2) << over_rec.err;
  EXPECT_NE(over_rec.err.find("holds a ratsim recording, not a run folder"), std::string::npos) << over_rec.err;

  // The input lies inside the folder --out would replace (replay --demo wrote it there).
  FakeFolder(d / "demo", ".ratsim-run");
  testing::WriteSlidingSequence(d / "demo" / "input" / "images", 3, 3);
  for (const char* force : {"", " --force"}) {
    const Result r = RunRatsim("replay " + (d / "demo" / "input" / "images").string() + " --out " +
                                   (d / "demo").string() + force, d);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("contains this command's input"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::exists(d / "demo" / "input" / "images" / "000002.png"));
  }
  // So do --params, --odometry and --load-state files.
  testing::WriteFile(d / "run" / "params.json", "{}");
  const Result params = RunRatsim("replay " + (d / "img").string() + " --params " +
                                      (d / "run" / "params.json").string() + " --out " + run, d);
  EXPECT_EQ(params.code, 2) << params.err;
  EXPECT_NE(params.err.find("contains this command's input"), std::string::npos) << params.err;

  // --force replaces a ratsim folder of another kind; a folder ratsim did not write never.
  const Result forced = RunRatsim("replay " + (d / "img").string() + " --out " + rec + " --force", d);
  EXPECT_EQ(forced.code, 0) << forced.err;
  EXPECT_FALSE(fs::exists(d / "rec" / "precious.txt"));
  EXPECT_TRUE(fs::exists(d / "rec" / ".ratsim-run"));
  fs::create_directories(d / "mine");
  testing::WriteFile(d / "mine" / "notes.txt", "mine");
  const Result foreign = RunRatsim("replay " + (d / "img").string() + " --out " + (d / "mine").string() + " --force", d);
  EXPECT_EQ(foreign.code, 2) << foreign.err;
  EXPECT_EQ(testing::ReadFile(d / "mine" / "notes.txt"), "mine");
}

// A damaged map_state.bin is a one-line error with exit 2, never a silently different map.
TEST(CommandLine, DamagedMapStateIsRejected) {
  testing::ScratchDir d;
  testing::WriteSlidingSequence(d / "img", 30, 15);
  ASSERT_EQ(RunRatsim("replay " + (d / "img").string() + " --quiet --out " + (d / "a").string(), d).code, 0);
  std::string state = testing::ReadFile(d / "a" / "map_state.bin");
  ASSERT_GT(state.size(), 1000u);
  for (size_t at : {size_t{20}, state.size() / 3, state.size() / 2, state.size() - 10}) {
    std::string damaged = state;
    damaged[at] = static_cast<char>(damaged[at] ^ 0x01);
    testing::WriteFile(d / "damaged.bin", damaged);
    const Result r = RunRatsim("replay " + (d / "img").string() + " --load-state " + (d / "damaged.bin").string() +
                                   " --quiet --out " + (d / "b").string(), d);
    EXPECT_EQ(r.code, 2) << "byte " << at << ": " << r.err;
    EXPECT_NE(r.err.find("damaged.bin: map state"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(d / "b"));
  }
}

// A write that fails (here: a file-size limit, as a full disk would) fails the command with exit 1;
// no folder is moved into place and the earlier one is untouched.
TEST(CommandLine, FailedWriteLeavesNoFolderAndKeepsTheEarlierOne) {
  testing::ScratchDir d;
  testing::WriteSlidingSequence(d / "img", 40, 20);
  const std::string replay = "replay " + (d / "img").string() + " --quiet --out " + (d / "run").string();
  ASSERT_EQ(RunRatsim(replay, d).code, 0);
  // report.html embeds the figures: it is the largest file, so a limit below it fails only the report.
  uintmax_t report = fs::file_size(d / "run" / "report.html"), others = 0;
  for (const auto& e : fs::recursive_directory_iterator(d / "run")) {
    if (e.is_regular_file() && e.path().filename() != "report.html") others = std::max(others, e.file_size());
  }
  ASSERT_GT(report, others + 4096);
  testing::WriteFile(d / "run" / "earlier.txt", "from the earlier run");
  const uintmax_t limit_bytes = (report + others) / 2;
  // The limit in 512-byte blocks, as POSIX sh's ulimit -f takes it; SIGXFSZ ignored, so the write
  // fails with EFBIG instead of killing the process.
  const Result r = RunRatsim(replay, d, "trap '' XFSZ; ulimit -f " + std::to_string(limit_bytes / 512) + "; ");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("report.html"), std::string::npos) << r.err;
  EXPECT_EQ(testing::ReadFile(d / "run" / "earlier.txt"), "from the earlier run");
  for (const auto& e : fs::directory_iterator(d.path())) {
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
  }
}

// SIGTERM (timeout, Slurm, systemd) ends a run as Ctrl-C does: after the current frame, with the
// complete, marked folder written and exit code 143.
TEST(CommandLine, SigtermWritesTheRunAndExits143) {
  testing::ScratchDir d;
  testing::WriteSlidingSequence(d / "img", 1500, 50, 160, 120);
  const fs::path run = d / "run";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    freopen("/dev/null", "w", stdout);
    freopen((d / "stderr.txt").c_str(), "w", stderr);
    execl(RATSIM_EXE, RATSIM_EXE, "replay", (d / "img").c_str(), "--quiet", "--out", run.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until frames are being written into the temporary folder, then send SIGTERM.
  const fs::path partial = d / (".run.partial-" + std::to_string(pid));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  std::error_code ec;
  while (std::chrono::steady_clock::now() < deadline &&
         !(fs::exists(partial / "frames.csv", ec) && fs::file_size(partial / "frames.csv", ec) > 0)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << testing::ReadFile(d / "stderr.txt");
  EXPECT_EQ(WEXITSTATUS(status), 143) << testing::ReadFile(d / "stderr.txt");
  EXPECT_TRUE(fs::exists(run / ".ratsim-run"));
  EXPECT_TRUE(fs::exists(run / "report.html"));
  const std::string summary = testing::ReadFile(run / "summary.json");
  EXPECT_NE(summary.find("\"interrupted\": true"), std::string::npos);
  EXPECT_FALSE(fs::exists(partial));
}

// --profile: one profile.csv row per frame with time and memory, the map's bytes in timing.json,
// and the figure; without it none of these exist (timing is kept out of reproducible files).
TEST(CommandLine, ProfileWritesTimeAndMemoryPerFrame) {
  testing::ScratchDir d;
  testing::WriteSlidingSequence(d / "img", 25, 10);
  ASSERT_EQ(RunRatsim("replay " + (d / "img").string() + " --profile --quiet --out " + (d / "p").string(), d).code, 0);
  const std::string csv = testing::ReadFile(d / "p" / "profile.csv");
  EXPECT_EQ(csv.rfind("frame,wall_ms,rss_mb,templates,experiences,links,cpu_ms,sim_cpu_ms,slam_cpu_ms,", 0), 0u)
      << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 26);
  const std::string timing = testing::ReadFile(d / "p" / "timing.json");
  for (const char* key : {"peak_rss_mb", "bytes_per_template", "bytes_per_experience"}) {
    EXPECT_NE(timing.find(key), std::string::npos) << key << " in " << timing;
  }
  EXPECT_TRUE(fs::exists(d / "p" / "plots" / "profile.png"));
  ASSERT_EQ(RunRatsim("replay " + (d / "img").string() + " --quiet --out " + (d / "q").string(), d).code, 0);
  EXPECT_FALSE(fs::exists(d / "q" / "profile.csv"));
  EXPECT_FALSE(fs::exists(d / "q" / "plots" / "profile.png"));
}

}  // namespace
}  // namespace ratsim
