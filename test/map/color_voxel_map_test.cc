// ColorVoxelMap on a synthetic coloured wall seen from a known camera pose: occupancy along the
// rays (occupied on the wall, free in front, unknown behind), colour means, config validation.
#include "map/color_voxel_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace tofslam::map {
namespace {

// A wall plane z_cam = depth filling a pinhole camera's view (width x height pixels, about 40 x
// 30 degrees like the PMD camera), in the camera frame, all points one colour.
PointCloud WallCloud(int width, int height, double depth, std::array<uint8_t, 3> rgb) {
  PointCloud cloud;
  const double fx = (width / 2.0) / std::tan(20.0 * M_PI / 180.0);
  const double fy = (height / 2.0) / std::tan(15.0 * M_PI / 180.0);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const double x = (u + 0.5 - width / 2.0) / fx * depth;
      const double y = (v + 0.5 - height / 2.0) / fy * depth;
      cloud.points.emplace_back(static_cast<float>(x), static_cast<float>(y),
                                static_cast<float>(depth));
      cloud.colors.push_back(rgb);
      cloud.pixel_index.push_back(v * width + u);
    }
  }
  cloud.width = width;
  cloud.height = height;
  return cloud;
}

// The camera at (0, 0, 1) looking along world +x (optical z -> world x, optical x -> world -y,
// optical y -> world -z): a wall 2.02 m ahead is the plane x = 2.02 (mid-voxel at 5 cm).
Eigen::Isometry3d CameraLookingAlongX() {
  Eigen::Matrix3d R_world_cam;
  R_world_cam << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_world_cam;
  T.translation() = Eigen::Vector3d(0.0, 0.0, 1.0);
  return T;
}

TEST(VoxelMapConfig, ValidateNamesTheBadField) {
  EXPECT_EQ(VoxelMapConfig{}.Validate(), "");
  VoxelMapConfig c;
  c.resolution_m = 0.0;
  EXPECT_NE(c.Validate().find("resolution_m"), std::string::npos);
  c = VoxelMapConfig{};
  c.prob_hit = 0.4;
  EXPECT_NE(c.Validate().find("prob_hit"), std::string::npos);
  c = VoxelMapConfig{};
  c.prob_miss = 0.6;
  EXPECT_NE(c.Validate().find("prob_miss"), std::string::npos);
  c = VoxelMapConfig{};
  c.max_range_m = std::nan("");
  EXPECT_NE(c.Validate().find("max_range_m"), std::string::npos);
  c = VoxelMapConfig{};
  c.clamp_max = 1.0;
  EXPECT_NE(c.Validate().find("clamp_max"), std::string::npos);
  EXPECT_THROW(ColorVoxelMap{c}, std::invalid_argument);
}

