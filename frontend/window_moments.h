// Moments (count, mean, covariance) of the points in a pixel's (2r+1)^2 window of an organized
// cloud, for the plane-fit normals: four lookups in summed-area tables where the whole window is
// on the pixel's surface, the neighbours one by one where it straddles a depth jump.
#pragma once

#include <cstdint>
#include <vector>

#include "frontend/plane_fit.h"

namespace tofslam::frontend {

// Every pixel's (2r+1)^2 window moments over the kept points (count, mean relative to the pixel's
// point, covariance) into batch, from summed-area tables of 1, p and p p^T (in double: a
// covariance of a few mm across a window is a difference of sums of squares of metres). The
// tables are padded by r on each side, so that the lookups need no clamping and vectorize.
void BoxMoments(const std::vector<Eigen::Vector3f>& grid, const std::vector<uint8_t>& keep, int W,
                int H, int r, PlaneFitBatch* batch);

// Smallest and largest kept depth in each pixel's (2r+1)^2 window (a separable min / max filter;
// +inf / -inf where the window has no kept pixel).
void WindowDepthRange(const std::vector<float>& z, const std::vector<uint8_t>& keep, int W, int H,
                      int r, std::vector<float>* zmin, std::vector<float>* zmax);

// The moments of the kept neighbours of (u, v) within `jump` of its depth z[v W + u], one by one,
// relative to the pixel's point.
WindowMoments NeighbourMoments(const std::vector<Eigen::Vector3f>& grid,
                               const std::vector<uint8_t>& keep, const std::vector<float>& z, int W,
                               int H, int u, int v, int r, float jump);

}  // namespace tofslam::frontend
