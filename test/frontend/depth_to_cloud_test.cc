// DepthToCloud on synthetic depth images with known geometry.
#include "frontend/depth_to_cloud.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "frontend/camera_projection.h"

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
      // Find normalized (x, y) with DistortNormalized(x, y) == (u, v) by Gauss-Newton.
      Eigen::Vector2d xy((u - K.cx_px) / K.fx_px, (v - K.cy_px) / K.fy_px);
      for (int it = 0; it < 30; ++it) {
        const Eigen::Vector2d r = DistortNormalized(K, xy) - Eigen::Vector2d(u, v);
        Eigen::Matrix2d J;
        const double h = 1e-7;
        J.col(0) =
            (DistortNormalized(K, xy + Eigen::Vector2d(h, 0.0)) - DistortNormalized(K, xy)) / h;
        J.col(1) =
            (DistortNormalized(K, xy + Eigen::Vector2d(0.0, h)) - DistortNormalized(K, xy)) / h;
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
  for (const auto& p : wrong.points)
    worst = std::max(worst, std::abs(n.dot(p.cast<double>()) - 1.5));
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

// A ToF silhouette: a wall at 1.75 m on the left, no return on the right (a far background), and
// on the edge column the mixed pixel a PMD camera gives there, 13 mm behind the wall (its phase
// mixes the background's weak return in; measured in the simulator at a box's edge). The jump
// test cannot see it (its only valid neighbours are on the wall); the plane fits around it would
// carry its error over to the pixels next to it. With the amplitude image it is dropped, and
// every point stays on the wall.
TEST(DepthToCloud, MixedPixelsNextToNoReturnAreDroppedWithAnAmplitudeImage) {
  const TofParameters tof = Tof64x48();
  DepthFrame f;
  f.depth = ImageU16(64, 48, 0);
  f.amplitude = ImageU16(64, 48, 3);  // the background: a return too weak to measure
  for (int v = 0; v < 48; ++v) {
    for (int u = 0; u < 40; ++u) f.depth.at(u, v) = 1750, f.amplitude.at(u, v) = 400;
    f.depth.at(40, v) = 1763, f.amplitude.at(40, v) = 200;
  }
  const auto worst_off_wall_mm = [](const PointCloud& c) {
    double worst = 0;
    for (const Eigen::Vector3f& p : c.points) worst = std::max(worst, std::abs(p.z() - 1.75) * 1e3);
    return worst;
  };
  const PointCloud with = DepthToCloud(f, tof, DepthToCloudConfig());
  ASSERT_GT(with.size(), 30u * 48u);
  EXPECT_LT(worst_off_wall_mm(with), 0.5);
  for (int idx : with.pixel_index) EXPECT_LT(idx % 64, 40);
  DepthToCloudConfig off;
  off.flying_pixel_next_to_no_return = false;
  const PointCloud without = DepthToCloud(f, tof, off);
  EXPECT_GT(worst_off_wall_mm(without), 3.0);
  f.amplitude = ImageU16();  // no amplitude image (structured light): holes say nothing
  EXPECT_EQ(DepthToCloud(f, tof, DepthToCloudConfig()).size(), without.size());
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
    const Eigen::Vector2d uv = DistortNormalized(Kd, p.head<2>() / p.z());
    EXPECT_NEAR(uv.x(), c.pixel_index[i] % 16, 1e-3);
    EXPECT_NEAR(uv.y(), c.pixel_index[i] / 16, 1e-3);
  }
}

// Range noise moves points along their rays; a least-squares plane fit then tilts the normal away
// from the truth (by about 0.7 deg here: 45 deg incidence, 15 mm noise, 7x7 window at 2 m). The
// line-of-sight correction removes that bias: the mean normal over the plane matches the truth.
TEST(DepthToCloud, LineOfSightNormalsAreUnbiasedUnderRangeNoise) {
  const TofParameters tof = Tof64x48();
  const Eigen::Vector3d n = Eigen::Vector3d(0.7, 0.0, 0.7).normalized();  // facing the camera: -n
  double bias_lsq = 0, bias_los = 0;
  for (uint32_t seed : {1u, 2u, 3u}) {
    DepthFrame f = RenderPlane(tof, n, 2.0);
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, 15.0);  // mm of z, i.e. along the ray
    for (auto& d : f.depth.data)
      if (d > 0) d = static_cast<uint16_t>(std::lround(d + noise(rng)));
    DepthToCloudConfig lsq, los;
    lsq.line_of_sight_normals = false;
    lsq.project_to_local_plane = los.project_to_local_plane = false;
    los.line_of_sight_normals = true;
    auto mean_normal_error_deg = [&](const DepthToCloudConfig& c) {
      const PointCloud cloud = DepthToCloud(f, tof, c);
      Eigen::Vector3d m = Eigen::Vector3d::Zero();
      for (const auto& q : cloud.normals) m += q.cast<double>();
      return std::acos(std::min(1.0, m.normalized().dot(-n))) * 180 / M_PI;
    };
    bias_lsq += mean_normal_error_deg(lsq) / 3;
    bias_los += mean_normal_error_deg(los) / 3;
  }
  std::printf("mean normal error: least squares %.3f deg, line of sight %.3f deg\n", bias_lsq,
              bias_los);
  EXPECT_GT(bias_lsq, 0.5);
  EXPECT_LT(bias_los, 0.35 * bias_lsq);
}

