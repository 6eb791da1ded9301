// Planes through pixel windows, from the windows' moments (count, mean, covariance): each normal is
// the covariance's smallest eigenvector, optionally corrected for range noise along the viewing
// ray, with the centre point's offset from the plane. A batch over all pixels in
// structure-of-arrays form, branch-free, so the compiler vectorizes it: DepthToCloud's plane-fit
// normals.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace tofslam::frontend {

// First and second moments of a set of points: their count, mean relative to a reference point
// c (the pixel's own point), and covariance.
struct WindowMoments {
  int n = 0;
  Eigen::Vector3d mean_from_c = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
};

// The planes to fit, one entry per pixel (structure of arrays).
struct PlaneFitBatch {
  std::vector<float> c00, c01, c02, c11, c12, c22;  // covariance, m^2
  std::vector<float> mx, my, mz;                    // mean relative to the point, m
  std::vector<float> px, py, pz;                    // the point (its viewing ray), m
  std::vector<float> count;                         // number of points in the window
  void Resize(size_t n);
  void Set(size_t i, const WindowMoments& m, const Eigen::Vector3f& point);
  size_t size() const { return count.size(); }
};

// The fitted planes: unit normal (as the eigen-decomposition orients it) and the signed distance
// of the point from its plane along it; valid = 0 where there are too few points (< 5), they lie
// on a line, or the arithmetic failed.
struct PlaneFitResult {
  std::vector<float> nx, ny, nz, offset_m;
  std::vector<uint8_t> valid;
};

// The smallest eigenvector of each covariance: the dominant eigenvector of its adjugate (whose
// eigenvalues are ev1 ev2 > ev0 ev2 >= ev0 ev1), taken from the adjugate's 8th power (an error
// below (ev0 / ev1)^8), the other two eigenvectors in closed form in the plane orthogonal to it.
// line_of_sight: the errors-in-variables correction n ∝ cov^-1 u for range noise along the ray u.
void FitPlanes(const PlaneFitBatch& batch, bool line_of_sight, PlaneFitResult* result);

}  // namespace tofslam::frontend