TEST(ColorVoxelMap, WallIsOccupiedSpaceInFrontFreeBehindUnknown) {
  for (bool discretize : {true, false}) {
    VoxelMapConfig config;
    config.discretize = discretize;
    ColorVoxelMap map(config);
    EXPECT_EQ(map.Query({1.0, 0.0, 1.0}), ColorVoxelMap::Occupancy::kUnknown);
    const InsertResult r =
        map.Insert(WallCloud(64, 48, 2.02, {200, 40, 10}), CameraLookingAlongX());
    EXPECT_EQ(r.points_used, 64u * 48u);
    EXPECT_EQ(r.points_invalid, 0u);
    EXPECT_EQ(r.points_beyond_range, 0u);
    EXPECT_GT(r.colored_voxels, 0u);

    // On the wall near the optical axis (the wall spans |y| < 0.72 m, |z - 1| < 0.53 m).
    for (double y : {-0.5, -0.2, 0.0, 0.3, 0.5}) {
      for (double z : {0.6, 1.0, 1.4}) {
        EXPECT_EQ(map.Query({2.02, y, z}), ColorVoxelMap::Occupancy::kOccupied)
            << "discretize " << discretize << " y " << y << " z " << z;
        // Between camera and wall, along the ray to that wall point (stay a voxel off the wall).
        for (double s : {0.2, 0.5, 0.8, 0.95}) {
          const Eigen::Vector3d p = Eigen::Vector3d(0, 0, 1) +
                                    s * (Eigen::Vector3d(2.02, y, z) - Eigen::Vector3d(0, 0, 1));
          EXPECT_EQ(map.Query(p), ColorVoxelMap::Occupancy::kFree) << p.transpose();
        }
        // Behind the wall: never observed.
        EXPECT_EQ(map.Query({2.3, y, z}), ColorVoxelMap::Occupancy::kUnknown);
      }
    }
    // Outside the field of view (beside and above the camera).
    EXPECT_EQ(map.Query({1.0, 1.5, 1.0}), ColorVoxelMap::Occupancy::kUnknown);
    EXPECT_EQ(map.Query({1.0, 0.0, 2.0}), ColorVoxelMap::Occupancy::kUnknown);

    // Every occupied voxel lies on the plane x = 2 and carries the wall's colour.
    const std::vector<OccupiedVoxel> voxels = map.OccupiedVoxels();
    ASSERT_GT(voxels.size(), 200u);
    for (const OccupiedVoxel& v : voxels) {
      EXPECT_DOUBLE_EQ(v.center_m.x(), 2.025);
      EXPECT_DOUBLE_EQ(v.size_m, 0.05);
      EXPECT_TRUE(v.colored);
      EXPECT_EQ(v.rgb, (std::array<uint8_t, 3>{200, 40, 10}));
    }
    const MapStats stats = map.Stats();
    EXPECT_EQ(stats.occupied_voxels, voxels.size());
    EXPECT_EQ(stats.known_voxels, stats.occupied_voxels + stats.free_voxels);
    EXPECT_GT(stats.free_voxels, 10 * stats.occupied_voxels);
    EXPECT_NEAR(stats.known_volume_m3, stats.known_voxels * 0.05 * 0.05 * 0.05, 1e-9);
    EXPECT_GE(stats.volume_m3, stats.known_volume_m3);
    EXPECT_LE(stats.min_m.x(), 0.0);
    EXPECT_NEAR(stats.max_m.x(), 2.05, 1e-6);
    EXPECT_GT(stats.memory_bytes, 0u);
  }
}

TEST(ColorVoxelMap, TwoInsertionsOfDifferentColoursGiveTheMean) {
  ColorVoxelMap map(VoxelMapConfig{});
  map.Insert(WallCloud(64, 48, 2.02, {200, 40, 10}), CameraLookingAlongX());
  map.Insert(WallCloud(64, 48, 2.02, {100, 240, 31}), CameraLookingAlongX());
  const std::vector<OccupiedVoxel> voxels = map.OccupiedVoxels();
  ASSERT_FALSE(voxels.empty());
  for (const OccupiedVoxel& v : voxels) {
    EXPECT_EQ(v.rgb, (std::array<uint8_t, 3>{150, 140, 21})) << v.center_m.transpose();
  }
  // The mean weighs every point, not every insertion: a third insertion of the second colour.
  map.Insert(WallCloud(64, 48, 2.02, {100, 240, 31}), CameraLookingAlongX());
  const OccupiedVoxel v = map.OccupiedVoxels().front();
  EXPECT_EQ(v.rgb, (std::array<uint8_t, 3>{133, 173, 24}));  // (200 + 2*100) / 3, ...
}

