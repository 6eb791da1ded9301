// IcpTarget: kd-tree over the target points and the organized pixel lookup.
#include "frontend/icp_target.h"

#include <cmath>
#include <limits>
#include <nanoflann.hpp>

#include "frontend/camera_projection.h"
#include "frontend/depth_to_cloud.h"

namespace tofslam::frontend {

struct IcpTarget::KdTree {
  struct Adaptor {
    // The buffer, not the vector: a moved IcpTarget keeps the same heap buffer.
    const Eigen::Vector3f* pts;
    size_t n;
    size_t kdtree_get_point_count() const { return n; }
    float kdtree_get_pt(size_t i, size_t d) const { return pts[i][static_cast<int>(d)]; }
    template <class BBOX>
    bool kdtree_get_bbox(BBOX&) const {
      return false;
    }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Adaptor>,
                                                   Adaptor, 3, uint32_t>;
  Adaptor adaptor;
  Tree tree;
  explicit KdTree(const std::vector<Eigen::Vector3f>& pts)
      : adaptor{pts.data(), pts.size()},
        tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(12)) {}
};

IcpTarget::IcpTarget() = default;
IcpTarget::~IcpTarget() = default;
IcpTarget::IcpTarget(IcpTarget&&) noexcept = default;
IcpTarget& IcpTarget::operator=(IcpTarget&&) noexcept = default;

IcpTarget::IcpTarget(const PointCloud& cloud, bool build_kdtree,
                     const std::optional<CameraIntrinsics>& grid_intrinsics) {
  const bool normals = cloud.has_normals();
  const bool organized = cloud.pixel_index.size() == cloud.points.size();
  const bool sigma = cloud.has_range_sigma();
  cloud_.width = cloud.width;
  cloud_.height = cloud.height;
  cloud_.points.reserve(cloud.size());
  if (normals) cloud_.normals.reserve(cloud.size());
  if (sigma) cloud_.range_sigma_m.reserve(cloud.size());
  if (organized) cloud_.pixel_index.reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].allFinite()) continue;
    if (normals && !(cloud.normals[i].allFinite() && cloud.normals[i].norm() > 0.5f)) continue;
    cloud_.points.push_back(cloud.points[i]);
    if (normals) cloud_.normals.push_back(cloud.normals[i]);
    if (sigma) cloud_.range_sigma_m.push_back(cloud.range_sigma_m[i]);
    if (organized) cloud_.pixel_index.push_back(cloud.pixel_index[i]);
  }
  if (build_kdtree && !cloud_.empty()) tree_ = std::make_unique<KdTree>(cloud_.points);
  if (grid_intrinsics && organized && !cloud_.empty() && grid_intrinsics->width_px == cloud.width &&
      grid_intrinsics->height_px == cloud.height && cloud.width > 0 && cloud.height > 0 &&
      grid_intrinsics->Validate().empty()) {
    grid_intrinsics_ = grid_intrinsics;
    grid_distorted_ = grid_intrinsics->HasDistortion();
    pixel_to_point_.assign(static_cast<size_t>(cloud.width) * cloud.height, -1);
    for (size_t i = 0; i < cloud_.size(); ++i) {
      const int px = cloud_.pixel_index[i];
      if (px >= 0 && static_cast<size_t>(px) < pixel_to_point_.size())
        pixel_to_point_[px] = static_cast<int>(i);
    }
  }
}

int IcpTarget::Nearest(const Eigen::Vector3f& q, float* dist2) const {
  if (!tree_) return -1;
  uint32_t index = 0;
  float d2 = std::numeric_limits<float>::max();
  nanoflann::KNNResultSet<float, uint32_t> result(1);
  result.init(&index, &d2);
  tree_->tree.findNeighbors(result, q.data(), nanoflann::SearchParams());
  if (result.size() == 0) return -1;
  *dist2 = d2;
  return static_cast<int>(index);
}

int IcpTarget::KNearest(const Eigen::Vector3f& q, int k, int* indices, float* dist2) const {
  if (!tree_ || k <= 0) return 0;
  std::vector<uint32_t> idx(k);
  nanoflann::KNNResultSet<float, uint32_t> result(k);
  result.init(idx.data(), dist2);
  tree_->tree.findNeighbors(result, q.data(), nanoflann::SearchParams());
  const int n = static_cast<int>(result.size());
  for (int i = 0; i < n; ++i) indices[i] = static_cast<int>(idx[i]);
  return n;
}

int IcpTarget::Projective(const Eigen::Vector3f& q, int window_px, float* dist2) const {
  if (!grid_intrinsics_ || !(q.z() > 1e-3f)) return -1;
  const CameraIntrinsics& K = *grid_intrinsics_;
  double u, v;
  if (grid_distorted_) {
    const Eigen::Vector2d uv = DistortNormalized(K, (q.head<2>() / q.z()).cast<double>());
    u = uv.x();
    v = uv.y();
  } else {
    u = K.fx_px * q.x() / q.z() + K.cx_px;
    v = K.fy_px * q.y() / q.z() + K.cy_px;
  }
  if (!(u > -0.5 - window_px && v > -0.5 - window_px && u < K.width_px - 0.5 + window_px &&
        v < K.height_px - 0.5 + window_px))
    return -1;
  // Nearest pixel (u, v > -6 here, so truncation after an offset is floor: no libm call).
  const int cu = static_cast<int>(u + 8.5) - 8, cv = static_cast<int>(v + 8.5) - 8;
  int best = -1;
  float best_d2 = std::numeric_limits<float>::max();
  for (int y = std::max(0, cv - window_px); y <= std::min(K.height_px - 1, cv + window_px); ++y) {
    for (int x = std::max(0, cu - window_px); x <= std::min(K.width_px - 1, cu + window_px); ++x) {
      const int j = pixel_to_point_[static_cast<size_t>(y) * K.width_px + x];
      if (j < 0) continue;
      const float d2 = (cloud_.points[j] - q).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best = j;
      }
    }
  }
  if (best >= 0) *dist2 = best_d2;
  return best;
}

}  // namespace tofslam::frontend
