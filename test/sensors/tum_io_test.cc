#include "sensors/io/tum_io.h"

#include <gtest/gtest.h>

#include <random>

#include "sensors/geometry.h"
#include "sensors/input_error.h"
#include "test_run_fixture.h"

namespace tofslam {
namespace {

TEST(TumIo, LineRoundTripKeepsPoseToMicrometres) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int i = 0; i < 100; ++i) {
    Vector6d xi;
    for (int k = 0; k < 6; ++k) xi[k] = u(rng);
    xi.tail<3>() *= 0.9;
    const Eigen::Isometry3d T = ExpSE3(xi);
    const double stamp = 1305031102.175304 + i;
    const StampedPose p = ParseTumLine(FormatTumLine(stamp, T));
    EXPECT_NEAR(p.stamp, stamp, 1e-6);
    EXPECT_LT((p.pose.translation() - T.translation()).norm(), 1e-8);
    EXPECT_LT(RotationAngle(p.pose.inverse() * T), 1e-8);
  }
}

TEST(TumIo, ParsesTumOrderTxTyTzQxQyQzQw) {
  const StampedPose p = ParseTumLine("1.5 1 2 3 0 0 0.7071067811865476 0.7071067811865476");
  EXPECT_DOUBLE_EQ(p.stamp, 1.5);
  EXPECT_NEAR((p.pose.translation() - Eigen::Vector3d(1, 2, 3)).norm(), 0, 1e-12);
  EXPECT_NEAR(YawOf(p.pose), M_PI / 2, 1e-12);
}

void ExpectError(const std::string& line, const std::string& needle) {
  try {
    ParseTumLine(line, "traj.txt", 7);
    FAIL() << "no error for: " << line;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("traj.txt:7:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(TumIo, BadLinesNameFileLineAndField) {
  ExpectError("1 2 3", "found 3 fields");
  ExpectError("1 2 3 4 0 0 0 x", "field qw: 'x' is not a number");
  ExpectError("1 2 nan 4 0 0 0 1", "field ty");
  ExpectError("1 2 3 4 0 0 0 2", "norm 2.000000");
  ExpectError("1 2 3 4 nan 0 0 1", "field qx");
}

TEST(TumIo, FileWithBackwardsStampIsRejected) {
  const std::string dir = testing::MakeTempDir("tum");
  const std::string path = dir + "/t.txt";
  testing::WriteAll(path, "# c\n1.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 0 1\n1.5 0 0 0 0 0 0 1\n");
  try {
    ReadTumFile(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.txt:4: stamp 1.500000 does not increase"),
              std::string::npos)
        << e.what();
  }
}

TEST(TumIo, FileRoundTrip) {
  const std::string dir = testing::MakeTempDir("tum");
  std::vector<StampedPose> poses;
  for (int i = 0; i < 5; ++i) poses.push_back({i * 0.5, Se2ToSe3(i, -i, 0.1 * i)});
  WriteTumFile(dir + "/a.tum", poses, "test");
  const auto back = ReadTumFile(dir + "/a.tum");
  ASSERT_EQ(back.size(), poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_NEAR(back[i].stamp, poses[i].stamp, 1e-9);
    EXPECT_LT((back[i].pose.matrix() - poses[i].pose.matrix()).norm(), 1e-8);
  }
}

}  // namespace
}  // namespace tofslam
