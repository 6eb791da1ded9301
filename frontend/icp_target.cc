// IcpTarget: kd-tree over the target points and the organized pixel lookup.
#include "frontend/icp_target.h"

#include <cmath>
#include <limits>
#include <nanoflann.hpp>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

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
  CopyValidPoints(cloud);
  if (build_kdtree && !cloud_.empty()) tree_ = std::make_unique<KdTree>(cloud_.points);
  const bool organized = cloud.pixel_index.size() == cloud.points.size();
  if (grid_intrinsics && organized && !cloud_.empty() && grid_intrinsics->width_px == cloud.width &&
      grid_intrinsics->height_px == cloud.height && cloud.width > 0 && cloud.height > 0 &&
      grid_intrinsics->Validate().empty()) {
    grid_intrinsics_ = grid_intrinsics;
    grid_distorted_ = grid_intrinsics->HasDistortion();
    BuildPaddedGrid(cloud.width, cloud.height);
  }
}

// The points with a finite position and (when there are normals) a finite unit normal, with
// their normals, noise and pixels.
void IcpTarget::CopyValidPoints(const PointCloud& cloud) {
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
}

void IcpTarget::BuildPaddedGrid(int width, int height) {
  padded_stride_ = width + 2 * kPad + 1;
  const size_t cells = static_cast<size_t>(padded_stride_) * (height + 2 * kPad);
  const float inf = std::numeric_limits<float>::infinity();
  padded_x_.assign(cells, inf);
  padded_y_.assign(cells, inf);
  padded_z_.assign(cells, inf);
  padded_index_.assign(cells, -1);
  const int pixels = width * height;
  // Row of pixel px without an integer division: (px + 1/2) / width is at least 1 / (2 width)
  // away from an integer, far more than the product's rounding error.
  const double inv_width = 1.0 / width;
  for (size_t j = 0; j < cloud_.size(); ++j) {  // a later point on the same pixel wins
    const int px = cloud_.pixel_index[j];
    if (px < 0 || px >= pixels) continue;
    const int y = static_cast<int>((px + 0.5) * inv_width), x = px - y * width;
    const size_t c = static_cast<size_t>(y + kPad) * padded_stride_ + (x + kPad);
    padded_x_[c] = cloud_.points[j].x();
    padded_y_[c] = cloud_.points[j].y();
    padded_z_[c] = cloud_.points[j].z();
    padded_index_[c] = static_cast<int>(j);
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

int IcpTarget::ProjectiveDistorted(const Eigen::Vector3f& q, int window_px, float* dist2) const {
  const CameraIntrinsics& K = *grid_intrinsics_;
  const Eigen::Vector2d uv = DistortNormalized(K, (q.head<2>() / q.z()).cast<double>());
  if (!InGrid(uv.x(), uv.y(), window_px)) return -1;
  return SearchWindow(q, NearestPixel(uv.x()), NearestPixel(uv.y()), window_px, dist2);
}

// The first closest point in row-major order among the pixels within window_px of (cu, cv).
int IcpTarget::SearchWindow(const Eigen::Vector3f& q, int cu, int cv, int window_px,
                            float* dist2) const {
#ifdef __SSE2__
  if (window_px == 1) return ProjectiveWindow1(q, cu, cv, dist2);
#endif
  const CameraIntrinsics& K = *grid_intrinsics_;
  int best = -1;
  float best_d2 = std::numeric_limits<float>::max();
  for (int y = std::max(0, cv - window_px); y <= std::min(K.height_px - 1, cv + window_px); ++y) {
    for (int x = std::max(0, cu - window_px); x <= std::min(K.width_px - 1, cu + window_px); ++x) {
      const int j = padded_index_[static_cast<size_t>(y + kPad) * padded_stride_ + (x + kPad)];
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

#ifdef __SSE2__
namespace tofslam::frontend {

// The general search's result for window 1: the first closest point in row-major order of the
// 3x3 pixels around (cu, cv) (the pixel after them on each row is masked out), with the same
// single-precision distances, four lanes at a time.
int IcpTarget::ProjectiveWindow1(const Eigen::Vector3f& q, int cu, int cv, float* dist2) const {
  const size_t top_left =
      static_cast<size_t>(cv - 1 + kPad) * padded_stride_ + static_cast<size_t>(cu - 1 + kPad);
  const __m128 qx = _mm_set1_ps(q.x()), qy = _mm_set1_ps(q.y()), qz = _mm_set1_ps(q.z());
  const __m128 fourth = _mm_castsi128_ps(_mm_set_epi32(-1, 0, 0, 0));
  const __m128 inf = _mm_set1_ps(std::numeric_limits<float>::infinity());
  __m128 d2[3];
  for (int r = 0; r < 3; ++r) {
    const size_t c = top_left + static_cast<size_t>(r) * padded_stride_;
    const __m128 dx = _mm_sub_ps(_mm_loadu_ps(&padded_x_[c]), qx);
    const __m128 dy = _mm_sub_ps(_mm_loadu_ps(&padded_y_[c]), qy);
    const __m128 dz = _mm_sub_ps(_mm_loadu_ps(&padded_z_[c]), qz);
    // Eigen's order for squaredNorm of a 3-vector: x^2 + (y^2 + z^2).
    const __m128 d =
        _mm_add_ps(_mm_mul_ps(dx, dx), _mm_add_ps(_mm_mul_ps(dy, dy), _mm_mul_ps(dz, dz)));
    d2[r] = _mm_or_ps(_mm_andnot_ps(fourth, d), _mm_and_ps(fourth, inf));
  }
  __m128 m = _mm_min_ps(_mm_min_ps(d2[0], d2[1]), d2[2]);
  m = _mm_min_ps(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(2, 3, 0, 1)));
  m = _mm_min_ps(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(1, 0, 3, 2)));
  const float best_d2 = _mm_cvtss_f32(m);
  if (!(best_d2 < std::numeric_limits<float>::max())) return -1;
  for (int r = 0; r < 3; ++r) {
    const int hit = _mm_movemask_ps(_mm_cmpeq_ps(d2[r], m));
    if (hit) {
      *dist2 = best_d2;
      return padded_index_[top_left + static_cast<size_t>(r) * padded_stride_ +
                           static_cast<size_t>(__builtin_ctz(static_cast<unsigned>(hit)))];
    }
  }
  return -1;
}

}  // namespace tofslam::frontend
#endif
