// Point selection for ICP: the smooth normal-space sampling keeps small surfaces' share like the
// bucketed one, without leaning with the noise when a surface's normals straddle a bucket edge.
#include "frontend/point_selection.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "frontend/depth_to_cloud.h"
#include "test/frontend/icp_synthetic_scene.h"

namespace tofslam::frontend {
namespace {

// A wall 2 m away, seen turned by `yaw_deg`, with range noise: its normals scatter by a few
// degrees around nx = sin(yaw), next to the bucket edge nx = 0 (4 buckets per axis).
PointCloud NoisyWall(uint32_t seed, double yaw_deg) {
  testing::SyntheticScene wall;
  wall.boxes.push_back({{-50, -50, 2.0}, {50, 50, 2.2}});
  testing::ToFNoise noise;
  noise.sigma_m = 0.010;
  noise.sigma_per_m2 = 0.0;
  const TofParameters tof = testing::SyntheticTof64x48();
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  T_world_cam.linear() =
      Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return DepthToCloud(testing::RenderDepth(wall, tof, T_world_cam, noise, seed), tof, {});
}

Eigen::Vector3d MeanNormal(const PointCloud& c, const std::vector<int>& idx) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (int i : idx) m += c.normals[i].cast<double>();
  return m.normalized();
}

// The selected points' mean normal against all points' mean normal (deg), averaged over seeds.
double SelectionLeanDeg(PointSelectionMethod method, double yaw_deg) {
  double lean = 0;
  const int seeds = 6;
  for (int s = 1; s <= seeds; ++s) {
    const PointCloud c = NoisyWall(static_cast<uint32_t>(s), yaw_deg);
    std::vector<int> all(c.size());
    for (size_t i = 0; i < c.size(); ++i) all[i] = static_cast<int>(i);
    PointSelectionConfig cfg;
    cfg.method = method;
    cfg.seed = static_cast<uint32_t>(s);
    const std::vector<int> sel = SelectPoints(c, cfg);
    EXPECT_EQ(sel.size(), static_cast<size_t>(cfg.budget));
    lean +=
        std::acos(std::min(1.0, MeanNormal(c, sel).dot(MeanNormal(c, all)))) * 180 / M_PI / seeds;
  }
  return lean;
}

// The lean is what biased ICP's rotation on the simulator's corridor runs (17 mdeg per keyframe
// with measured points, 32 with local planes, reversing with the direction of registration).
TEST(PointSelection, SmoothSamplingDoesNotLeanWithTheNoise) {
  const double buckets = SelectionLeanDeg(PointSelectionMethod::kNormalSpaceBuckets, 2.0);
  const double smooth = SelectionLeanDeg(PointSelectionMethod::kNormalSpaceSmooth, 2.0);
  std::printf(
      "selected points' mean normal against all points': buckets %.3f deg, smooth %.3f deg\n",
      buckets, smooth);
  // Measured: buckets 0.63 / 1.21 / 0.59 / 0.16 deg at yaw 1 / 2 / 3 / 5 deg, smooth <= 0.1 deg.
  EXPECT_GT(buckets, 0.6);
  EXPECT_LT(smooth, 0.2);
}

// A wall and a small floor patch: normal-space sampling gives the floor far more than its share
// of the points, so that it still constrains the registration.
TEST(PointSelection, SmallSurfacesKeepTheirShare) {
  testing::SyntheticScene scene;
  scene.boxes.push_back({{-50, -50, 2.0}, {50, 50, 2.2}});    // wall, camera frame z = 2
  scene.boxes.push_back({{-50, 0.55, -50}, {50, 0.75, 50}});  // floor (y down), bottom rows
  const TofParameters tof = testing::SyntheticTof64x48();
  const PointCloud c =
      DepthToCloud(testing::RenderDepth(scene, tof, Eigen::Isometry3d::Identity(), {}, 3), tof, {});
  auto is_floor = [&](int i) { return c.normals[i].y() < -0.7f; };
  int floor_all = 0;
  for (size_t i = 0; i < c.size(); ++i) floor_all += is_floor(static_cast<int>(i));
  ASSERT_GT(floor_all, 20);
  const double share_all = static_cast<double>(floor_all) / c.size();
  for (PointSelectionMethod m :
       {PointSelectionMethod::kNormalSpaceSmooth, PointSelectionMethod::kNormalSpaceBuckets}) {
    PointSelectionConfig cfg;
    cfg.method = m;
    cfg.budget = 400;
    const std::vector<int> sel = SelectPoints(c, cfg);
    ASSERT_EQ(sel.size(), 400u);
    int floor_sel = 0;
    for (int i : sel) floor_sel += is_floor(i);
    const double share = static_cast<double>(floor_sel) / sel.size();
    std::printf("floor share: %.3f of the cloud, %.3f of the selection\n", share_all, share);
    EXPECT_GT(share, 2.5 * share_all);
    for (size_t k = 1; k < sel.size(); ++k) EXPECT_LT(sel[k - 1], sel[k]);  // ascending, distinct
  }
}

// Every grid size of the smooth sampling returns the budget, ascending, distinct and in range; one
// cell means uniform weights; from 3 cells per axis the small floor patch keeps well over its
// share (2 cells smooth over the whole sphere: about 2x).
TEST(PointSelection, SmoothSamplingWorksForEveryGridSize) {
  testing::SyntheticScene scene;
  scene.boxes.push_back({{-50, -50, 2.0}, {50, 50, 2.2}});
  scene.boxes.push_back({{-50, 0.55, -50}, {50, 0.75, 50}});
  const TofParameters tof = testing::SyntheticTof64x48();
  const PointCloud c =
      DepthToCloud(testing::RenderDepth(scene, tof, Eigen::Isometry3d::Identity(), {}, 5), tof, {});
  int floor_all = 0;
  for (size_t i = 0; i < c.size(); ++i) floor_all += c.normals[i].y() < -0.7f;
  ASSERT_GT(floor_all, 20);
  for (int bins : {1, 2, 3, 7, 32}) {
    PointSelectionConfig cfg;
    cfg.method = PointSelectionMethod::kNormalSpaceSmooth;
    cfg.budget = 300;
    cfg.bins_per_axis = bins;
    const std::vector<int> sel = SelectPoints(c, cfg);
    ASSERT_EQ(sel.size(), 300u) << bins << " bins";
    int floor_sel = 0;
    for (size_t k = 0; k < sel.size(); ++k) {
      ASSERT_GE(sel[k], 0);
      ASSERT_LT(static_cast<size_t>(sel[k]), c.size());
      if (k > 0) {
        EXPECT_LT(sel[k - 1], sel[k]);
      }
      floor_sel += c.normals[sel[k]].y() < -0.7f;
    }
    const double ratio =
        (static_cast<double>(floor_sel) / sel.size()) / (static_cast<double>(floor_all) / c.size());
    std::printf("%d bins per axis: floor share %.2fx its share of the cloud\n", bins, ratio);
    if (bins >= 3) {
      EXPECT_GT(ratio, 2.5) << bins << " bins";
    }
    if (bins == 1) {  // one cell: uniform weights, the same subset as without normals
      PointCloud no_normals = c;
      no_normals.normals.clear();
      EXPECT_EQ(sel, SelectPoints(no_normals, cfg));
    }
  }
}

// The definition the fast code must match: Efraimidis-Spirakis keys log(u) / w with w = 1 / the
// trilinearly splatted normal density, the `budget` largest by a comparison-based selection.
std::vector<int> ReferenceSmoothSample(const PointCloud& cloud, const PointSelectionConfig& cfg) {
  std::vector<int> finite;
  for (size_t i = 0; i < cloud.size(); ++i)
    if (cloud.points[i].allFinite() && (!cloud.has_normals() || cloud.normals[i].allFinite()))
      finite.push_back(static_cast<int>(i));
  if (finite.size() <= static_cast<size_t>(cfg.budget)) return finite;
  const int B = cfg.bins_per_axis;
  std::vector<float> weight(finite.size(), 1.0f);
  if (cloud.has_normals()) {
    std::vector<float> density(static_cast<size_t>(B) * B * B, 0.0f);
    auto corners = [B](const Eigen::Vector3f& n, size_t* idx, float* w) {
      float lo[3], hi[3];
      size_t base = 0, stride = 1;
      for (int d = 0; d < 3; ++d) {
        const float g =
            std::clamp((n[d] + 1.0f) * 0.5f * B - 0.5f, 0.0f, static_cast<float>(B - 1));
        const int i0 = std::min(static_cast<int>(g), std::max(B - 2, 0));
        const float f = B > 1 ? g - i0 : 0.0f;
        lo[d] = 1.0f - f;
        hi[d] = f;
        base += static_cast<size_t>(i0) * stride;
        stride *= static_cast<size_t>(B);
      }
      const size_t sx = B > 1 ? 1 : 0, sy = sx * B, sz = sy * B;
      for (int m = 0; m < 8; ++m) {
        idx[m] = base + ((m & 1) ? sx : 0) + ((m & 2) ? sy : 0) + ((m & 4) ? sz : 0);
        w[m] = ((m & 1) ? hi[0] : lo[0]) * ((m & 2) ? hi[1] : lo[1]) * ((m & 4) ? hi[2] : lo[2]);
      }
    };
    size_t idx[8];
    float w[8];
    for (int i : finite) {
      corners(cloud.normals[i], idx, w);
      for (int m = 0; m < 8; ++m) density[idx[m]] += w[m];
    }
    for (size_t k = 0; k < finite.size(); ++k) {
      corners(cloud.normals[finite[k]], idx, w);
      float d = 0.0f;
      for (int m = 0; m < 8; ++m) d += w[m] * density[idx[m]];
      weight[k] = 1.0f / std::max(d, 1e-3f);
    }
  }
  std::mt19937 rng(cfg.seed);
  std::uniform_real_distribution<float> U(std::numeric_limits<float>::min(), 1.0f);
  std::vector<std::pair<float, int>> key(finite.size());
  for (size_t k = 0; k < finite.size(); ++k) key[k] = {std::log(U(rng)) / weight[k], finite[k]};
  std::nth_element(key.begin(), key.begin() + cfg.budget, key.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<int> out;
  for (int k = 0; k < cfg.budget; ++k) out.push_back(key[k].second);
  std::sort(out.begin(), out.end());
  return out;
}

// The radix selection and the one-pass splat pick exactly the reference's points: corridor-like
// clouds with invalid pixels, every grid size, budgets from 1 to nearly all points, no normals.
TEST(PointSelection, SmoothSamplingEqualsItsDefinition) {
  for (uint32_t seed = 1; seed <= 4; ++seed) {
    PointCloud c = NoisyWall(seed, 10.0 * seed);
    for (size_t i = 0; i < c.size(); i += 7) c.points[i].x() = std::nanf("");
    for (int bins : {1, 2, 4, 7}) {
      for (int budget : {1, 100, 800, static_cast<int>(c.size()) - 300}) {
        PointSelectionConfig cfg;
        cfg.bins_per_axis = bins;
        cfg.budget = budget;
        cfg.seed = seed;
        EXPECT_EQ(SmoothNormalSpaceSample(c, cfg), ReferenceSmoothSample(c, cfg))
            << "seed " << seed << " bins " << bins << " budget " << budget;
      }
    }
    PointCloud no_normals = c;
    no_normals.normals.clear();
    PointSelectionConfig cfg;
    cfg.seed = seed;
    EXPECT_EQ(SmoothNormalSpaceSample(no_normals, cfg), ReferenceSmoothSample(no_normals, cfg));
  }
}

TEST(PointSelection, SmallCloudsAreTakenWholeAndBadPointsNever) {
  PointCloud c;
  for (int i = 0; i < 10; ++i) {
    c.points.emplace_back(0.1f * i, 0, 1);
    c.normals.emplace_back(0, 0, -1);
  }
  c.points[3].x() = std::numeric_limits<float>::quiet_NaN();
  c.normals[5].z() = std::numeric_limits<float>::infinity();
  const std::vector<int> sel = SelectPoints(c, PointSelectionConfig());
  EXPECT_EQ(sel, (std::vector<int>{0, 1, 2, 4, 6, 7, 8, 9}));
}

}  // namespace
}  // namespace tofslam::frontend
