// run_import on the real 7-Scenes frames (skips when ../shared/data is absent).
#include "sensors/io/import_7scenes.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "apps/eval/run_summary.h"
#include "sensors/io/run_reader.h"
#include "test/sensors/test_run_fixture.h"

namespace tofslam {
namespace {

TEST(Import7Scenes, RealFramesBecomeARunOf700FramesAt30Hz) {
  const std::string src = std::string(TOFSLAM_SHARED_DATA) + "/7scenes_redkitchen_seq01";
  if (!std::filesystem::exists(src)) GTEST_SKIP() << "no 7-Scenes data at " << src;
  const std::string dst = testing::MakeTempDir("7scenes") + "/run";
  ASSERT_EQ(Import7Scenes(src, dst), 700u);
  const RunReader run = RunReader::Open(dst);
  const RunSummary s = SummarizeRun(run);
  ASSERT_GE(s.streams.size(), 2u);
  EXPECT_EQ(s.streams[0].name, "depth");
  EXPECT_EQ(s.streams[0].count, 700u);
  EXPECT_NEAR(s.streams[0].rate_hz, 30.0, 0.01);
  EXPECT_EQ(run.groundtruth().size(), 700u);
  // Path length computed independently from the pose files' translation column.
  double length = 0.0;
  Eigen::Vector3d prev = Eigen::Vector3d::Zero();
  for (int i = 0; i < 700; ++i) {
    char name[64];
    std::snprintf(name, sizeof(name), "/frame-%06d.pose.txt", i);
    std::ifstream in(src + name);
    double m[16];
    for (double& v : m) in >> v;
    const Eigen::Vector3d t(m[3], m[7], m[11]);
    if (i > 0) length += (t - prev).norm();
    prev = t;
  }
  EXPECT_NEAR(s.groundtruth_path_length_m, length, 1e-5);
  EXPECT_GT(length, 5.0);
  EXPECT_DOUBLE_EQ(run.config().tof.intrinsics.fx_px, 585.0);
  const DepthFrame f = run.LoadDepthFrame(0);
  for (uint16_t v : f.depth.data) ASSERT_NE(v, 65535);  // invalid marker mapped to 0
  EXPECT_EQ(run.LoadColor(0).image.width, 640);
  std::filesystem::remove_all(std::filesystem::path(dst).parent_path());
}

}  // namespace
}  // namespace tofslam
