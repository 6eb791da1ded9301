// Tag pose refinement with depth (plane RANSAC) and the landmark observer: accuracy on rendered
// scenes with known truth, the amplitude-image improvement from the depth plane, the information
// model, eq. (6), and the bad cases (blur, partly out of view, no depth partner, unknown family).
#include <gtest/gtest.h>

#include <random>

#include "frontend/depth_to_cloud.h"
#include "frontend/landmark_observer.h"
#include "frontend/plane_ransac.h"
#include "frontend/tag_pose_refiner.h"
#include "sensors/geometry.h"
#include "tag_render.h"

namespace tofslam::frontend {
namespace {

using testing::RenderScene;
using testing::Scene;

Eigen::Isometry3d TagPose(const Eigen::Vector3d& t, double yaw_deg, double tilt_deg, double roll) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(tilt_deg * M_PI / 180, Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  T.translation() = t;
  return T;
}

Scene WallWithTag(const Eigen::Isometry3d& T_world_tag, double size, int id = 3) {
  Scene s;
  s.wall_normal_world = T_world_tag.linear().col(2);
  s.wall_offset_m = s.wall_normal_world.dot(T_world_tag.translation());
  testing::RenderTag t;
  t.id = id;
  t.size_m = size;
  t.T_world_tag = T_world_tag;
  s.tags.push_back(t);
  s.Prepare();
  return s;
}

RunConfig MakeRun() {
  RunConfig run;
  run.tof = testing::TofParams();
  run.has_rgb = true;
  run.rgb.intrinsics = testing::RgbIntrinsics();
  run.T_cam_rgb = Eigen::Isometry3d::Identity();
  run.T_cam_rgb.translation() = Eigen::Vector3d(0.06, -0.02, 0.01);
  run.T_cam_rgb.linear() =
      Eigen::AngleAxisd(0.02, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
  return run;
}

LandmarkMap MapWith(int id, double size, const Eigen::Isometry3d& T_world_tag) {
  LandmarkMap m;
  Landmark l;
  l.id = id;
  l.size_m = size;
  l.T_world_tag = T_world_tag;
  m.tags[id] = l;
  return m;
}

// Renders the ToF frame (depth + amplitude) and the colour image of a scene, camera at the world
// origin (ToF frame = world), colour camera at T_cam_rgb.
struct Frames {
  DepthFrame depth;
  ColorImage rgb;
};
Frames RenderFrames(const Scene& s, const RunConfig& run, std::mt19937* rng, double rgb_blur = 0.0,
                    double tof_blur = 0.0, double amplitude_noise = 0.02) {
  const Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  Frames f;
  std::vector<double> v, d;
  RenderScene(s, run.tof.intrinsics, T_world_cam, 4, &v, &d, tof_blur);
  testing::ToTof(run.tof, v, d, rng, 0.01, &f.depth.amplitude, &f.depth.depth, amplitude_noise);
  f.depth.stamp = 5.0;
  if (rgb_blur < 0) return f;  // no colour image wanted
  RenderScene(s, run.rgb.intrinsics, T_world_cam * run.T_cam_rgb, 3, &v, &d, rgb_blur);
  f.rgb.image = testing::ToRgb(run.rgb.intrinsics, v, rng);
  f.rgb.stamp = 5.01;
  return f;
}

double AngleDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return RotationAngle(a.inverse() * b) * 180.0 / M_PI;
}

TEST(PlaneRansac, RecoversPlaneDespiteOutliers) {
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 0.005);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  const Eigen::Vector3d normal = Eigen::Vector3d(0.2, -0.3, 1.0).normalized();
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 200; ++i) {
    Eigen::Vector3d p(u(rng), u(rng), 0);
    p.z() = (1.5 - normal.x() * p.x() - normal.y() * p.y()) / normal.z();
    pts.push_back(p + normal * n(rng));
  }
  for (int i = 0; i < 60; ++i) pts.push_back(Eigen::Vector3d(u(rng), u(rng), 1.0 + u(rng)));
  const PlaneFit f = FitPlaneRansac(pts, PlaneRansacConfig{});
  ASSERT_TRUE(f.ok) << f.reason;
  const double ang = std::acos(std::min(1.0, std::abs(f.normal.dot(normal)))) * 180 / M_PI;
  EXPECT_LT(ang, 1.0);
  EXPECT_NEAR(std::abs(f.offset_m), 1.5, 0.01);
  EXPECT_GE(f.inliers.size(), 195u);
  EXPECT_LE(f.inliers.size(), 215u);
  EXPECT_FALSE(FitPlaneRansac({}, PlaneRansacConfig{}).ok);
}

