// The compact keyframe map cloud: the points come back as DepthToCloud made them to 0.125 mm along
// their rays (z-depth and radial, distorted lens, decimated, holes), the colours exactly, in 5
// bytes a point; points beyond 16 m and clouds not made along the rays are kept whole.
#include "frontend/compact_cloud.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "frontend/depth_to_cloud.h"

namespace tofslam::frontend {
namespace {

TofParameters Tof64x48() {
  TofParameters tof;
  tof.intrinsics.width_px = 64;
  tof.intrinsics.height_px = 48;
  tof.intrinsics.fx_px = 80.0;
  tof.intrinsics.fy_px = 81.0;
  tof.intrinsics.cx_px = 31.2;
  tof.intrinsics.cy_px = 23.7;
  tof.intrinsics.distortion = {-0.2, 0.05, 0.001, -0.002, 0.0};
  tof.depth_scale_per_m = 1000.0;
  tof.min_range_m = 0.1;
  tof.max_range_m = 7.0;
  return tof;
}

// A smooth scene (a slanted wall and a box in front of it, 1-5 m) with holes at random.
DepthFrame SceneDepth(const TofParameters& tof, std::mt19937* rng) {
  std::uniform_int_distribution<int> hole(0, 9);
  DepthFrame f;
  f.depth = ImageU16(tof.intrinsics.width_px, tof.intrinsics.height_px);
  for (int v = 0; v < f.depth.height; ++v) {
    for (int u = 0; u < f.depth.width; ++u) {
      const bool box = u > 20 && u < 40 && v > 15 && v < 35;
      const double z_m = box ? 1.5 + 0.004 * u : 3.0 + 0.03 * u + 0.01 * v;
      f.depth.at(u, v) = hole(*rng) == 0 ? 0 : static_cast<uint16_t>(std::lround(z_m * 1000.0));
    }
  }
  return f;
}

void Colour(PointCloud* c, std::mt19937* rng) {
  std::uniform_int_distribution<int> byte(0, 255);
  c->colors.resize(c->size());
  for (auto& rgb : c->colors)
    rgb = {static_cast<uint8_t>(byte(*rng)), static_cast<uint8_t>(byte(*rng)),
           static_cast<uint8_t>(byte(*rng))};
}

DepthToCloudConfig MapCloudConfig(int decimation, bool radial) {
  DepthToCloudConfig c;
  c.compute_normals = false;
  c.keep_points_without_normal = true;
  c.decimation = decimation;
  c.depth_is_radial = radial;
  return c;
}

TEST(CompactCloud, GivesDepthToCloudsPointsAndColoursBackInFiveBytesAPoint) {
  const TofParameters tof = Tof64x48();
  std::mt19937 rng(7);
  for (int decimation : {1, 2}) {
    const DepthToCloudConfig config = MapCloudConfig(decimation, false);
    const PointCloud cloud = [&] {
      PointCloud c = DepthToCloud(SceneDepth(tof, &rng), tof, config);
      Colour(&c, &rng);
      return c;
    }();
    ASSERT_GT(cloud.size(), 1000u / (decimation * decimation));
    const CompactCloud compact(cloud, CloudRays(tof, config));
    const PointCloud back = compact.Expand();
    ASSERT_EQ(back.size(), cloud.size());
    const std::vector<Eigen::Vector3f>& rays = *CloudRays(tof, config);
    for (size_t k = 0; k < cloud.size(); ++k) {
      const float along = 0.125e-3f * rays[cloud.pixel_index[k]].norm() + 1e-6f;
      ASSERT_LE((back.points[k] - cloud.points[k]).norm(), along)
          << "point " << k << ", decimation " << decimation;
      ASSERT_EQ(back.colors[k], cloud.colors[k]);
    }
    // 2 bytes of distance and 3 of colour a point, one bit a pixel, and the object.
    const size_t grid = static_cast<size_t>(cloud.width) * cloud.height;
    EXPECT_LE(compact.MemoryBytes(), 5 * cloud.size() + grid / 8 + 8 + sizeof(CompactCloud));
  }
}

TEST(CompactCloud, RadialRaysAndFarPoints) {
  const TofParameters tof = Tof64x48();
  std::mt19937 rng(11);
  const DepthToCloudConfig config = MapCloudConfig(1, true);
  PointCloud cloud = DepthToCloud(SceneDepth(tof, &rng), tof, config);
  ASSERT_GT(cloud.size(), 1000u);
  Colour(&cloud, &rng);
  const Eigen::Vector3f far = cloud.points[10] * (20.0f / cloud.points[10].norm());
  cloud.points[10] = far;  // 20 m along its ray: beyond the 16.38 m of the steps
  const CompactCloud compact(cloud, CloudRays(tof, config));
  const PointCloud back = compact.Expand();
  ASSERT_EQ(back.size(), cloud.size());
  EXPECT_EQ(back.points.back(), far);  // kept whole, last
  EXPECT_EQ(back.colors.back(), cloud.colors[10]);
  for (size_t k = 0, j = 0; k < cloud.size(); ++k) {
    if (k == 10) continue;
    ASSERT_LE((back.points[j] - cloud.points[k]).norm(), 0.13e-3f) << k;  // unit rays
    ASSERT_EQ(back.colors[j], cloud.colors[k]);
    ++j;
  }
  EXPECT_LT(compact.MemoryBytes(), 5 * cloud.size() + 1000);
}

TEST(CompactCloud, CloudsNotMadeAlongTheRaysAreKeptWhole) {
  const TofParameters tof = Tof64x48();
  std::mt19937 rng(3);
  const DepthToCloudConfig config = MapCloudConfig(1, false);
  PointCloud moved = DepthToCloud(SceneDepth(tof, &rng), tof, config);
  Colour(&moved, &rng);
  ASSERT_GT(moved.size(), 1000u);
  for (Eigen::Vector3f& p : moved.points) p.x() += 0.01f;  // off its pixel's ray
  PointCloud unorganized = moved;
  unorganized.pixel_index.clear();
  for (const PointCloud& cloud : {moved, unorganized}) {
    const PointCloud back = CompactCloud(cloud, CloudRays(tof, config)).Expand();
    ASSERT_EQ(back.points, cloud.points);
    ASSERT_EQ(back.colors, cloud.colors);
  }
  EXPECT_TRUE(CompactCloud(PointCloud(), CloudRays(tof, config)).Expand().empty());
}

}  // namespace
}  // namespace tofslam::frontend
