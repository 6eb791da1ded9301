// Loop-closure detection on seeded synthetic 64x48 corridor views: a revisit found from a drifted
// prediction is verified to the true relative pose; a view of another place is not a candidate or
// fails verification; records stay compact; bad configuration values name their field.
#include "frontend/loop_closure_detector.h"

#include <gtest/gtest.h>

#include <map>

#include "frontend/depth_to_cloud.h"
#include "icp_synthetic_scene.h"
#include "sensors/geometry.h"

namespace tofslam::frontend {
namespace {

// Camera looking at the left wall of the synthetic corridor from base pose (x, y, yaw): optical z
// along base +y (left), x along base -x, y down, 0.5 m high and pitched 20 deg down so that the
// floor is in view (the wall and its cabinets alone leave the height unconstrained).
Eigen::Isometry3d BaseToCamera() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = Eigen::Vector3d(-1, 0, 0);
  T.linear().col(1) = Eigen::Vector3d(0, 0, -1);
  T.linear().col(2) = Eigen::Vector3d(0, 1, 0);
  T.linear() = T.linear() *
               Eigen::AngleAxisd(-20.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
  return T;
}

struct Scene {
  testing::SyntheticScene scene = testing::MakeCorridor(4);
  TofParameters tof = testing::SyntheticTof64x48();
  DepthToCloudConfig cloud_config;
  PointCloud CloudAt(const Eigen::Isometry3d& T_world_base, uint32_t seed) const {
    const DepthFrame f =
        testing::RenderDepth(scene, tof, T_world_base * BaseToCamera(), testing::ToFNoise{}, seed);
    return DepthToCloud(f, tof, cloud_config);
  }
};

TEST(LoopClosureDetector, RevisitFromDriftedPredictionIsVerified) {
  Scene s;
  LoopClosureDetector d(LoopClosureConfig{}, s.tof, s.cloud_config, IcpConfig{}, BaseToCamera());
  const Eigen::Isometry3d T_old = Se2ToSe3(0.5, -0.4, 0.0);
  const Eigen::Isometry3d T_new = Se2ToSe3(0.62, -0.36, 0.04);  // the true revisit
  d.AddKeyframe(0, 0.0, s.CloudAt(T_old, 1));
  const PointCloud cur = s.CloudAt(T_new, 2);
  // The estimate drifted by 0.15 m and 3 deg over the 12 m travelled since.
  const Eigen::Isometry3d T_new_est = Se2ToSe3(0.0, 0.0, 0.05) * T_new * Se2ToSe3(0.12, 0.08, 0.0);
  const std::map<int64_t, Eigen::Isometry3d> poses = {{0, T_old}};
  const std::vector<LoopCandidate> c = d.FindCandidates(40, 12.0, T_new_est, cur, poses);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].keyframe_id, 0);
  const LoopVerification v = d.Verify(c[0], cur);
  ASSERT_TRUE(v.accepted) << v.reason << " overlap " << v.overlap << " inliers "
                          << v.inlier_fraction << " rmse " << v.rmse_m << " eig "
                          << v.min_eigenvalue << " dev " << v.deviation_m;
  const Eigen::Isometry3d err = (T_old.inverse() * T_new).inverse() * v.T_cand_cur_base;
  EXPECT_LT(TranslationNorm(err), 0.03);
  EXPECT_LT(RotationAngle(err), 1.0 * M_PI / 180.0);
  // After a long way (a 200 m loop: drift bound 6.1 m) the search still looks, at its radius.
  const std::vector<LoopCandidate> far = d.FindCandidates(40, 200.0, T_new_est, cur, poses);
  ASSERT_EQ(far.size(), 1u);
  EXPECT_DOUBLE_EQ(far[0].bound_m, LoopClosureConfig{}.max_search_radius_m);
  EXPECT_TRUE(d.Verify(far[0], cur).accepted);
  // Too recent (inside the window) or too little travelled: not a candidate.
  EXPECT_TRUE(d.FindCandidates(5, 12.0, T_new_est, cur, poses).empty());
  EXPECT_TRUE(d.FindCandidates(40, 1.0, T_new_est, cur, poses).empty());
  // Before the first keyframe in reach (a measurement break lies between): not a candidate.
  EXPECT_TRUE(d.FindCandidates(40, 12.0, T_new_est, cur, poses, 1).empty());
  EXPECT_EQ(d.FindCandidates(40, 12.0, T_new_est, cur, poses, 0).size(), 1u);
}

TEST(LoopClosureDetector, ElsewhereIsNoCandidateOrRejected) {
  Scene s;
  LoopClosureDetector d(LoopClosureConfig{}, s.tof, s.cloud_config, IcpConfig{}, BaseToCamera());
  const Eigen::Isometry3d T_old = Se2ToSe3(0.5, -0.4, 0.0);
  d.AddKeyframe(0, 0.0, s.CloudAt(T_old, 1));
  const std::map<int64_t, Eigen::Isometry3d> poses = {{0, T_old}};
  // Looking the other way (at the -y wall): no overlap with the stored view.
  const Eigen::Isometry3d T_away = Se2ToSe3(0.5, 0.4, M_PI);
  EXPECT_TRUE(d.FindCandidates(40, 12.0, T_away, s.CloudAt(T_away, 3), poses).empty());
  // Predicted at the old place while truly 1.5 m further along: whatever ICP finds from there
  // must not pass every check with a wrong pose.
  const Eigen::Isometry3d T_far = Se2ToSe3(2.0, -0.4, 0.0);
  const PointCloud cur = s.CloudAt(T_far, 4);
  for (const LoopCandidate& c : d.FindCandidates(40, 12.0, T_old, cur, poses)) {
    const LoopVerification v = d.Verify(c, cur);
    if (v.accepted) {
      const Eigen::Isometry3d err = (T_old.inverse() * T_far).inverse() * v.T_cand_cur_base;
      EXPECT_LT(TranslationNorm(err), 0.1) << "accepted a false closure";
    }
  }
}

TEST(LoopClosureDetector, RecordsAreCompactAndRebuildTheCloud) {
  Scene s;
  LoopClosureDetector d(LoopClosureConfig{}, s.tof, s.cloud_config, IcpConfig{}, BaseToCamera());
  const PointCloud cloud = s.CloudAt(Se2ToSe3(0.5, -0.4, 0.0), 1);
  for (int i = 0; i < 10; ++i) d.AddKeyframe(i, i * 0.2, cloud);
  // 10 000 keyframes at 64x48 within 200 MB.
  EXPECT_LT(d.MemoryBytes() / 10 * 10000, 200u * 1000u * 1000u);
  const PointCloud back = d.Cloud(3);
  ASSERT_GT(back.size(), cloud.size() / 2);
  EXPECT_TRUE(back.has_normals());
}

TEST(LoopClosureConfig, ValidateNamesTheField) {
  LoopClosureConfig c;
  EXPECT_EQ(c.Validate(), "");
  c.min_overlap = 1.5;
  EXPECT_EQ(c.Validate().rfind("min_overlap:", 0), 0u) << c.Validate();
  c = LoopClosureConfig{};
  c.stage_max_correspondence_m = {0.5, -1.0};
  EXPECT_EQ(c.Validate().rfind("stage_max_correspondence_m:", 0), 0u) << c.Validate();
  c = LoopClosureConfig{};
  c.max_candidates = 0;
  EXPECT_EQ(c.Validate().rfind("max_candidates:", 0), 0u) << c.Validate();
}

}  // namespace
}  // namespace tofslam::frontend
