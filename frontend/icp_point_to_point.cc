// The original point-to-point ICP (Besl & McKay; paper section 3.2, eqs. 7-13), kept as the
// reference mode. Each iteration associates every selected source point p_i with its nearest
// target point m_i and solves eq. (7), min Σ |m_i - (R p_i + t)|^2, in closed form:
//   centroids c_p, c_m (eqs. 8-10), cross-covariance W = Σ (p_i - c_p)(m_i - c_m)^T,
//   SVD W = U Λ V^T (eq. 12), R = V U^T (eq. 11, with the reflection fix), t = c_m - R c_p (eq.
//   13).
// It stops on the maximum number of iterations or a small change of the error, as the original.
#include <Eigen/SVD>
#include <cmath>
#include <utility>
#include <vector>

#include "frontend/icp_variants.h"

namespace tofslam::frontend {

namespace {

using Pairs = std::vector<std::pair<int, int>>;  // (source index, target index)

// Nearest-neighbour association within max_correspondence_m; returns the sum of squared
// distances.
double AssociatePairs(const IcpProblem& pb, const Eigen::Isometry3d& T, Pairs* pairs) {
  const float max_d2 =
      static_cast<float>(pb.config->max_correspondence_m * pb.config->max_correspondence_m);
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  pairs->clear();
  double sum_d2 = 0;
  for (int i : pb.selected) {
    float d2 = 0;
    const int j = pb.Associate(R * pb.source->points[i] + t, &d2);
    if (j < 0 || d2 > max_d2) continue;
    pairs->emplace_back(i, j);
    sum_d2 += d2;
  }
  return sum_d2;
}

// Eqs. (8)-(13): the closed-form rigid motion that best maps the paired source points onto
// their target points.
Eigen::Isometry3d ClosedFormMotion(const PointCloud& src, const PointCloud& tgt,
                                   const Pairs& pairs) {
  Eigen::Vector3d cp = Eigen::Vector3d::Zero(), cm = Eigen::Vector3d::Zero();
  for (const auto& [i, j] : pairs) {
    cp += src.points[i].cast<double>();
    cm += tgt.points[j].cast<double>();
  }
  cp /= pairs.size();
  cm /= pairs.size();
  Eigen::Matrix3d W = Eigen::Matrix3d::Zero();
  for (const auto& [i, j] : pairs)
    W += (src.points[i].cast<double>() - cp) * (tgt.points[j].cast<double>() - cm).transpose();
  // Eqs. (11)-(12).
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(W, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = svd.matrixV() * D * svd.matrixU().transpose();
  T.translation() = cm - T.linear() * cp;  // eq. (13)
  return T;
}

// Information of the point-to-point residuals r_i = T p_i - m_i at the result: J_i = [R,
// -R [p_i]x].
void FillPointToPointInformation(const IcpProblem& pb, const Pairs& pairs, IcpResult* res) {
  const PointCloud& src = *pb.source;
  const PointCloud& tgt = pb.target->cloud();
  const Eigen::Matrix3d R = res->T_target_source.linear();
  Matrix6d H = Matrix6d::Zero();
  double sum_r2 = 0;
  for (const auto& [i, j] : pairs) {
    const Eigen::Vector3d p = src.points[i].cast<double>();
    Eigen::Matrix<double, 3, 6> J;
    J << R, -R * Skew(p);
    H += J.transpose() * J;
    sum_r2 += (res->T_target_source * p - tgt.points[j].cast<double>()).squaredNorm();
  }
  FillInformation(*pb.config, H / 3.0, static_cast<double>(pairs.size()), sum_r2, pb.length_scale_m,
                  3.0, res);
  res->information *= 3.0;  // undo the per-point normalization used for the eigenvalues
}

}  // namespace

IcpResult AlignPointToPointSvd(const IcpProblem& pb, const Eigen::Isometry3d& guess) {
  const IcpConfig& cfg = *pb.config;
  IcpResult res;
  Eigen::Isometry3d T = guess;
  Pairs pairs;
  pairs.reserve(pb.selected.size());
  double prev_rmse = -1;
  for (int it = 0; it < cfg.max_iterations; ++it) {
    res.iterations = it + 1;
    const double sum_d2 = AssociatePairs(pb, T, &pairs);
    res.num_inliers = static_cast<int>(pairs.size());
    if (res.num_inliers < cfg.min_correspondences) {
      res.T_target_source = T;
      res.converged = false;
      res.reason = "too few correspondences: " + std::to_string(pairs.size());
      return res;
    }
    const double rmse = std::sqrt(sum_d2 / pairs.size());
    res.rmse_m = rmse;
    if (prev_rmse >= 0 && std::abs(prev_rmse - rmse) < cfg.min_error_change_m) {
      res.converged = true;
      res.reason = "small error change";
      break;
    }
    prev_rmse = rmse;
    T = ClosedFormMotion(*pb.source, pb.target->cloud(), pairs);
    if (!T.matrix().allFinite()) break;
  }
  if (!res.converged) res.reason = "maximum iterations reached";
  res.T_target_source = Orthonormalized(T);
  FillPointToPointInformation(pb, pairs, &res);
  return res;
}

}  // namespace tofslam::frontend
