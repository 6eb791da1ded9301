// The field list of the voxel map's config (sensors/config_fields.h): its YAML keys (`map:`),
// read by the strict loader, written into report.json and set by --set.
#pragma once

#include "map/color_voxel_map.h"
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

}  // namespace tofslam::map
