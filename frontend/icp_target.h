// An ICP target prepared once and reused for several sources: the cloud (non-finite points
// removed), its kd-tree (nanoflann, hidden behind a pimpl) and, for organized clouds with known
// grid intrinsics, a pixel -> point lookup for projective association.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "sensors/calibration.h"
#include "sensors/point_cloud.h"

namespace tofslam::frontend {

class IcpTarget {
 public:
  IcpTarget();
  // build_kdtree = false skips the tree (projective association only). grid_intrinsics are the
  // intrinsics of the cloud's (decimated) pixel grid, see DecimatedIntrinsics(); they enable
  // projective association when the cloud is organized with the same width/height.
  explicit IcpTarget(const PointCloud& cloud, bool build_kdtree = true,
                     const std::optional<CameraIntrinsics>& grid_intrinsics = std::nullopt);
  ~IcpTarget();
  IcpTarget(IcpTarget&&) noexcept;
  IcpTarget& operator=(IcpTarget&&) noexcept;

  const PointCloud& cloud() const { return cloud_; }
  bool empty() const { return cloud_.empty(); }
  bool has_kdtree() const { return tree_ != nullptr; }
  bool has_projection() const { return grid_intrinsics_.has_value(); }
  const std::optional<CameraIntrinsics>& grid_intrinsics() const { return grid_intrinsics_; }

  // Nearest target point to q (target frame) by the kd-tree; -1 when there is no tree or no point.
  int Nearest(const Eigen::Vector3f& q, float* dist2) const;
  // The k nearest (for normal estimation); returns how many were found.
  int KNearest(const Eigen::Vector3f& q, int k, int* indices, float* dist2) const;
  // Projective association: projects q (target frame) onto the target's grid and returns the
  // closest target point among the pixels within `window_px` of the projection; -1 when none.
  int Projective(const Eigen::Vector3f& q, int window_px, float* dist2) const;

 private:
  struct KdTree;
  PointCloud cloud_;
  std::unique_ptr<KdTree> tree_;
  std::optional<CameraIntrinsics> grid_intrinsics_;
  bool grid_distorted_ = false;
  std::vector<int> pixel_to_point_;  // width*height, -1 = no point
};

}  // namespace tofslam::frontend
