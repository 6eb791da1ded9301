// The one camera model (frontend/camera_projection.h) against OpenCV's: distortion against
// cv::projectPoints, undistortion against cv::undistortPoints, and the round trip.
#include "frontend/camera_projection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <random>
#include <vector>

namespace tofslam::frontend {
namespace {

CameraIntrinsics Lens() {
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx_px = 525.0;
  k.fy_px = 520.0;
  k.cx_px = 319.5;
  k.cy_px = 241.0;
  k.distortion = {-0.28, 0.09, 0.0012, -0.0008, -0.01};  // a wide-angle webcam
  return k;
}

TEST(CameraProjection, MatchesOpenCvBothWays) {
  const CameraIntrinsics k = Lens();
  const cv::Matx33d K(k.fx_px, 0, k.cx_px, 0, k.fy_px, k.cy_px, 0, 0, 1);
  const std::vector<double> dist(k.distortion.begin(), k.distortion.end());
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.0, 640.0), v(0.0, 480.0);
  std::vector<cv::Point2d> pixels;
  for (int i = 0; i < 300; ++i) pixels.emplace_back(u(rng), v(rng));
  std::vector<cv::Point2d> normalized;
  cv::undistortPoints(
      pixels, normalized, K, dist, cv::noArray(), cv::noArray(),
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-14));
  std::vector<cv::Point3d> rays;
  for (const cv::Point2d& p : normalized) rays.emplace_back(p.x, p.y, 1.0);
  std::vector<cv::Point2d> reprojected;
  cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dist, reprojected);
  for (size_t i = 0; i < pixels.size(); ++i) {
    const Eigen::Vector2d px(pixels[i].x, pixels[i].y);
    const Eigen::Vector2d xy = UndistortPixel(k, px);
    EXPECT_NEAR(xy.x(), normalized[i].x, 1e-9) << i;
    EXPECT_NEAR(xy.y(), normalized[i].y, 1e-9) << i;
    const Eigen::Vector2d back = DistortNormalized(k, Eigen::Vector2d(rays[i].x, rays[i].y));
    EXPECT_NEAR(back.x(), reprojected[i].x, 1e-9) << i;
    EXPECT_NEAR(back.y(), reprojected[i].y, 1e-9) << i;
    EXPECT_LT((DistortNormalized(k, xy) - px).norm(), 1e-6) << i;  // round trip
  }
}

TEST(CameraProjection, UndistortionReportsWhereItDoesNotConverge) {
  const CameraIntrinsics k = Lens();
  Eigen::Vector2d xy;
  EXPECT_TRUE(UndistortCoordinates(k.distortion, {0.3, -0.2}, &xy));
  // Far outside the image, where the radial polynomial folds over: no inverse.
  EXPECT_FALSE(UndistortCoordinates(k.distortion, {3.0, 2.5}, &xy));
  // Without distortion it is the identity.
  EXPECT_TRUE(UndistortCoordinates({0, 0, 0, 0, 0}, {1.5, -0.7}, &xy));
  EXPECT_EQ(xy, Eigen::Vector2d(1.5, -0.7));
}

// The loop search's shortcut must never drop a ball with a point inside the image: points
// sampled in random balls (inside, at the edges, behind, beyond range) that project into the
// 64x48 grid as the search counts them imply a true answer; balls wholly outside give false.
TEST(CameraProjection, BallMayProjectIntoNeverMissesAPointInTheImage) {
  CameraIntrinsics k;
  k.width_px = 64;
  k.height_px = 48;
  k.fx_px = k.fy_px = 87.9;
  k.cx_px = 31.5;
  k.cy_px = 23.5;
  const double min_z = 0.1, max_z = 7.5;
  const auto lands = [&](const Eigen::Vector3d& p) {
    if (!(p.z() > min_z && p.z() < max_z)) return false;
    const int u = static_cast<int>(std::floor(k.fx_px * p.x() / p.z() + k.cx_px + 0.5));
    const int v = static_cast<int>(std::floor(k.fy_px * p.y() / p.z() + k.cy_px + 0.5));
    return u >= 0 && v >= 0 && u < k.width_px && v < k.height_px;
  };
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> centre_xy(-6.0, 6.0), centre_z(-2.0, 10.0),
      radius(0.01, 1.5), unit(-1.0, 1.0);
  int with_point = 0, refused = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const Eigen::Vector3d c(centre_xy(rng), centre_xy(rng), centre_z(rng));
    const double r = radius(rng);
    const bool may = BallMayProjectInto(k, min_z, max_z, c, r);
    refused += !may;
    for (int i = 0; i < 400; ++i) {
      Eigen::Vector3d d(unit(rng), unit(rng), unit(rng));
      if (d.norm() > 1.0) continue;
      if (i % 4 == 0) d.normalize();  // the surface too, where the test is tight
      if (lands(c + r * d)) {
        ++with_point;
        ASSERT_TRUE(may) << "centre " << c.transpose() << " radius " << r;
        break;
      }
    }
  }
  EXPECT_GT(with_point, 300);  // the sampling reaches the image
  EXPECT_GT(refused, 1000);    // and the shortcut does refuse most balls outside it
  EXPECT_FALSE(BallMayProjectInto(k, min_z, max_z, Eigen::Vector3d(0, 0, -1), 0.5));  // behind
  EXPECT_FALSE(BallMayProjectInto(k, min_z, max_z, Eigen::Vector3d(3, 0, 1), 0.5));   // beside
  EXPECT_TRUE(BallMayProjectInto(k, min_z, max_z, Eigen::Vector3d(0, 0, 1), 0.01));   // ahead
}

}  // namespace
}  // namespace tofslam::frontend
