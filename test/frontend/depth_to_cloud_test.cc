// DepthToCloud on synthetic depth images with known geometry.
#include "frontend/depth_to_cloud.h"

#include <gtest/gtest.h>

#include <cmath>

namespace tofslam::frontend {
namespace {

TofParameters Tof64x48() {
  TofParameters tof;
  tof.intrinsics.width_px = 64;
  tof.intrinsics.height_px = 48;
  tof.intrinsics.fx_px = 80.0;
  tof.intrinsics.fy_px = 80.0;
  tof.intrinsics.cx_px = 31.5;
  tof.intrinsics.cy_px = 23.5;
  tof.depth_scale_per_m = 1000.0;
  tof.min_range_m = 0.1;
  tof.max_range_m = 7.0;
  return tof;
}

// Renders the plane n.p = d (camera frame) as z-depth, using the exact inverse distortion via
// DepthToCloud's own projection model: for each pixel, undistort numerically by Newton search.
DepthFrame RenderPlane(const TofParameters& tof, const Eigen::Vector3d& n, double dist) {
  const CameraIntrinsics& K = tof.intrinsics;
  DepthFrame f;
  f.depth = ImageU16(K.width_px, K.height_px);
  for (int v = 0; v < K.height_px; ++v) {
    for (int u = 0; u < K.width_px; ++u) {
      // Find normalized (x, y) with ProjectNormalized(x, y) == (u, v) by Gauss-Newton.
      Eigen::Vector2d xy((u - K.cx_px) / K.fx_px, (v - K.cy_px) / K.fy_px);
      for (int it = 0; it < 30; ++it) {
        const Eigen::Vector2d r = ProjectNormalized(K, xy.x(), xy.y()) - Eigen::Vector2d(u, v);
        Eigen::Matrix2d J;
        const double h = 1e-7;
        J.col(0) = (ProjectNormalized(K, xy.x() + h, xy.y()) - ProjectNormalized(K, xy.x(), xy.y())) / h;
        J.col(1) = (ProjectNormalized(K, xy.x(), xy.y() + h) - ProjectNormalized(K, xy.x(), xy.y())) / h;
        xy -= J.inverse() * r;
      }
      const Eigen::Vector3d ray(xy.x(), xy.y(), 1.0);
      const double z = dist / n.dot(ray);
      if (z > 0 && z < 60) f.depth.at(u, v) = static_cast<uint16_t>(std::lround(z * 1000.0));
    }
  }
  return f;
}

TEST(DepthToCloud, FrontoParallelWallGivesPointsOnPlaneAndNormalsToCamera) {
  const TofParameters tof = Tof64x48();
  const DepthFrame f = RenderPlane(tof, Eigen::Vector3d(0, 0, 1), 2.0);
  const PointCloud c = DepthToCloud(f, tof, DepthToCloudConfig());
  ASSERT_EQ(c.width, 64);
  ASSERT_EQ(c.height, 48);
  ASSERT_EQ(c.size(), 64u * 48u);
  ASSERT_TRUE(c.has_normals());
  for (size_t i = 0; i < c.size(); ++i) {
    EXPECT_NEAR(c.points[i].z(), 2.0, 1e-3);
    EXPECT_GT(-c.normals[i].z(), 0.999);
    const int u = c.pixel_index[i] % c.width, v = c.pixel_index[i] / c.width;
    EXPECT_NEAR(c.points[i].x(), (u - 31.5) / 80.0 * 2.0, 1e-3);
    EXPECT_NEAR(c.points[i].y(), (v - 23.5) / 80.0 * 2.0, 1e-3);
  }
}

TEST(DepthToCloud, DistortedSlantedPlaneIsUndistorted) {
  TofParameters tof = Tof64x48();
  tof.intrinsics.distortion = {-0.25, 0.08, 0.001, -0.002, 0.0};
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  const DepthFrame f = RenderPlane(tof, n, 1.5);
  const PointCloud c = DepthToCloud(f, tof, DepthToCloudConfig());
  ASSERT_GT(c.size(), 3000u);
  for (size_t i = 0; i < c.size(); ++i) {
    EXPECT_NEAR(n.dot(c.points[i].cast<double>()), 1.5, 2e-3);  // 1 mm depth quantization
    EXPECT_GT(-n.dot(c.normals[i].cast<double>()), 0.99);
  }
  // Without undistortion the points would bend away from the plane: check that they do.
  TofParameters plain = tof;
  plain.intrinsics.distortion = {0, 0, 0, 0, 0};
  const PointCloud wrong = DepthToCloud(f, plain, DepthToCloudConfig());
  double worst = 0;
  for (const auto& p : wrong.points) worst = std::max(worst, std::abs(n.dot(p.cast<double>()) - 1.5));
  EXPECT_GT(worst, 0.01);
}

TEST(DepthToCloud, FlyingPixelsBetweenTwoSurfacesAreRemoved) {
  const TofParameters tof = Tof64x48();
  DepthFrame f;
  f.depth = ImageU16(64, 48);
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u) f.depth.at(u, v) = u < 32 ? 1000 : 3000;
  for (int v = 0; v < 48; ++v) f.depth.at(32, v) = 2000;  // mixed pixels on the edge
  const PointCloud c = DepthToCloud(f, tof, DepthToCloudConfig());
  for (size_t i = 0; i < c.size(); ++i) {
    EXPECT_GT(std::abs(c.points[i].z() - 2.0f), 0.5f) << "flying pixel kept";
    EXPECT_TRUE(std::isfinite(c.points[i].norm()));
  }
  EXPECT_GT(c.size(), 40u * 48u);
  DepthToCloudConfig off;
  off.flying_pixel_window_px = 0;
  off.compute_normals = false;  // the edge column has no same-surface neighbour along x
  EXPECT_EQ(DepthToCloud(f, tof, off).size(), 64u * 48u);
}

TEST(DepthToCloud, RangeAmplitudeAndInvalidPixels) {
  const TofParameters tof = Tof64x48();
  DepthFrame f;
  f.depth = ImageU16(64, 48, 2000);
  f.amplitude = ImageU16(64, 48, 500);
  f.depth.at(10, 10) = 0;
  f.depth.at(20, 20) = 65535;  // beyond max range
  f.depth.at(30, 30) = 50;     // closer than min range
  f.amplitude.at(40, 40) = 10;
  DepthToCloudConfig cfg;
  cfg.flying_pixel_window_px = 0;
  cfg.compute_normals = false;
  cfg.amplitude_threshold = 100;
  const PointCloud c = DepthToCloud(f, tof, cfg);
  EXPECT_EQ(c.size(), 64u * 48u - 4u);
  EXPECT_FALSE(c.has_normals());
  for (int idx : c.pixel_index) {
    EXPECT_NE(idx, 10 * 64 + 10);
    EXPECT_NE(idx, 40 * 64 + 40);
  }
}

TEST(DepthToCloud, DecimationHalvesTheGridAndKeepsGeometry) {
  TofParameters tof = Tof64x48();
  const Eigen::Vector3d n = Eigen::Vector3d(-0.2, 0.1, 1.0).normalized();
  const DepthFrame f = RenderPlane(tof, n, 2.0);
  DepthToCloudConfig cfg;
  cfg.decimation = 4;
  const PointCloud c = DepthToCloud(f, tof, cfg);
  EXPECT_EQ(c.width, 16);
  EXPECT_EQ(c.height, 12);
  ASSERT_EQ(c.size(), 16u * 12u);
  const CameraIntrinsics Kd = DecimatedIntrinsics(tof.intrinsics, 4);
  for (size_t i = 0; i < c.size(); ++i) {
    // Lower-median sampling: the point lies on the plane within one block's depth variation.
    EXPECT_NEAR(n.dot(c.points[i].cast<double>()), 2.0, 0.02);
    const Eigen::Vector3d p = c.points[i].cast<double>();
    const Eigen::Vector2d uv = ProjectNormalized(Kd, p.x() / p.z(), p.y() / p.z());
    EXPECT_NEAR(uv.x(), c.pixel_index[i] % 16, 1e-3);
    EXPECT_NEAR(uv.y(), c.pixel_index[i] / 16, 1e-3);
  }
}

TEST(DepthToCloud, BadInputGivesEmptyCloudWithReason) {
  const TofParameters tof = Tof64x48();
  std::string why;
  DepthFrame wrong_size;
  wrong_size.depth = ImageU16(32, 24, 1000);
  EXPECT_TRUE(DepthToCloud(wrong_size, tof, DepthToCloudConfig(), &why).empty());
  EXPECT_NE(why.find("size"), std::string::npos);
  DepthFrame zeros;
  zeros.depth = ImageU16(64, 48, 0);
  EXPECT_TRUE(DepthToCloud(zeros, tof, DepthToCloudConfig(), &why).empty());
  EXPECT_FALSE(why.empty());
  DepthToCloudConfig bad;
  bad.decimation = 0;
  EXPECT_FALSE(bad.Validate().empty());
  EXPECT_TRUE(DepthToCloud(zeros, tof, bad, &why).empty());
  EXPECT_NE(why.find("decimation"), std::string::npos);
}

}  // namespace
}  // namespace tofslam::frontend
