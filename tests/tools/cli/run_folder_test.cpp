#include "common/run_folder.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include "common/errors.h"
#include "test_util.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;

using testing::ReadFile;
using testing::ScratchDir;
using testing::WriteFile;

TEST(RunFolder, CommitMovesFilesIntoPlace) {
  ScratchDir d;
  {
    RunFolder f(d / "run");
    WriteTextFile(f / "summary.json", "{}");
    EXPECT_FALSE(fs::exists(d / "run"));  // nothing visible before commit
    f.Commit();
  }
  EXPECT_EQ(ReadFile(d / "run" / "summary.json"), "{}");
  // Only the run folder is left: no temporary folders beside it.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(d.path())) (void)e, ++entries;
  EXPECT_EQ(entries, 1);
}

TEST(RunFolder, FailureLeavesEarlierRunUntouched) {
  ScratchDir d;
  {
    RunFolder f(d / "run");
    WriteTextFile(f / "summary.json", "old");
    f.Commit();
  }
  {
    RunFolder f(d / "run");
    WriteTextFile(f / "summary.json", "new, but the run fails before Commit");
  }
  EXPECT_EQ(ReadFile(d / "run" / "summary.json"), "old");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(d.path())) (void)e, ++entries;
  EXPECT_EQ(entries, 1);
}

TEST(RunFolder, ReplacesEarlierRun) {
  ScratchDir d;
  for (const char* text : {"first", "second"}) {
    RunFolder f(d / "run");
    WriteTextFile(f / "summary.json", text);
    f.Commit();
  }
  EXPECT_EQ(ReadFile(d / "run" / "summary.json"), "second");
}

TEST(RunFolder, RefusesFolderThatIsNotARun) {
  ScratchDir d;
  fs::create_directories(d / "data");
  WriteFile(d / "data" / "precious.txt", "keep me");
  EXPECT_THROW(RunFolder(d / "data"), InputError);
  EXPECT_EQ(ReadFile(d / "data" / "precious.txt"), "keep me");
  WriteFile(d / "file", "x");
  EXPECT_THROW(RunFolder(d / "file"), InputError);
}

TEST(RunFolder, MarksItsKindAndRefusesAnother) {
  ScratchDir d;
  {
    RunFolder f(d / "rec", FolderKind::kRecording);
    f.Commit();
  }
  // The committed folder does not depend on the process that wrote it (same bytes every run).
  EXPECT_FALSE(fs::exists(d / "rec" / ".ratsim-writer"));
  EXPECT_EQ(ReadFile(d / "rec" / ".ratsim-recording").find("pid"), std::string::npos);
  EXPECT_EQ(MarkedKind(d / "rec"), FolderKind::kRecording);
  EXPECT_THROW(RunFolder(d / "rec", FolderKind::kRun), InputError);
  EXPECT_THROW(RunFolder(d / "rec", FolderKind::kDataset), InputError);
  EXPECT_NO_THROW(RunFolder(d / "rec", FolderKind::kRecording));
  EXPECT_NO_THROW(RunFolder(d / "rec", FolderKind::kRun, {{}, /*force=*/true}));
}

TEST(RunFolder, RefusesToReplaceItsInput) {
  ScratchDir d;
  {
    RunFolder f(d / "run");
    f.Commit();
  }
  WriteFile(d / "run" / "input" / "a.png", "x");
  for (const fs::path& input : {d / "run", d / "run" / "input" / "a.png", d / "run" / "input" / ".." / "input"}) {
    EXPECT_THROW(RunFolder(d / "run", FolderKind::kRun, {{input}, true}), InputError) << input;
  }
  // A symlink into the folder is the folder too.
  fs::create_directory_symlink(d / "run", d / "link");
  EXPECT_THROW(RunFolder(d / "run", FolderKind::kRun, {{d / "link" / "input"}}), InputError);
  EXPECT_THROW(CheckOutputFolder("", FolderKind::kRun, {}), InputError);
  // Another folder beside it, or a parent of the target, is fine.
  EXPECT_NO_THROW(RunFolder(d / "run", FolderKind::kRun, {{d / "other", d.path()}}));
}

// What a killed ratsim left beside its target: a temporary folder of a dead process goes, a live
// process's stays, and a target moved aside by a commit that died half-way comes back.
TEST(RunFolder, CleansStaleTemporariesOfDeadProcesses) {
  ScratchDir d;
  const std::string dead = "2147483646";  // above any pid_max: no such process
  const std::string host = [] {
    char name[256] = {};
    gethostname(name, sizeof(name) - 1);
    return std::string(name);
  }();
  fs::create_directories(d / (".run.partial-" + dead));
  WriteFile(d / (".run.partial-" + dead) / ".ratsim-writer", "host=" + host + "\npid=" + dead + "\n");
  fs::create_directories(d / ".run.partial-1");  // pid 1 is alive
  WriteFile(d / ".run.partial-1" / ".ratsim-writer", "host=" + host + "\npid=1\n");
  fs::create_directories(d / (".run.partial-" + dead + "x"));  // another host's
  WriteFile(d / (".run.partial-" + dead + "x") / ".ratsim-writer", "host=elsewhere\npid=" + dead + "\n");
  fs::create_directories(d / (".run.old-" + dead));
  WriteFile(d / (".run.old-" + dead) / "summary.json", "the earlier run");
  fs::create_directories(d / ".other.partial-7");  // another target's: never touched

  EXPECT_EQ(CleanStaleTemporaries(d / "run"), 2);
  EXPECT_FALSE(fs::exists(d / (".run.partial-" + dead)));
  EXPECT_TRUE(fs::exists(d / ".run.partial-1"));
  EXPECT_TRUE(fs::exists(d / (".run.partial-" + dead + "x")));
  EXPECT_EQ(ReadFile(d / "run" / "summary.json"), "the earlier run");
  EXPECT_TRUE(fs::exists(d / ".other.partial-7"));
}

}  // namespace
}  // namespace ratsim
