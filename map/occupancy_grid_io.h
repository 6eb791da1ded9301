// The occupancy grid in the files navigation stacks load: ROS map_server's PGM + YAML (trinary:
// occupied black, free white, unknown grey) and a PNG for people (with the trajectory on it).
#pragma once

#include <string>
#include <vector>

#include "map/map_render.h"  // TrajectoryOverlay
#include "map/occupancy_grid.h"

namespace tofslam::map {

// Writes pgm_path and yaml_path (which names the PGM by its file name), each atomically.
// Throws std::runtime_error naming the path on failure.
void WriteMapServerGrid(const OccupancyGrid& grid, const std::string& pgm_path,
                        const std::string& yaml_path);

// Reads a map_server YAML and its image (PGM; the path relative to the YAML's folder), applying
// its thresholds and `negate`. Throws InputError naming the file, line and field.
OccupancyGrid ReadMapServerGrid(const std::string& yaml_path);

// The grid as a picture: cells scaled to a few pixels, trajectories drawn on top, a 1 m scale
// bar and the title. Written atomically.
void RenderOccupancyGridPng(const OccupancyGrid& grid,
                            const std::vector<TrajectoryOverlay>& trajectories,
                            const std::string& title, const std::string& path);

}  // namespace tofslam::map
