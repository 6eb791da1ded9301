// slam_live's mapping thread: after a correction the live map is the map of the stored keyframe
// clouds at their corrected poses, as if built from them in the first place; clouds that arrive
// during a rebuild are in it too, and a newer correction supersedes an older one.
#include "apps/pipeline/mapping_thread.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "frontend/depth_to_cloud.h"

namespace tofslam::pipeline {
namespace {

TofParameters Tof64x48() {
  TofParameters tof;
  tof.intrinsics.width_px = 64;
  tof.intrinsics.height_px = 48;
  tof.intrinsics.fx_px = tof.intrinsics.fy_px = 60.0;
  tof.intrinsics.cx_px = 31.5;
  tof.intrinsics.cy_px = 23.5;
  tof.depth_scale_per_m = 1000.0;
  tof.min_range_m = 0.1;
  tof.max_range_m = 7.0;
  return tof;
}

frontend::DepthToCloudConfig MapCloudConfig() {
  frontend::DepthToCloudConfig c;
  c.compute_normals = false;
  c.keep_points_without_normal = true;
  return c;
}

// Keyframe k sees a wall at 2 + 0.3 k m with a box in front, coloured by k.
PointCloud KeyframeCloud(const TofParameters& tof, int k) {
  DepthFrame f;
  f.depth = ImageU16(64, 48);
  for (int v = 0; v < 48; ++v) {
    for (int u = 0; u < 64; ++u) {
      const bool box = u > 10 + 3 * k && u < 30 + 3 * k && v > 12 && v < 30;
      const double z_m = box ? 1.2 : 2.0 + 0.3 * k + 0.01 * u;
      f.depth.at(u, v) = static_cast<uint16_t>(std::lround(z_m * 1000.0));
    }
  }
  PointCloud c = frontend::DepthToCloud(f, tof, MapCloudConfig());
  c.colors.assign(c.size(), {static_cast<uint8_t>(40 * k), 100, 200});
  return c;
}

Eigen::Isometry3d Pose(double x, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, 0.0, 0.1 * x);
  return T;
}

TEST(MappingThread, RebuildGivesTheMapOfTheCorrectedPoses) {
  const TofParameters tof = Tof64x48();
  MappingThreadOptions o;
  o.map.resolution_m = 0.05;
  o.rays = frontend::CloudRays(tof, MapCloudConfig());
  std::map<int64_t, Eigen::Isometry3d> first, corrected, newer;
  for (int k = 0; k < 6; ++k) {
    first[k] = Pose(0.2 * k, 0.0);
    corrected[k] = Pose(0.25 * k, 0.03 * k);
    newer[k] = Pose(0.3 * k, -0.02 * k);
  }
  MappingThread mapping(o);
  for (int k = 0; k < 4; ++k) mapping.Push(k, KeyframeCloud(tof, k), first[k]);
  mapping.Rebuild({corrected.begin(), corrected.find(4)});
  for (int k = 4; k < 6; ++k) mapping.Push(k, KeyframeCloud(tof, k), corrected[k]);
  mapping.Rebuild(newer);  // supersedes the first correction, in progress or not
  mapping.Join();

  map::ColorVoxelMap expected(o.map);
  for (int k = 0; k < 6; ++k) {
    expected.Insert(frontend::CompactCloud(KeyframeCloud(tof, k), o.rays).Expand(), newer[k]);
  }
  map::ColorVoxelMap uncorrected(o.map);
  for (int k = 0; k < 6; ++k) uncorrected.Insert(KeyframeCloud(tof, k), first[k]);
  const auto states = mapping.map().OccupiedVoxelStates();  // sorted by key
  const auto expected_states = expected.OccupiedVoxelStates();
  ASSERT_GT(states.size(), 500u);
  EXPECT_EQ(mapping.insertions(), 6u);
  EXPECT_GE(mapping.rebuilds(), 1u);
  ASSERT_EQ(states.size(), expected_states.size());
  for (size_t i = 0; i < states.size(); ++i) {
    const map::VoxelState &a = states[i], &b = expected_states[i];
    ASSERT_EQ(a.key, b.key) << i;
    ASSERT_EQ(a.rgb, b.rgb) << i;
  }
  EXPECT_NE(states.size(), uncorrected.OccupiedVoxelStates().size());
}

TEST(MappingThread, WithoutCorrectionsTheMapIsTheInsertedClouds) {
  const TofParameters tof = Tof64x48();
  MappingThreadOptions o;
  o.rays = frontend::CloudRays(tof, MapCloudConfig());
  MappingThread mapping(o);
  map::ColorVoxelMap expected(o.map);
  for (int k = 0; k < 3; ++k) {
    mapping.Push(k, KeyframeCloud(tof, k), Pose(0.2 * k, 0.0));
    expected.Insert(KeyframeCloud(tof, k), Pose(0.2 * k, 0.0));
  }
  mapping.Join();
  EXPECT_EQ(mapping.rebuilds(), 0u);
  EXPECT_EQ(mapping.map().OccupiedVoxelStates().size(), expected.OccupiedVoxelStates().size());
}

}  // namespace
}  // namespace tofslam::pipeline
