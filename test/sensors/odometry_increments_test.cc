// odometry_increments.txt: reported odometry poses written as increments read back as the same
// poses (1e-9) and variances, merged into the run's events; bad lines name file, line and field.
#include "sensors/io/odometry_increments.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "sensors/input_error.h"
#include "sensors/io/run_reader.h"
#include "sensors/io/run_writer.h"
#include "test_run_fixture.h"

namespace tofslam {
namespace {

namespace fs = std::filesystem;

// A run with depth frames and a curving odometry (no wheels section, no ticks).
std::string WriteOdometryRun(const std::string& name, std::vector<OdometryPoseSample>* poses) {
  const std::string dir = testing::MakeTempDir(name);
  RunConfig config = testing::SmallConfig();
  config.has_wheels = false;
  RunWriter w(dir, config);
  for (int i = 0; i < 50; ++i) {
    OdometryPoseSample s;
    s.stamp = 100.0 + 0.02 * i;
    s.T_odom_base = Se2ToSe3(3.0 + 0.01 * i, -2.0 + 0.0001 * i * i, 0.3 + 0.02 * i);
    s.T_odom_base.translation().z() = 1e-3 * std::sin(i);
    if (i % 2) s.increment_covariance.diagonal() << 1e-6, 2e-6, 3e-6, 4e-6, 5e-6, 6e-6;
    w.AddOdometryPose(s);
    poses->push_back(s);
    if (i % 10 == 5) {
      DepthFrame f;
      f.stamp = s.stamp;
      f.depth = ImageU16(8, 6, 1000);
      w.AddDepth(f);
    }
  }
  w.Close();
  return dir;
}

TEST(OdometryIncrements, RoundTripThroughARun) {
  std::vector<OdometryPoseSample> want;
  const RunReader run = RunReader::Open(WriteOdometryRun("odom_round_trip", &want));
  ASSERT_EQ(run.odometry_poses().size(), want.size());
  EXPECT_TRUE(run.config().has_odometry_increments);
  for (size_t i = 0; i < want.size(); ++i) {
    const OdometryPoseSample& got = run.odometry_poses()[i];
    EXPECT_NEAR(got.stamp, want[i].stamp, 1e-9);
    EXPECT_LT((got.T_odom_base.matrix() - want[i].T_odom_base.matrix()).norm(), 1e-9) << i;
    EXPECT_LT((got.increment_covariance - want[i].increment_covariance).norm(), 1e-18) << i;
  }
  size_t odometry_events = 0;
  for (const RunEvent& e : run.events()) odometry_events += e.type == EventType::kOdometryPose;
  EXPECT_EQ(odometry_events, want.size());
  // At equal stamps the odometry comes before the depth frame it reaches.
  for (size_t i = 1; i < run.events().size(); ++i) {
    const RunEvent &a = run.events()[i - 1], &b = run.events()[i];
    if (a.stamp == b.stamp) {
      EXPECT_EQ(a.type, EventType::kOdometryPose);
    }
  }
}

void ExpectBadLine(const std::string& line, const std::vector<std::string>& needles) {
  const std::string dir = testing::MakeTempDir("odom_bad");
  const std::string path = dir + "/odometry_increments.txt";
  testing::WriteAll(path, "# header\n1.0 0 0 0 0 0 0 1\n" + line + "\n");
  try {
    ReadOdometryIncrements(path);
    FAIL() << "accepted: " << line;
  } catch (const InputError& e) {
    for (const std::string& n : needles) {
      EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what() << " lacks " << n;
    }
  }
}

TEST(OdometryIncrements, BadLinesNameFileLineAndField) {
  ExpectBadLine("2.0 0.1 0 0 0 0 0", {"odometry_increments.txt:3:", "found 7 fields"});
  ExpectBadLine("2.0 0.1 0 nan 0 0 0 1", {"odometry_increments.txt:3:", "dz", "not finite"});
  ExpectBadLine("2.0 0.1 0 0 0 0 0.5 1", {":3:", "norm"});
  ExpectBadLine("0.5 0.1 0 0 0 0 0 1", {":3:", "does not increase"});
  ExpectBadLine("2.0 0.1 0 0 0 0 0 1 1e-4 1e-4 1e-4 1e-4 1e-4 -1", {":3:", "var_yaw"});
  ExpectBadLine("2.0 0.1 0 0 0 0 0 1 1e-4 1e-4", {":3:", "found 10 fields"});
  const std::string dir = testing::MakeTempDir("odom_empty");
  testing::WriteAll(dir + "/odometry_increments.txt", "# nothing\n");
  EXPECT_THROW(ReadOdometryIncrements(dir + "/odometry_increments.txt"), InputError);
}

}  // namespace
}  // namespace tofslam
