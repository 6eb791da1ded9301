// The initial pose from the ground truth (slam_offline and slam_live replays share it): the
// ground truth interpolated at the first depth frame, in the base frame.
#include "apps/pipeline/initial_pose.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sensors/geometry.h"

namespace tofslam::pipeline {
namespace {

std::vector<StampedPose> TwoPoses() {
  return {{10.0, Se2ToSe3(0.0, 0.0, 0.0)}, {11.0, Se2ToSe3(1.0, 0.0, 0.2)}};
}

TEST(InitialPose, InterpolatedAtTheFirstDepthFrameNotTheFirstPose) {
  RunConfig run;
  run.groundtruth_frame = GroundTruthFrame::kBase;
  const auto T = InitialPoseFromGroundTruth(TwoPoses(), run, 10.5);
  ASSERT_TRUE(T.has_value());
  EXPECT_NEAR(T->translation().x(), 0.5, 1e-9);
  EXPECT_NEAR(std::atan2(T->linear()(1, 0), T->linear()(0, 0)), 0.1, 1e-9);
}

TEST(InitialPose, CameraGroundTruthIsMovedToTheBase) {
  RunConfig run;
  run.groundtruth_frame = GroundTruthFrame::kCamera;
  run.T_base_cam = Se2ToSe3(0.3, 0.1, 0.5);
  const auto T = InitialPoseFromGroundTruth(TwoPoses(), run, 10.0);
  ASSERT_TRUE(T.has_value());
  // T_world_cam = T_world_base T_base_cam at the first pose (identity).
  EXPECT_LT(((*T * run.T_base_cam).matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-9);
}

TEST(InitialPose, NoneOutsideTheGroundTruth) {
  RunConfig run;
  EXPECT_FALSE(InitialPoseFromGroundTruth(TwoPoses(), run, 9.9).has_value());
  EXPECT_FALSE(InitialPoseFromGroundTruth(TwoPoses(), run, 11.1).has_value());
  EXPECT_TRUE(InitialPoseFromGroundTruth(TwoPoses(), run, 11.04).has_value());
  EXPECT_FALSE(InitialPoseFromGroundTruth({}, run, 10.0).has_value());
}

}  // namespace
}  // namespace tofslam::pipeline