TEST(TagPose, ImageInformationWeakerWithDistanceAndAngle) {
  const TagCovarianceConfig c;
  const Matrix6d near = ImageTagCovariance(TagPose({0, 0, 1.0}, 0, 0, 0), 0.16, 525, c);
  const Matrix6d far = ImageTagCovariance(TagPose({0, 0, 3.0}, 0, 0, 0), 0.16, 525, c);
  const Matrix6d oblique = ImageTagCovariance(TagPose({0, 0, 1.0}, 60, 0, 0), 0.16, 525, c);
  for (int i = 0; i < 6; ++i) EXPECT_GT(far(i, i), near(i, i)) << i;
  EXPECT_GT(oblique(3, 3), near(3, 3));
  EXPECT_GT(oblique.trace(), near.trace());
}

TEST(TagPose, DepthRefinementImprovesAmplitudeOrientation) {
  // 64x48 amplitude + depth (1 cm noise), 0.25 m tag between 1.1 and 1.7 m, tilted 0..35 deg.
  const RunConfig run = MakeRun();
  const CameraIntrinsics& k = run.tof.intrinsics;
  std::mt19937 rng(4);
  TagDetectorConfig tc;
  const AprilTagDetector det(tc);
  // Two amplitude qualities: clean (2 % noise, no optical blur) and PMD-like (8 % noise, 0.7 px
  // lens/crosstalk blur). Depth noise 1 cm in both.
  for (const bool realistic : {false, true}) {
    double sum_img = 0, sum_ref = 0, sum_img_t = 0, sum_ref_t = 0;
    int n = 0;
    for (int i = 0; i < 10; ++i) {
      const Eigen::Isometry3d T = TagPose({0.04 * (i % 3) - 0.04, 0.03 * (i % 2), 1.1 + 0.07 * i},
                                          (i % 2 ? 1 : -1) * 3.5 * i, 10.0 * (i % 3) - 10, 0.2 * i);
      const Scene s = WallWithTag(T, 0.25);
      const Frames f =
          RenderFrames(s, run, &rng, -1.0, realistic ? 0.7 : 0.0, realistic ? 0.08 : 0.02);
      const auto dets = det.Detect(f.depth.amplitude);
      if (dets.size() != 1) continue;
      const TagPoseEstimate pe = EstimateTagPose(dets[0], k, 0.25);
      ASSERT_TRUE(pe.ok);
      const PointCloud cloud = DepthToCloud(f.depth, run.tof, DepthToCloudConfig{});
      const Matrix6d P = ImageTagCovariance(pe.T_cam_tag, 0.25, k.fx_px, TagCovarianceConfig{});
      const RefinedTagPose r = RefineTagPoseWithDepth(
          pe.T_cam_tag, P, dets[0], k, Eigen::Isometry3d::Identity(), &cloud, TagRefineConfig{});
      ASSERT_TRUE(r.depth_refined) << r.refine_reason;
      sum_img += AngleDeg(pe.T_cam_tag, T);
      sum_ref += AngleDeg(r.T_cam_tag, T);
      sum_img_t += (pe.T_cam_tag.translation() - T.translation()).norm();
      sum_ref_t += (r.T_cam_tag.translation() - T.translation()).norm();
      ++n;
    }
    ASSERT_GE(n, 6);
    std::printf(
        "amplitude 64x48 (%s), %d tags 0.25 m at 1.1-1.7 m: mean orientation error image-only %.2f "
        "deg, "
        "depth-refined %.2f deg; position %.1f mm -> %.1f mm\n",
        realistic ? "PMD-like" : "clean", n, sum_img / n, sum_ref / n, 1e3 * sum_img_t / n,
        1e3 * sum_ref_t / n);
    if (realistic) {
      EXPECT_LT(sum_ref, 0.7 * sum_img);
    } else {
      EXPECT_LT(sum_ref,
                1.2 * sum_img);  // clean synthetic amplitude: the image alone is already good
    }
    EXPECT_LT(sum_ref_t, sum_img_t);
  }
}

