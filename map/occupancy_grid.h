// A 2D occupancy grid for navigation stacks, projected from the 3D voxel map: a cell is occupied
// when an occupied voxel lies in the height band the robot's body sweeps, free when known free
// space in the band covers it and nothing in the band is occupied, unknown otherwise (the floor and
// the ceiling are outside the band, so they block nothing).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "map/color_voxel_map.h"

namespace tofslam::map {

struct OccupancyGridConfig {
  bool enabled = true;        // slam_offline writes map_grid.{pgm,yaml,png} next to map.bt
  double z_min_m = 0.15;      // height band in the world frame (floor at z = 0): voxels whose
  double z_max_m = 1.80;      // extent overlaps [z_min_m, z_max_m] count
  double resolution_m = 0.0;  // cell edge; 0: the voxel map's leaf size (cells = voxel columns)

  // Empty when valid, else a message naming the first bad field.
  std::string Validate() const;
};

// ROS nav_msgs/OccupancyGrid conventions: row-major, row 0 at the lowest y, cell (0, 0) has its
// lower-left corner at origin_m; values -1 unknown, 0 free, 100 occupied.
struct OccupancyGrid {
  static constexpr int8_t kUnknown = -1;
  static constexpr int8_t kFree = 0;
  static constexpr int8_t kOccupied = 100;

  double resolution_m = 0.05;
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();  // world xy of cell (0, 0)'s corner
  int width = 0;                                       // cells along x
  int height = 0;                                      // cells along y
  std::vector<int8_t> cells;

  int8_t At(int x, int y) const { return cells[static_cast<size_t>(y) * width + x]; }
  // The value of the cell holding world point p (kUnknown outside the grid).
  int8_t AtWorld(const Eigen::Vector2d& p_m) const;
  Eigen::Vector2d CellCenter(int x, int y) const;
  size_t Count(int8_t value) const;
};

// Throws std::invalid_argument with config.Validate()'s message when the config is invalid.
OccupancyGrid BuildOccupancyGrid(const ColorVoxelMap& map, const OccupancyGridConfig& config);

}  // namespace tofslam::map
