// IcpTarget's projective association against its definition: the closest target point (first in
// row-major order on ties) among the pixels within the window of the query's projection, on a
// corridor cloud with invalid pixels, queries near and beyond the image border.
#include "frontend/icp_target.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "frontend/depth_to_cloud.h"
#include "test/frontend/icp_synthetic_scene.h"

namespace tofslam::frontend {
namespace {

int ReferenceProjective(const PointCloud& cloud, const CameraIntrinsics& K,
                        const Eigen::Vector3f& q, int window, float* dist2) {
  if (!(q.z() > 1e-3f)) return -1;
  const double u = K.fx_px * q.x() / q.z() + K.cx_px, v = K.fy_px * q.y() / q.z() + K.cy_px;
  if (!(u > -0.5 - window && v > -0.5 - window && u < K.width_px - 0.5 + window &&
        v < K.height_px - 0.5 + window))
    return -1;
  const int cu = static_cast<int>(std::floor(u + 0.5)), cv = static_cast<int>(std::floor(v + 0.5));
  std::vector<int> at(static_cast<size_t>(K.width_px) * K.height_px, -1);
  for (size_t i = 0; i < cloud.size(); ++i) at[cloud.pixel_index[i]] = static_cast<int>(i);
  int best = -1;
  float best_d2 = std::numeric_limits<float>::max();
  for (int y = cv - window; y <= cv + window; ++y)
    for (int x = cu - window; x <= cu + window; ++x) {
      if (x < 0 || y < 0 || x >= K.width_px || y >= K.height_px) continue;
      const int j = at[static_cast<size_t>(y) * K.width_px + x];
      if (j < 0) continue;
      const float d2 = (cloud.points[j] - q).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best = j;
      }
    }
  if (best >= 0) *dist2 = best_d2;
  return best;
}

TEST(IcpTarget, ProjectiveAssociationEqualsItsDefinition) {
  const TofParameters tof = testing::SyntheticTof64x48();
  PointCloud cloud = DepthToCloud(
      testing::RenderDepth(testing::MakeCorridor(4), tof, testing::CorridorCameraPose(4), {}, 4),
      tof, {});
  PointCloud holes;  // every 5th point removed: empty pixels inside the window
  holes.width = cloud.width;
  holes.height = cloud.height;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (i % 5 == 0) continue;
    holes.points.push_back(cloud.points[i]);
    holes.normals.push_back(cloud.normals[i]);
    holes.pixel_index.push_back(cloud.pixel_index[i]);
  }
  const IcpTarget target(holes, false, tof.intrinsics);
  ASSERT_TRUE(target.has_projection());
  std::mt19937 rng(11);
  std::normal_distribution<float> jitter(0.0f, 0.03f);
  std::uniform_int_distribution<size_t> pick(0, holes.size() - 1);
  int found = 0;
  for (int window : {0, 1, 2}) {
    for (int k = 0; k < 4000; ++k) {
      Eigen::Vector3f q = holes.points[pick(rng)] + Eigen::Vector3f(jitter(rng), jitter(rng), 0);
      if (k % 10 == 0) q.x() *= 1.6f;  // beyond the border
      float d_ours = -1, d_ref = -1;
      const int ours = target.Projective(q, window, &d_ours);
      const int ref = ReferenceProjective(holes, tof.intrinsics, q, window, &d_ref);
      ASSERT_EQ(ours, ref) << "window " << window << " query " << q.transpose();
      if (ref >= 0) {
        ASSERT_EQ(d_ours, d_ref);
        ++found;
      }
    }
  }
  EXPECT_GT(found, 8000);
}

}  // namespace
}  // namespace tofslam::frontend