// A plane that is not the tag's (every depth point 0.4 m further along its ray: the wall behind,
// seen through a hole) fails the consistency test: the image pose is kept, with the reason.
TEST(TagPose, DepthPlaneInconsistentWithImageIsNotUsed) {
  const RunConfig run = MakeRun();
  const CameraIntrinsics& k = run.tof.intrinsics;
  std::mt19937 rng(6);
  const AprilTagDetector det{TagDetectorConfig{}};
  const Eigen::Isometry3d T = TagPose({0.0, 0.0, 1.3}, 8.0, 5.0, 0.1);
  const Frames f = RenderFrames(WallWithTag(T, 0.25), run, &rng, -1.0, 0.0, 0.02);
  const auto dets = det.Detect(f.depth.amplitude);
  ASSERT_EQ(dets.size(), 1u);
  const TagPoseEstimate pe = EstimateTagPose(dets[0], k, 0.25);
  ASSERT_TRUE(pe.ok);
  const Matrix6d P = ImageTagCovariance(pe.T_cam_tag, 0.25, k.fx_px, TagCovarianceConfig{});
  PointCloud cloud = DepthToCloud(f.depth, run.tof, DepthToCloudConfig{});
  const RefinedTagPose good = RefineTagPoseWithDepth(
      pe.T_cam_tag, P, dets[0], k, Eigen::Isometry3d::Identity(), &cloud, TagRefineConfig{});
  ASSERT_TRUE(good.depth_refined) << good.refine_reason;
  EXPECT_LT(good.innovation_chi2, 16.27);
  for (Eigen::Vector3f& p : cloud.points) p *= 1.0f + 0.4f / p.norm();
  const RefinedTagPose bad = RefineTagPoseWithDepth(
      pe.T_cam_tag, P, dets[0], k, Eigen::Isometry3d::Identity(), &cloud, TagRefineConfig{});
  EXPECT_FALSE(bad.depth_refined);
  EXPECT_NE(bad.refine_reason.find("inconsistent"), std::string::npos) << bad.refine_reason;
  EXPECT_GT(bad.innovation_chi2, 100.0);
  EXPECT_TRUE(bad.T_cam_tag.isApprox(pe.T_cam_tag));  // the image pose, unchanged
}

TEST(LandmarkObserver, ColourTagAtTwoMetresInToFFrame) {
  const RunConfig run = MakeRun();
  std::mt19937 rng(8);
  double worst_t = 0, worst_r = 0, sum_r = 0;
  for (int i = 0; i < 5; ++i) {
    const Eigen::Isometry3d T = TagPose({0.05 * i - 0.1, 0.05, 2.0}, 8.0 * i - 16, 10, 0.3 * i);
    const Scene s = WallWithTag(T, 0.16);
    const Frames f = RenderFrames(s, run, &rng);
    LandmarkObserverConfig oc;
    oc.use_amplitude = false;
    LandmarkObserver obs(run, MapWith(3, 0.16, T), TagDetectorConfig{}, oc);
    const auto o = obs.Observe(f.depth, nullptr, &f.rgb, Eigen::Isometry3d::Identity());
    ASSERT_EQ(o.size(), 1u) << i;
    EXPECT_EQ(o[0].source, "rgb");
    worst_t = std::max(worst_t, (o[0].T_cam_tag.translation() - T.translation()).norm());
    worst_r = std::max(worst_r, AngleDeg(o[0].T_cam_tag, T));
    sum_r += AngleDeg(o[0].T_cam_tag, T) / 5;
    EXPECT_EQ(obs.stats().depth_refined, 1u);
    EXPECT_EQ(obs.stats().accepted, 1u);
    // Eq. (6) with the true base pose: recovered exactly from a perfect observation.
    const Eigen::Isometry3d T_base_cam = TagPose({0.2, 0, 0.5}, 0, 0, 0);
    const Eigen::Isometry3d T_world_base = TagPose({1, 2, 0}, 0, 0, 0.3);
    const Eigen::Isometry3d T_cam_tag = (T_world_base * T_base_cam).inverse() * T;
    EXPECT_LT((BasePoseFromTag(T, T_base_cam, T_cam_tag).matrix() - T_world_base.matrix()).norm(),
              1e-9);
  }
  std::printf(
      "colour tag 0.16 m at 2 m (640x480, f=525) through T_cam_rgb, depth-fused: worst %.1f mm, "
      "mean %.2f deg, worst %.2f deg\n",
      worst_t * 1e3, sum_r, worst_r);
  // The tilt of a 42 px tag is weakly observed by the image (0.6..2 deg here); the 64x48 plane
  // (1 cm depth noise) brings it to about 0.5 deg per axis.
  EXPECT_LT(worst_t, 0.01);
  EXPECT_LT(sum_r, 1.0);
  EXPECT_LT(worst_r, 1.5);
}

