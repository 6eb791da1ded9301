// StagingDir: a run directory appears whole or not at all; what may be replaced; orphans of
// killed writers go.
#include "sensors/io/staging_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>

#include "test/sensors/test_run_fixture.h"

namespace tofslam {
namespace {

namespace fs = std::filesystem;
using testing::ReadAll;
using testing::WriteAll;

TEST(StagingDir, NothingAppearsUntilCommit) {
  const std::string dst = testing::MakeTempDir("staging") + "/run";
  std::string staged;
  {
    StagingDir s(dst, StagingDir::Existing::kRefuse);
    staged = s.path();
    fs::create_directories(s.path());
    WriteAll(s.path() + "/run.yaml", "name: x\n");
    EXPECT_FALSE(fs::exists(dst));
  }  // not committed: an error or exception before Commit leaves nothing
  EXPECT_FALSE(fs::exists(dst));
  EXPECT_FALSE(fs::exists(staged));
  StagingDir s(dst + "/", StagingDir::Existing::kRefuse);  // a trailing slash names the same folder
  EXPECT_EQ(s.path().rfind(dst + ".partial-", 0), 0u) << s.path();
  fs::create_directories(s.path());
  WriteAll(s.path() + "/run.yaml", "name: x\n");
  s.Commit();
  EXPECT_EQ(ReadAll(dst + "/run.yaml"), "name: x\n");
  EXPECT_FALSE(fs::exists(s.path()));
}

TEST(StagingDir, ReplacesOnlyAnEarlierRun) {
  const std::string base = testing::MakeTempDir("staging");
  const std::string run = base + "/run", other = base + "/other";
  fs::create_directories(run);
  WriteAll(run + "/run.yaml", "name: old\n");
  WriteAll(run + "/stale.txt", "x");
  fs::create_directories(other);
  WriteAll(other + "/notes.txt", "keep me");
  EXPECT_THROW(StagingDir(run, StagingDir::Existing::kRefuse), std::runtime_error);
  EXPECT_THROW(StagingDir(other, StagingDir::Existing::kReplaceRun), std::runtime_error);
  EXPECT_EQ(ReadAll(other + "/notes.txt"), "keep me");
  StagingDir s(run, StagingDir::Existing::kReplaceRun);
  fs::create_directories(s.path());
  WriteAll(s.path() + "/run.yaml", "name: new\n");
  EXPECT_EQ(ReadAll(run + "/run.yaml"), "name: old\n");  // the earlier run until the commit
  s.Commit();
  EXPECT_EQ(ReadAll(run + "/run.yaml"), "name: new\n");
  EXPECT_FALSE(fs::exists(run + "/stale.txt"));
  for (const auto& e : fs::directory_iterator(base)) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "run" || name == "other") << "left behind: " << name;
  }
}

TEST(StagingDir, RemovesPartialFoldersOfProcessesThatAreGone) {
  const std::string base = testing::MakeTempDir("staging");
  const std::string dead = base + "/run.partial-999999999";  // above any pid_max
  const std::string alive = base + "/run.partial-" + std::to_string(::getpid());
  fs::create_directories(dead);
  fs::create_directories(base + "/run.partial-12ab");  // not a writer's name: kept
  StagingDir s(base + "/run", StagingDir::Existing::kRefuse);
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(base + "/run.partial-12ab"));
  EXPECT_EQ(s.path(), alive);
}

}  // namespace
}  // namespace tofslam
