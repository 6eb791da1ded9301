// Appearance place recognition on the simulated corridor (colour and ToF renderers at chosen
// poses): a keyframe seen again from 0.2 m and 4 deg away (a brick wall) is found among others, and
// PnP gives its relative pose close enough for the verification (ICP), which accepts it; a place
// that is not in the index finds nothing; a shortlist finds what the brute-force search finds;
// bad configuration values name their field.
#include "frontend/appearance_index.h"

#include <gtest/gtest.h>

#include "frontend/depth_to_cloud.h"
#include "frontend/loop_closure_detector.h"
#include "sensors/geometry.h"
#include "sensors/sim/color_renderer.h"
#include "sensors/sim/scenario.h"
#include "sensors/sim/simulator.h"
#include "sensors/sim/tof_renderer.h"

namespace tofslam::frontend {
namespace {

struct Corridor {
  sim::Scenario sc = sim::LoadScenario(sim::ResolveScenarioPath("corridor_loop"));
  sim::Scene scene = sim::PrepareScene(sc, sc.faults, 1, 0.0, 0.0);
  sim::TofRenderer tof{sc.tof, sc.tof_sim};
  sim::ColorRenderer rgb{sc.rgb.intrinsics, sc.rgb_sim};

  Eigen::Isometry3d Cam(const Eigen::Isometry3d& T_world_base) const {
    return T_world_base * sc.T_base_cam;
  }
  PointCloud CloudAt(const Eigen::Isometry3d& T_world_base, uint64_t frame) const {
    const DepthFrame f = tof.Render(scene.quads, scene.materials, Cam(T_world_base), 0.0, 7, frame);
    return DepthToCloud(f, sc.tof, DepthToCloudConfig{});
  }
  ColorImage ImageAt(const Eigen::Isometry3d& T_world_base, uint64_t frame) const {
    ColorImage c;
    c.image = rgb.Render(scene.quads, scene.materials, Cam(T_world_base) * sc.T_cam_rgb, 7, frame);
    return c;
  }
};

TEST(AppearanceIndex, RevisitIsFoundWithItsRelativePose) {
  const Corridor c;
  AppearanceIndex index(AppearanceConfig{}, c.sc.rgb, c.sc.T_cam_rgb);
  // Along the north corridor (driving -x, the brick wall on the left) and on the other walls.
  const std::vector<Eigen::Isometry3d> stored = {
      Se2ToSe3(8.0, 19.0, M_PI), Se2ToSe3(19.0, 1.0, 0.0), Se2ToSe3(24.0, 8.0, M_PI / 2),
      Se2ToSe3(5.0, 1.0, 0.0), Se2ToSe3(10.0, 19.0, M_PI)};
  for (size_t i = 0; i < stored.size(); ++i)
    index.AddKeyframe(static_cast<int64_t>(i), c.ImageAt(stored[i], i), c.CloudAt(stored[i], i));
  const Eigen::Isometry3d T_world_base_cur = Se2ToSe3(7.8, 18.95, M_PI + 4.0 * (M_PI / 180.0));
  const std::vector<AppearanceMatch> m = index.Query(c.ImageAt(T_world_base_cur, 100), 100);
  ASSERT_FALSE(m.empty());
  EXPECT_EQ(m[0].keyframe_id, 0);
  EXPECT_GE(m[0].inliers, AppearanceConfig{}.min_pnp_inliers);
  // PnP on a flat wall is a guess (tilt and shift trade off): within the verification's bounds,
  // and the verification from it (ICP) accepts the closure near the true relative pose.
  const AppearanceConfig cfg;
  const Eigen::Isometry3d truth = c.Cam(stored[0]).inverse() * c.Cam(T_world_base_cur);
  const Eigen::Isometry3d err = truth.inverse() * m[0].T_cand_cur_cam;
  EXPECT_LT(TranslationNorm(err), cfg.bound_m / 3) << m[0].inliers << " inliers";
  EXPECT_LT(RotationAngle(err), cfg.bound_rad / 2) << m[0].inliers << " inliers";
  LoopClosureDetector detector(LoopClosureConfig{}, c.sc.tof, DepthToCloudConfig{}, IcpConfig{},
                               c.sc.T_base_cam);
  detector.AddKeyframe(0, 0.0, c.CloudAt(stored[0], 0));
  LoopCandidate cand;
  cand.keyframe_id = 0;
  cand.T_cand_cur_base_pred = c.sc.T_base_cam * m[0].T_cand_cur_cam * c.sc.T_base_cam.inverse();
  cand.bound_m = cfg.bound_m;
  cand.bound_rad = cfg.bound_rad;
  const LoopVerification v = detector.Verify(cand, c.CloudAt(T_world_base_cur, 100));
  EXPECT_TRUE(v.accepted) << v.reason;
  const Eigen::Isometry3d true_base = stored[0].inverse() * T_world_base_cur;
  const Eigen::Isometry3d verr = true_base.inverse() * v.T_cand_cur_base;
  EXPECT_LT(RotationAngle(verr), 1.0 * (M_PI / 180.0));
  EXPECT_LT(std::abs(verr.translation().y()), 0.02);  // the wall's distance (base y)
  // Only keyframes before `before_id` are searched.
  for (const AppearanceMatch& a : index.Query(c.ImageAt(T_world_base_cur, 100), 0))
    ADD_FAILURE() << "keyframe " << a.keyframe_id << " is not before 0";
}

// With more keyframes than its shortlist, the index matches only the shortlist: the revisit is
// still found, with the pose the brute-force search gives.
TEST(AppearanceIndex, ShortlistFindsWhatBruteForceFinds) {
  const Corridor c;
  AppearanceConfig brute_config, short_config;
  brute_config.shortlist_size = 0;
  short_config.shortlist_size = 2;
  AppearanceIndex brute(brute_config, c.sc.rgb, c.sc.T_cam_rgb);
  AppearanceIndex shortlisted(short_config, c.sc.rgb, c.sc.T_cam_rgb);
  // Every 2 m around the loop (south, east, north, west corridors), the revisited place third.
  std::vector<Eigen::Isometry3d> stored = {Se2ToSe3(4.0, 19.0, M_PI), Se2ToSe3(6.0, 19.0, M_PI),
                                           Se2ToSe3(8.0, 19.0, M_PI)};
  for (double x = 3.0; x <= 23.0; x += 2.0) stored.push_back(Se2ToSe3(x, 1.0, 0.0));
  for (double y = 3.0; y <= 17.0; y += 2.0) stored.push_back(Se2ToSe3(24.0, y, M_PI / 2));
  for (double y = 17.0; y >= 3.0; y -= 2.0) stored.push_back(Se2ToSe3(1.0, y, -M_PI / 2));
  for (size_t i = 0; i < stored.size(); ++i) {
    const ColorImage im = c.ImageAt(stored[i], i);
    const PointCloud cloud = c.CloudAt(stored[i], i);
    brute.AddKeyframe(static_cast<int64_t>(i), im, cloud);
    shortlisted.AddKeyframe(static_cast<int64_t>(i), im, cloud);
  }
  ASSERT_GT(shortlisted.size(), 10u * static_cast<size_t>(short_config.shortlist_size));
  const ColorImage query = c.ImageAt(Se2ToSe3(7.8, 18.95, M_PI + 4.0 * (M_PI / 180.0)), 100);
  const std::vector<AppearanceMatch> b = brute.Query(query, 100);
  const std::vector<AppearanceMatch> s = shortlisted.Query(query, 100);
  ASSERT_FALSE(b.empty());
  EXPECT_EQ(b[0].keyframe_id, 2);
  ASSERT_FALSE(s.empty());
  EXPECT_EQ(s[0].keyframe_id, b[0].keyframe_id);
  EXPECT_EQ(s[0].inliers, b[0].inliers);
  EXPECT_LT(TranslationNorm(s[0].T_cand_cur_cam.inverse() * b[0].T_cand_cur_cam), 1e-9);
}

TEST(AppearanceIndex, PlaceNotInTheIndexFindsNothing) {
  const Corridor c;
  AppearanceIndex index(AppearanceConfig{}, c.sc.rgb, c.sc.T_cam_rgb);
  const Eigen::Isometry3d T_stored = Se2ToSe3(8.0, 19.0, M_PI);
  index.AddKeyframe(0, c.ImageAt(T_stored, 0), c.CloudAt(T_stored, 0));
  EXPECT_EQ(index.size(), 1u);
  EXPECT_GT(index.MemoryBytes(), 0u);
  // The west corridor (stripes), far from the stored poster wall.
  const std::vector<AppearanceMatch> m =
      index.Query(c.ImageAt(Se2ToSe3(1.0, 5.0, -M_PI / 2), 9), 100);
  EXPECT_TRUE(m.empty()) << m.size() << " matches, the first with " << m[0].inliers << " inliers";
  // An empty image has no features: nothing found, nothing stored but an empty record.
  EXPECT_TRUE(index.Query(ColorImage{}, 100).empty());
  index.AddKeyframe(1, ColorImage{}, c.CloudAt(T_stored, 1));
  EXPECT_EQ(index.size(), 2u);
}

TEST(AppearanceConfig, ValidateNamesTheField) {
  EXPECT_EQ(AppearanceConfig{}.Validate(), "");
  AppearanceConfig c;
  c.max_ratio = 1.5;
  EXPECT_NE(c.Validate().find("max_ratio"), std::string::npos);
  c = AppearanceConfig{};
  c.min_matches = 5;
  EXPECT_NE(c.Validate().find("min_matches"), std::string::npos);
  c = AppearanceConfig{};
  c.shortlist_size = -1;
  EXPECT_NE(c.Validate().find("shortlist_size"), std::string::npos);
  c = AppearanceConfig{};
  c.shortlist_max_distance_bits = 300;
  EXPECT_NE(c.Validate().find("shortlist_max_distance_bits"), std::string::npos);
  c = AppearanceConfig{};
  c.bound_m = 0;
  EXPECT_NE(c.Validate().find("bound_m"), std::string::npos);
}

}  // namespace
}  // namespace tofslam::frontend
