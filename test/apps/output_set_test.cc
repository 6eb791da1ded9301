// OutputSet: a new set removes the files the earlier set listed and it does not write again,
// and leaves files that are not tofslam's alone.
#include "apps/pipeline/output_set.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sensors/atomic_file.h"
#include "test/temp_dir.h"

namespace tofslam::pipeline {
namespace {

namespace fs = std::filesystem;

TEST(OutputSet, FilesTheEarlierSetListedAndTheNewOneLacksGo) {
  const std::string out = testing::MakeTempDir("output-set");
  std::ofstream(out + "/notes.txt") << "the user's own file\n";
  {
    OutputSet set(out);
    WriteFileAtomic(set.Path("trajectory.tum"), "# one\n");
    WriteFileAtomic(set.Path("custom_extra.json"), "{}\n");  // not a name older sets used
    const nlohmann::json report = set.Commit({{"run", "first"}});
    EXPECT_EQ(report["output_files"].size(), 3u);
  }
  EXPECT_TRUE(fs::exists(out + "/custom_extra.json"));
  {
    OutputSet set(out);
    WriteFileAtomic(set.Path("trajectory.tum"), "# two\n");
    set.Commit({{"run", "second"}});
  }
  EXPECT_FALSE(fs::exists(out + "/custom_extra.json"));
  EXPECT_TRUE(fs::exists(out + "/trajectory.tum"));
  EXPECT_TRUE(fs::exists(out + "/report.json"));
  EXPECT_TRUE(fs::exists(out + "/notes.txt"));
}

}  // namespace
}  // namespace tofslam::pipeline
