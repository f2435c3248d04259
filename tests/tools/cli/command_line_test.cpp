// The ratsim executable as a user meets it: exit codes and one-line errors.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>

#include "test_util.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string err;
};

Result RunRatsim(const std::string& args, const testing::ScratchDir& d) {
  const std::string err_file = (d / "stderr.txt").string();
  const std::string cmd = std::string(RATSIM_EXE) + " " + args + " > /dev/null 2> " + err_file;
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

}  // namespace
}  // namespace ratsim
