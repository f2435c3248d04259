#include "cli/run_folder.h"

#include <gtest/gtest.h>

#include "cli/errors.h"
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

}  // namespace
}  // namespace ratsim
