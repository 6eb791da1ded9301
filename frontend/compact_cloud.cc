#include "frontend/compact_cloud.h"

#include <cmath>
#include <utility>

namespace tofslam::frontend {
namespace {

// A point on its pixel's ray within a few float ulps is kept as its distance along the ray.
constexpr float kMaxRelativeError = 4e-7f;
// That distance in steps of 0.25 mm, up to 16.38 m (farther points are kept whole).
constexpr float kStepM = 0.25e-3f;
constexpr float kMaxScale = 65535 * kStepM;

}  // namespace

bool CompactCloud::Organized(const PointCloud& cloud) const {
  const size_t n = cloud.size();
  if (!rays_ || cloud.pixel_index.size() != n || cloud.width <= 0 || cloud.height <= 0 ||
      rays_->size() != static_cast<size_t>(cloud.width) * cloud.height) {
    return false;
  }
  for (size_t k = 0; k < n; ++k) {
    const int i = cloud.pixel_index[k];
    if (i < 0 || static_cast<size_t>(i) >= rays_->size() ||
        (k > 0 && i <= cloud.pixel_index[k - 1]))
      return false;  // not in grid order
    const Eigen::Vector3f& ray = (*rays_)[i];
    const Eigen::Vector3f& p = cloud.points[k];
    if (!(ray.z() > 0.0f) || (ray * (p.z() / ray.z()) - p).norm() > kMaxRelativeError * p.norm())
      return false;  // not a point on its pixel's ray (a cloud made differently)
  }
  return true;
}

CompactCloud::CompactCloud(const PointCloud& cloud, std::shared_ptr<const Rays> rays)
    : rays_(std::move(rays)) {
  if (cloud.has_colors()) colors_ = cloud.colors;
  if (!Organized(cloud)) {
    rays_.reset();
    raw_points_ = cloud.points;
    return;
  }
  valid_.assign((rays_->size() + 63) / 64, 0);
  steps_.reserve(cloud.size());
  std::vector<std::array<uint8_t, 3>> far_colors;
  for (size_t k = 0; k < cloud.size(); ++k) {
    const int i = cloud.pixel_index[k];
    const float scale = cloud.points[k].z() / (*rays_)[i].z();
    if (scale > kMaxScale) {  // beyond the steps: kept whole, after the others
      raw_points_.push_back(cloud.points[k]);
      if (!colors_.empty()) far_colors.push_back(colors_[k]);
      continue;
    }
    if (!colors_.empty()) colors_[steps_.size()] = colors_[k];
    valid_[i / 64] |= uint64_t{1} << (i % 64);
    steps_.push_back(static_cast<uint16_t>(std::lround(scale / kStepM)));
  }
  if (!colors_.empty()) {
    colors_.resize(steps_.size());
    colors_.insert(colors_.end(), far_colors.begin(), far_colors.end());
  }
  colors_.shrink_to_fit();
}

PointCloud CompactCloud::Expand() const {
  PointCloud out;
  out.colors = colors_;
  out.points.reserve(size());
  size_t k = 0;
  for (size_t w = 0; w < valid_.size(); ++w) {
    for (uint64_t bits = valid_[w]; bits != 0; bits &= bits - 1) {
      const int i = static_cast<int>(w * 64) + __builtin_ctzll(bits);
      out.points.push_back((*rays_)[i] * (steps_[k++] * kStepM));
    }
  }
  out.points.insert(out.points.end(), raw_points_.begin(), raw_points_.end());
  return out;
}

size_t CompactCloud::MemoryBytes() const {
  return sizeof(*this) + valid_.capacity() * sizeof(uint64_t) +
         steps_.capacity() * sizeof(uint16_t) + colors_.capacity() * sizeof(colors_[0]) +
         raw_points_.capacity() * sizeof(Eigen::Vector3f);
}

}  // namespace tofslam::frontend
