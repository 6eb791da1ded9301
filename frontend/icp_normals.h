// Normals for unorganized clouds (LiDAR, voxel-downsampled clouds): PCA of the k nearest
// neighbours (smallest-eigenvalue eigenvector of their covariance), oriented towards a viewpoint.
// Organized depth clouds get cheaper grid normals from DepthToCloud instead.
#pragma once

#include "sensors/point_cloud.h"

namespace tofslam::frontend {

// Fills cloud->normals (one per point); points with fewer than 3 neighbours or a degenerate
// neighbourhood are removed. Returns the number of points kept.
size_t EstimateNormalsKnn(PointCloud* cloud, int k = 10,
                          const Eigen::Vector3f& viewpoint = Eigen::Vector3f::Zero());

}  // namespace tofslam::frontend
