// A point cloud in one frame (usually the ToF camera's), optionally organized (one point per
// valid pixel, with its pixel index), with optional normals and colours. Shared by the frontend
// (ICP, colouring) and the map, which must not depend on each other.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace tofslam {

struct PointCloud {
  std::vector<Eigen::Vector3f> points;   // metres
  std::vector<Eigen::Vector3f> normals;  // unit, pointing towards the sensor; empty if unknown
  std::vector<std::array<uint8_t, 3>> colors;  // RGB; empty if uncoloured
  std::vector<int> pixel_index;  // y * width + x of the source pixel; empty if unorganized
  std::vector<float>
      range_sigma_m;  // range noise standard deviation along the ray; empty if unknown
  int width = 0;      // source image size when organized
  int height = 0;

  size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool has_normals() const { return normals.size() == points.size() && !points.empty(); }
  bool has_colors() const { return colors.size() == points.size() && !points.empty(); }
  bool has_range_sigma() const { return range_sigma_m.size() == points.size() && !points.empty(); }
};

}  // namespace tofslam
