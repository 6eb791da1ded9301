// A keyframe's map cloud kept until the map is built from the corrected poses (issue 20 item 3:
// the map rebuilt from stored keyframe clouds, at most 200 MB for 10 000 keyframes). An organized
// cloud from DepthToCloud is kept as its grid's validity bits and, per point, the distance along
// the pixel's ray in 0.25 mm steps and the RGB: 5 bytes a point (15 kB for a full 64x48 grid)
// instead of PointCloud's 19-23. Expand() walks the same rays, so a point moves by at most
// 0.125 mm along its ray (well inside a map voxel). Points the rays do not give back (an
// unorganized cloud, or one not made by DepthToCloud) are kept whole.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "sensors/point_cloud.h"

namespace tofslam::frontend {

class CompactCloud {
 public:
  using Rays = std::vector<Eigen::Vector3f>;  // frontend::CloudRays of the cloud's grid

  CompactCloud() = default;
  CompactCloud(const PointCloud& cloud, std::shared_ptr<const Rays> rays);

  // The points (camera frame) and their colours, in the original order (points kept whole last).
  PointCloud Expand() const;
  size_t size() const { return steps_.size() + raw_points_.size(); }
  bool empty() const { return size() == 0; }
  size_t MemoryBytes() const;

 private:
  bool Organized(const PointCloud& cloud) const;

  std::shared_ptr<const Rays> rays_;  // shared by every keyframe of one camera
  std::vector<uint64_t> valid_;       // one bit per grid pixel
  std::vector<uint16_t> steps_;       // point = rays[pixel] * steps * 0.25 mm, in grid order
  std::vector<std::array<uint8_t, 3>> colors_;
  std::vector<Eigen::Vector3f> raw_points_;  // kept whole (after the others)
};

}  // namespace tofslam::frontend
