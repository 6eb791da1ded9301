// The field lists of the voxel map's config and of the grid projected from it
// (sensors/config_fields.h): their YAML keys (`map:`, `grid:`),
// read by the strict loader, written into report.json and set by --set.
#pragma once

#include "map/color_voxel_map.h"
#include "map/occupancy_grid.h"
#include "sensors/config_fields.h"

namespace tofslam::map {

template <class V>
void VisitFields(V& v, VoxelMapConfig& c) {
  v.Field("resolution_m", c.resolution_m);
  v.Field("max_range_m", c.max_range_m);
  v.Field("prob_hit", c.prob_hit);
  v.Field("prob_miss", c.prob_miss);
  v.Field("clamp_min", c.clamp_min);
  v.Field("clamp_max", c.clamp_max);
  v.Field("discretize", c.discretize);
}

// `grid:` the 2D occupancy grid projected from the voxel map.
template <class V>
void VisitFields(V& v, OccupancyGridConfig& c) {
  v.Field("enabled", c.enabled);
  v.Field("z_min_m", c.z_min_m);
  v.Field("z_max_m", c.z_max_m);
  v.Field("resolution_m", c.resolution_m);
}

}  // namespace tofslam::map
