// Plane fitting with RANSAC (Fischler & Bolles 1981, as the paper uses it for the landmark's 3D
// pixels) followed by a least-squares refit on the inliers. Used for the tag plane at 64x48 and for
// the floor plane of the robot-camera calibration (section 2).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace tofslam::frontend {

struct PlaneRansacConfig {
  int iterations = 200;
  double inlier_threshold_m = 0.02;  // point-to-plane distance of an inlier
  int min_inliers = 8;
  uint32_t seed = 1;  // deterministic sampling
  std::string Validate() const;
};

// Plane n . p = offset with unit normal n.
struct PlaneFit {
  bool ok = false;
  std::string reason;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset_m = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // of the inliers
  std::vector<int> inliers;                            // indices into the input
  double rms_m = 0.0;                                  // RMS point-to-plane distance of the inliers
  double spread_m = 0.0;  // RMS in-plane distance of the inliers from their centroid
  double Distance(const Eigen::Vector3d& p) const { return normal.dot(p) - offset_m; }
};

PlaneFit FitPlaneRansac(const std::vector<Eigen::Vector3d>& points,
                        const PlaneRansacConfig& config);
// Least-squares plane (smallest eigenvector of the scatter) through points[indices].
PlaneFit FitPlaneLeastSquares(const std::vector<Eigen::Vector3d>& points,
                              const std::vector<int>& indices);

}  // namespace tofslam::frontend
