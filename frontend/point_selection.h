// Point selection for ICP, the original's "pre-calculation of distinctive points": keep the
// points that constrain the registration. Normal-space sampling (Rusinkiewicz & Levoy 2001) spreads
// a fixed budget evenly over normal directions, so that a small floor patch or a wall corner is
// not drowned by the large wall the camera mostly sees. Voxel downsampling is for dense,
// unorganized clouds (LiDAR).
//
// The bucketed form picks the same number of points from every occupied bucket. When a surface's
// noisy normals straddle a bucket boundary, the points on the thinner side, whose normals the
// noise tilted one way, are taken more often than the rest; the selected points then lean the
// same way and ICP's rotation is biased (on the simulator's corridor runs, 17 mdeg per keyframe
// about the direction of travel, reversing with the registration's direction). The smooth form
// removes that: each point is drawn with probability proportional to 1 / (the density of normals
// at its normal), the density splatted trilinearly over the buckets, so that it varies over a
// bucket's width (about 30 deg at 4 per axis) and not within one surface's noise (a few degrees).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sensors/point_cloud.h"

namespace tofslam::frontend {

enum class PointSelectionMethod {
  kNormalSpaceSmooth,   // weighted sampling by 1 / smoothed normal density (the default)
  kNormalSpaceBuckets,  // round-robin over the normal buckets (Rusinkiewicz & Levoy)
};

struct PointSelectionConfig {
  PointSelectionMethod method = PointSelectionMethod::kNormalSpaceSmooth;
  int budget = 800;       // number of points kept (all finite points when the cloud is smaller)
  int bins_per_axis = 4;  // normal-space buckets: bins_per_axis^3 cells over (nx, ny, nz)
  uint32_t seed = 1;      // deterministic sampling
  std::string Validate() const;
};

// The points ICP registers, by config.method (ascending indices; finite points and normals).
std::vector<int> SelectPoints(const PointCloud& cloud, const PointSelectionConfig& config);

// Indices of the selected points (finite point and, when present, finite normal), spread over the
// normal-space buckets round-robin; within a bucket in seeded random order. Without normals it
// falls back to a uniform seeded random subset.
std::vector<int> NormalSpaceSample(const PointCloud& cloud, const PointSelectionConfig& config);

// Indices (ascending) of `budget` points drawn without replacement with probability proportional
// to 1 / (smoothed normal density); without normals a uniform seeded random subset.
std::vector<int> SmoothNormalSpaceSample(const PointCloud& cloud,
                                         const PointSelectionConfig& config);

// A cloud made of the given points (normals, colours and pixel indices carried along, grid size
// kept so the subset is still organized).
PointCloud SubsetCloud(const PointCloud& cloud, const std::vector<int>& indices);

// One point per occupied voxel of edge voxel_m (the centroid of its points); normals, colours and
// pixel indices are dropped (the result is unorganized). Non-finite points are skipped.
PointCloud VoxelDownsample(const PointCloud& cloud, double voxel_m);

}  // namespace tofslam::frontend
