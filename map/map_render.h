// Pictures of a ColorVoxelMap for the operator and the README: a top-down view (occupied voxels in
// their colours, projected along z; uncoloured ones in a marker colour) and a side view (a slab
// projected across the map's principal horizontal axis), each with trajectories, a legend, a scale
// bar and a title. OpenCV drawing; the PNGs are written atomically.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "map/color_voxel_map.h"
#include "sensors/image.h"

namespace tofslam::map {

struct TrajectoryOverlay {
  std::string name;  // legend text, e.g. "estimate", "ground truth"
  std::array<uint8_t, 3> rgb{{0, 0, 0}};
  std::vector<Eigen::Vector3d> positions_m;  // world frame
};

struct MapRenderOptions {
  int target_width_px = 1400;  // the metres-per-pixel scale is chosen to give about this width
  int max_height_px = 1600;    // the scale is coarsened if the image would get taller than this
  // Voxels above this height are left out (cuts a ceiling off the top-down view).
  double z_max_m = std::numeric_limits<double>::infinity();
  // Per image cell: the colour of the top voxel (top-down) / the nearest voxel (side view), or the
  // average colour of every voxel projecting into the cell.
  bool average_column_color = false;
  bool show_free_space = true;  // known free space in light grey, unknown space white
  // Side view: only voxels within this distance of the nearest one along the viewing axis, so
  // the far side of a loop does not overlap the near one. 0: the nearer half of the map.
  double side_slab_m = 0.0;
};

// The views as images (RGB), for tests and for apps that compose pictures.
ImageRgb8 RenderTopDown(const ColorVoxelMap& map,
                        const std::vector<TrajectoryOverlay>& trajectories,
                        const std::string& title, const MapRenderOptions& options = {});
ImageRgb8 RenderSide(const ColorVoxelMap& map, const std::vector<TrajectoryOverlay>& trajectories,
                     const std::string& title, const MapRenderOptions& options = {});

// The same, written as PNG (atomically). Throw std::runtime_error naming the path on failure.
void RenderTopDownPng(const ColorVoxelMap& map, const std::vector<TrajectoryOverlay>& trajectories,
                      const std::string& title, const std::string& path,
                      const MapRenderOptions& options = {});
void RenderSidePng(const ColorVoxelMap& map, const std::vector<TrajectoryOverlay>& trajectories,
                   const std::string& title, const std::string& path,
                   const MapRenderOptions& options = {});

}  // namespace tofslam::map
