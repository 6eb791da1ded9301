// Point selection for ICP, the original's "pre-calculation of distinctive points": keep the
// points that constrain the registration. Normal-space sampling (Rusinkiewicz & Levoy 2001) spreads
// a fixed budget evenly over normal directions, so that a small floor patch or a wall corner is
// not drowned by the large wall the camera mostly sees. Voxel downsampling is for dense,
// unorganized clouds (LiDAR).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sensors/point_cloud.h"

namespace tofslam::frontend {

struct PointSelectionConfig {
  int budget = 800;             // number of points kept (all finite points when the cloud is smaller)
  int bins_per_axis = 4;        // normal-space buckets: bins_per_axis^3 cells over (nx, ny, nz)
  uint32_t seed = 1;            // deterministic sampling
  std::string Validate() const;
};

// Indices of the selected points (finite point and, when present, finite normal), spread over the
// normal-space buckets round-robin; within a bucket in seeded random order. Without normals it
// falls back to a uniform seeded random subset.
std::vector<int> NormalSpaceSample(const PointCloud& cloud, const PointSelectionConfig& config);

// A cloud made of the given points (normals, colours and pixel indices carried along, grid size
// kept so the subset is still organized).
PointCloud SubsetCloud(const PointCloud& cloud, const std::vector<int>& indices);

// One point per occupied voxel of edge voxel_m (the centroid of its points); normals, colours and
// pixel indices are dropped (the result is unorganized). Non-finite points are skipped.
PointCloud VoxelDownsample(const PointCloud& cloud, double voxel_m);

}  // namespace tofslam::frontend