TEST(ColorVoxelMap, PointsBeyondMaxRangeOnlyClearFreeSpaceUpToMaxRange) {
  VoxelMapConfig config;
  config.max_range_m = 1.5;
  ColorVoxelMap map(config);
  const InsertResult r = map.Insert(WallCloud(16, 12, 3.0, {1, 2, 3}), CameraLookingAlongX());
  EXPECT_EQ(r.points_beyond_range, r.points_used);
  EXPECT_TRUE(map.OccupiedVoxels().empty());
  EXPECT_EQ(map.Query({1.0, 0.0, 1.0}), ColorVoxelMap::Occupancy::kFree);
  EXPECT_EQ(map.Query({1.6, 0.0, 1.0}), ColorVoxelMap::Occupancy::kUnknown);
  EXPECT_EQ(map.Query({3.0, 0.0, 1.0}), ColorVoxelMap::Occupancy::kUnknown);
}

TEST(ColorVoxelMap, InvalidPointsAreSkippedAndUncolouredCloudsWork) {
  PointCloud cloud = WallCloud(16, 12, 2.0, {9, 9, 9});
  cloud.colors.clear();  // uncoloured
  cloud.points[0] = Eigen::Vector3f::Zero();
  cloud.points[1] = Eigen::Vector3f(std::nanf(""), 0.f, 1.f);
  cloud.points[2] = Eigen::Vector3f(INFINITY, 0.f, 1.f);
  ColorVoxelMap map(VoxelMapConfig{});
  const InsertResult r = map.Insert(cloud, CameraLookingAlongX());
  EXPECT_EQ(r.points_invalid, 3u);
  EXPECT_EQ(r.points_used, cloud.size() - 3);
  EXPECT_EQ(r.colored_voxels, 0u);
  const auto voxels = map.OccupiedVoxels();
  ASSERT_FALSE(voxels.empty());
  for (const auto& v : voxels) EXPECT_FALSE(v.colored);
  // An empty cloud changes nothing.
  const size_t known = map.Stats().known_voxels;
  map.Insert(PointCloud{}, CameraLookingAlongX());
  EXPECT_EQ(map.Stats().known_voxels, known);
  EXPECT_EQ(map.Query({std::nan(""), 0, 0}), ColorVoxelMap::Occupancy::kUnknown);
}

TEST(ColorVoxelMap, PrunedNodesAreExpandedToLeafVoxels) {
  // A solid 8 x 8 x 8 block of hits saturates and OctoMap prunes it into a few big nodes; the
  // voxel list must still give every 5 cm leaf.
  VoxelMapConfig config;
  ColorVoxelMap map(config);
  PointCloud cloud;
  const double res = config.resolution_m;
  // Cube aligned to the voxel grid, away from the camera at the origin.
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j)
      for (int k = 0; k < 8; ++k) {
        cloud.points.emplace_back(static_cast<float>((i + 0.5) * res + 0.8),
                                  static_cast<float>((j + 0.5) * res + 0.8),
                                  static_cast<float>((k + 0.5) * res + 0.8));
        cloud.colors.push_back({static_cast<uint8_t>(10 * i), 7, 7});
      }
  for (int n = 0; n < 10; ++n) map.Insert(cloud, Eigen::Isometry3d::Identity());
  const auto voxels = map.OccupiedVoxels();
  // Every cube voxel is an end point of the same scan, so OctoMap never clears one (occupied wins).
  EXPECT_EQ(voxels.size(), 512u);
  double largest_occupied_node_m = 0.0;
  map.ForEachKnownNode([&](const Eigen::Vector3d&, double size, bool occupied) {
    if (occupied) largest_occupied_node_m = std::max(largest_occupied_node_m, size);
  });
  EXPECT_NEAR(largest_occupied_node_m, 8 * res, 1e-9);  // the block really was pruned
  EXPECT_EQ(map.Stats().occupied_voxels, voxels.size());
  for (const auto& v : voxels) {
    EXPECT_DOUBLE_EQ(v.size_m, res);
    const int i = static_cast<int>(std::floor((v.center_m.x() - 0.8) / res));
    ASSERT_GE(i, 0);
    ASSERT_LT(i, 8);
    EXPECT_EQ(v.rgb[0], 10 * i);  // per-leaf colour survives pruning
  }
}

}  // namespace
}  // namespace tofslam::map