TEST(LandmarkObserver, BadCasesAreCountedNeverThrown) {
  const RunConfig run = MakeRun();
  std::mt19937 rng(6);
  const Eigen::Isometry3d T = TagPose({0.0, 0.0, 1.2}, 10, 0, 0.1);
  const Scene s = WallWithTag(T, 0.16);
  const LandmarkMap map = MapWith(3, 0.16, T);

  {  // blurred colour image
    const Frames f = RenderFrames(s, run, &rng, 4.0);
    LandmarkObserverConfig oc;
    oc.use_amplitude = false;
    LandmarkObserver obs(run, map, TagDetectorConfig{}, oc);
    const auto o = obs.Observe(f.depth, nullptr, &f.rgb, Eigen::Isometry3d::Identity());
    EXPECT_TRUE(o.empty());
    const size_t blurred =
        obs.stats().rejected.count("blurred") ? obs.stats().rejected.at("blurred") : 0;
    // Either the library does not find it at all, or it is rejected as blurred.
    EXPECT_TRUE(blurred == 1 || obs.stats().detections == 0) << obs.stats().detections;
    EXPECT_GE(blurred, 1u);
  }
  {  // the same image sharp is accepted, and the blur estimate is small
    const Frames f = RenderFrames(s, run, &rng, 0.0);
    LandmarkObserverConfig oc;
    oc.use_amplitude = false;
    LandmarkObserver obs(run, map, TagDetectorConfig{}, oc);
    EXPECT_EQ(obs.Observe(f.depth, nullptr, &f.rgb, Eigen::Isometry3d::Identity()).size(), 1u);
  }
  {  // colour image without depth partner (1 s away), and with no depth at all
    Frames f = RenderFrames(s, run, &rng);
    f.rgb.stamp = f.depth.stamp + 1.0;
    LandmarkObserverConfig oc;
    oc.use_amplitude = false;
    LandmarkObserver obs(run, map, TagDetectorConfig{}, oc);
    EXPECT_TRUE(obs.Observe(f.depth, nullptr, &f.rgb, Eigen::Isometry3d::Identity()).empty());
    EXPECT_EQ(obs.stats().rejected.at("no_depth_partner"), 1u);
    EXPECT_TRUE(obs.Observe(DepthFrame{}, nullptr, &f.rgb, Eigen::Isometry3d::Identity()).empty());
    EXPECT_EQ(obs.stats().rgb_without_depth_partner, 2u);
  }
  {  // tag partly out of view of the colour camera
    const Eigen::Isometry3d Tedge = TagPose({-0.78, 0.0, 1.2}, 0, 0, 0);
    const Scene se = WallWithTag(Tedge, 0.16);
    const Frames f = RenderFrames(se, run, &rng);
    LandmarkObserverConfig oc;
    oc.use_amplitude = false;
    LandmarkObserver obs(run, MapWith(3, 0.16, Tedge), TagDetectorConfig{}, oc);
    EXPECT_TRUE(obs.Observe(f.depth, nullptr, &f.rgb, Eigen::Isometry3d::Identity()).empty());
    EXPECT_EQ(obs.stats().accepted, 0u);
  }
  {  // map family the library does not know, and a tag id missing from the map
    LandmarkMap odd = map;
    odd.family = "tag99h99";
    const Frames f = RenderFrames(s, run, &rng);
    LandmarkObserver obs(run, odd, TagDetectorConfig{});
    EXPECT_TRUE(obs.Observe(f.depth, nullptr, &f.rgb, Eigen::Isometry3d::Identity()).empty());
    EXPECT_EQ(obs.stats().rejected.at("unknown_family"), 1u);
    LandmarkObserver obs2(run, MapWith(11, 0.16, T), TagDetectorConfig{});
    EXPECT_TRUE(obs2.Observe(f.depth, nullptr, &f.rgb, Eigen::Isometry3d::Identity()).empty());
    EXPECT_GE(obs2.stats().rejected.at("unknown_id"), 1u);
    const auto counts = ToJsonCounts(obs2.stats());
    EXPECT_EQ(counts.at("accepted"), 0u);
  }
  {  // a wrong-family tag on the wall: nothing detected, nothing accepted
    Scene s16 = s;
    s16.tags[0].family = "tag16h5";
    s16.Prepare();
    const Frames f = RenderFrames(s16, run, &rng);
    LandmarkObserver obs(run, map, TagDetectorConfig{});
    EXPECT_TRUE(obs.Observe(f.depth, nullptr, &f.rgb, Eigen::Isometry3d::Identity()).empty());
  }
}

}  // namespace
}  // namespace tofslam::frontend
