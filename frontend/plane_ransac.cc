#include "frontend/plane_ransac.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

namespace tofslam::frontend {

std::string PlaneRansacConfig::Validate() const {
  if (iterations < 1) return "iterations must be >= 1";
  if (!(inlier_threshold_m > 0)) return "inlier_threshold_m must be positive";
  if (min_inliers < 3) return "min_inliers must be >= 3";
  return "";
}

PlaneFit FitPlaneLeastSquares(const std::vector<Eigen::Vector3d>& points,
                              const std::vector<int>& indices) {
  PlaneFit f;
  if (indices.size() < 3) {
    f.reason = "fewer than 3 points";
    return f;
  }
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i : indices) c += points[i];
  c /= static_cast<double>(indices.size());
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (int i : indices) S += (points[i] - c) * (points[i] - c).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
  const Eigen::Vector3d ev = es.eigenvalues();
  if (!(ev(1) > 1e-12 * std::max(1.0, ev(2)))) {
    f.reason = "degenerate (collinear) points";
    return f;
  }
  f.normal = es.eigenvectors().col(0).normalized();
  f.offset_m = f.normal.dot(c);
  f.centroid = c;
  f.inliers = indices;
  const double n = static_cast<double>(indices.size());
  f.rms_m = std::sqrt(std::max(0.0, ev(0)) / n);
  f.spread_m = std::sqrt((ev(1) + ev(2)) / n);
  f.ok = true;
  return f;
}

PlaneFit FitPlaneRansac(const std::vector<Eigen::Vector3d>& points,
                        const PlaneRansacConfig& config) {
  PlaneFit out;
  const std::string err = config.Validate();
  if (!err.empty()) {
    out.reason = err;
    return out;
  }
  const int n = static_cast<int>(points.size());
  if (n < config.min_inliers || n < 3) {
    out.reason = "too few points";
    return out;
  }
  std::mt19937 rng(config.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  int best_count = 0;
  Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ();
  double best_d = 0;
  for (int it = 0; it < config.iterations; ++it) {
    const int a = pick(rng), b = pick(rng), c = pick(rng);
    if (a == b || b == c || a == c) continue;
    Eigen::Vector3d nn = (points[b] - points[a]).cross(points[c] - points[a]);
    const double len = nn.norm();
    if (!(len > 1e-12)) continue;
    nn /= len;
    const double d = nn.dot(points[a]);
    int count = 0;
    for (const auto& p : points) count += std::abs(nn.dot(p) - d) < config.inlier_threshold_m;
    if (count > best_count) {
      best_count = count;
      best_n = nn;
      best_d = d;
    }
  }
  if (best_count < config.min_inliers) {
    out.reason = "no plane with enough inliers";
    return out;
  }
  // Refit on the inliers, then take the inliers of the refit once more (one LO step).
  std::vector<int> inl;
  for (int i = 0; i < n; ++i) {
    if (std::abs(best_n.dot(points[i]) - best_d) < config.inlier_threshold_m) inl.push_back(i);
  }
  PlaneFit f = FitPlaneLeastSquares(points, inl);
  if (!f.ok) return f;
  inl.clear();
  for (int i = 0; i < n; ++i) {
    if (std::abs(f.Distance(points[i])) < config.inlier_threshold_m) inl.push_back(i);
  }
  if (static_cast<int>(inl.size()) < config.min_inliers) {
    out.reason = "no plane with enough inliers";
    return out;
  }
  return FitPlaneLeastSquares(points, inl);
}

}  // namespace tofslam::frontend
