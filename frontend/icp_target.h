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
  // (Inline: it runs for every point in every ICP iteration.)
  int Projective(const Eigen::Vector3f& q, int window_px, float* dist2) const {
    if (!grid_intrinsics_ || !(q.z() > 1e-3f)) return -1;
    if (grid_distorted_) return ProjectiveDistorted(q, window_px, dist2);
    const CameraIntrinsics& K = *grid_intrinsics_;
    const double u = K.fx_px * q.x() / q.z() + K.cx_px;
    const double v = K.fy_px * q.y() / q.z() + K.cy_px;
    if (!InGrid(u, v, window_px)) return -1;
    return SearchWindow(q, NearestPixel(u), NearestPixel(v), window_px, dist2);
  }

 private:
  struct KdTree;
  PointCloud cloud_;
  std::unique_ptr<KdTree> tree_;
  std::optional<CameraIntrinsics> grid_intrinsics_;
  bool grid_distorted_ = false;
  // The pixel -> point lookup, padded by kPad cells of nothing (index -1, infinite coordinates)
  // on every side plus one more column on the right, the coordinates in planes beside it: the
  // 3x3 search (window 1, the default) then reads three rows of four lanes with no bounds test.
  static constexpr int kPad = 2;
  int padded_stride_ = 0;
  std::vector<float> padded_x_, padded_y_, padded_z_;
  std::vector<int> padded_index_;
  bool InGrid(double u, double v, int window_px) const {
    const CameraIntrinsics& K = *grid_intrinsics_;
    return u > -0.5 - window_px && v > -0.5 - window_px && u < K.width_px - 0.5 + window_px &&
           v < K.height_px - 0.5 + window_px;
  }
  // Nearest pixel of a coordinate > -6 (InGrid): truncation after an offset is floor, no libm.
  static int NearestPixel(double u) { return static_cast<int>(u + 8.5) - 8; }
  int ProjectiveDistorted(const Eigen::Vector3f& q, int window_px, float* dist2) const;
  int SearchWindow(const Eigen::Vector3f& q, int cu, int cv, int window_px, float* dist2) const;
  void CopyValidPoints(const PointCloud& cloud);
  void BuildPaddedGrid(int width, int height);
  int ProjectiveWindow1(const Eigen::Vector3f& q, int cu, int cv, float* dist2) const;
};

}  // namespace tofslam::frontend
