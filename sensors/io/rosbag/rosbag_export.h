// Writes a SLAM result as a ROS 1 bag that rviz shows: the estimate as nav_msgs/Path (keyframes),
// nav_msgs/Odometry and /tf (world -> base frame, every frame), the coloured map as
// sensor_msgs/PointCloud2 (x y z + packed rgb) and as a visualization_msgs/MarkerArray cube list.
// Plain types in, so callers need no ROS headers. Written to a temporary name, then renamed.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sensors/io/tum_io.h"

namespace tofslam {

struct ColoredVoxel {
  Eigen::Vector3d center_m;
  std::array<uint8_t, 3> rgb{{255, 255, 255}};
};

struct RosbagExportInput {
  std::vector<StampedPose> frames;     // T_world_base per depth frame
  std::vector<StampedPose> keyframes;  // T_world_base per keyframe (the Path)
  std::vector<ColoredVoxel> voxels;    // occupied voxels of the map
  double voxel_size_m = 0.05;
  std::string world_frame = "map";
  std::string base_frame = "base_link";
};

// Topics: /tofslam/path, /tofslam/odometry, /tf, /tofslam/map_cloud, /tofslam/map_markers (the
// map messages stamped at the last frame). Throws std::runtime_error naming the path on failure
// (and leaves no file); "built without ROS bag support" when RosbagSupported() is false.
void WriteRosbagExport(const std::string& path, const RosbagExportInput& input);

}  // namespace tofslam