// The crease test (max_surface_variation): looking into a room corner, the pixels whose fit
// window straddles both walls lose their points; the walls away from the crease keep all of theirs.
TEST(DepthToCloud, CreasePixelsAreDroppedByTheSurfaceVariationTest) {
  const TofParameters tof = Tof64x48();
  const DepthFrame front = RenderPlane(tof, Eigen::Vector3d(0, 0, 1), 2.0);  // z = 2 m
  DepthFrame f = RenderPlane(tof, Eigen::Vector3d(1, 0, 0), 0.5);            // x = 0.5 m
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 3.0);  // mm
  for (size_t i = 0; i < f.depth.data.size(); ++i) {
    uint16_t& d = f.depth.data[i];
    if (d == 0 || front.depth.data[i] < d) d = front.depth.data[i];  // the nearer wall is seen
    d = static_cast<uint16_t>(std::lround(d + noise(rng)));
  }
  const double crease_u = tof.intrinsics.cx_px + tof.intrinsics.fx_px * 0.5 / 2.0;  // 51.5
  DepthToCloudConfig off, on;
  on.max_surface_variation = 0.05;
  auto columns = [&](const DepthToCloudConfig& c, double min_du, double max_du) {
    int n = 0;
    for (int i : DepthToCloud(f, tof, c).pixel_index) {
      const double du = std::abs(i % tof.intrinsics.width_px - crease_u);
      n += du >= min_du && du <= max_du;
    }
    return n;
  };
  const int H = tof.intrinsics.height_px;
  const int beside_crease = columns(off, 0.0, 1.0);  // the two columns beside it
  EXPECT_GT(beside_crease, H);
  EXPECT_LT(columns(on, 0.0, 1.0), beside_crease / 10);
  EXPECT_EQ(columns(on, 4.0, 100.0), columns(off, 4.0, 100.0));
  EXPECT_GT(columns(on, 4.0, 100.0), 40 * H);
  on.max_surface_variation = 0.5;
  EXPECT_FALSE(on.Validate().empty());
}

// Points moved onto their local planes: on a noisy slanted plane the scatter across the surface
// drops by the window's averaging and each point stays on its own pixel ray; at a noise-free
// 90-degree corner (the worst case: the fit window straddles both faces) the move stays small.
TEST(DepthToCloud, PointsOnTheirLocalPlanesAreLessNoisyAndStayOnTheirPixels) {
  const TofParameters tof = Tof64x48();
  const Eigen::Vector3d n = Eigen::Vector3d(0.25, -0.15, 1.0).normalized();
  DepthFrame f = RenderPlane(tof, n, 2.0);
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 10.0);  // mm
  for (auto& d : f.depth.data)
    if (d > 0) d = static_cast<uint16_t>(std::lround(d + noise(rng)));
  DepthToCloudConfig planes, measured;
  planes.project_to_local_plane = true;
  measured.project_to_local_plane = false;
  const PointCloud raw = DepthToCloud(f, tof, measured);
  const PointCloud c = DepthToCloud(f, tof, planes);
  ASSERT_EQ(raw.size(), c.size());
  ASSERT_GT(c.size(), 2500u);
  auto rms_from_plane = [&](const PointCloud& cloud) {
    double s = 0;
    for (const auto& p : cloud.points) s += std::pow(n.dot(p.cast<double>()) - 2.0, 2);
    return std::sqrt(s / cloud.size());
  };
  const double rms_raw = rms_from_plane(raw), rms = rms_from_plane(c);
  EXPECT_GT(rms_raw, 0.008);
  EXPECT_LT(rms, 0.35 * rms_raw) << "raw " << rms_raw << " m, on local planes " << rms << " m";
  for (size_t i = 0; i < c.size(); ++i) {
    ASSERT_EQ(c.pixel_index[i], raw.pixel_index[i]);
    const Eigen::Vector3d p = c.points[i].cast<double>();
    EXPECT_NEAR((p.x() / p.z()) * 80.0 + 31.5, c.pixel_index[i] % 64, 1e-3);
    EXPECT_NEAR((p.y() / p.z()) * 80.0 + 23.5, c.pixel_index[i] / 64, 1e-3);
  }

  // A convex 90-degree corner 2 m away (two planes meeting at x = 0), no noise.
  DepthFrame corner;
  corner.depth = ImageU16(64, 48);
  const Eigen::Vector3d na = Eigen::Vector3d(1, 0, 1).normalized(),
                        nb = Eigen::Vector3d(-1, 0, 1).normalized();
  const double da = na.dot(Eigen::Vector3d(0, 0, 2)), db = nb.dot(Eigen::Vector3d(0, 0, 2));
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u) {
      const Eigen::Vector3d ray((u - 31.5) / 80.0, (v - 23.5) / 80.0, 1.0);
      const double z = std::min(da / na.dot(ray), db / nb.dot(ray));  // the nearer face
      corner.depth.at(u, v) = static_cast<uint16_t>(std::lround(z * 1000.0));
    }
  const PointCloud cc = DepthToCloud(corner, tof, planes);
  ASSERT_GT(cc.size(), 2500u);
  // Within the fit window (3 px) of the crease the corner is rounded by up to a pixel footprint
  // (2.5 cm at 2 m); further away every point stays on its face (1 mm depth quantization).
  double worst_near = 0, worst_far = 0;
  for (size_t i = 0; i < cc.size(); ++i) {
    const Eigen::Vector3d q = cc.points[i].cast<double>();
    const double d = std::min(std::abs(na.dot(q) - da), std::abs(nb.dot(q) - db));
    const int u = cc.pixel_index[i] % 64;
    double& worst = std::abs(u - 31.5) <= 3.5 ? worst_near : worst_far;
    worst = std::max(worst, d);
  }
  EXPECT_LT(worst_near, 0.025);
  EXPECT_LT(worst_far, 0.002);
  std::printf(
      "plane: raw %.1f mm -> %.1f mm; corner: worst %.1f mm near the crease, %.1f mm away\n",
      rms_raw * 1000, rms * 1000, worst_near * 1000, worst_far * 1000);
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
