#include "frontend/frontend_pose_tracker.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace tofslam::frontend {

void FrontendPoseTracker::AddKeyframe(const Eigen::Isometry3d& T_kf_frame,
                                      const Matrix6d& covariance_kf_frame,
                                      const std::vector<LandmarkObservation>& observations,
                                      const LandmarkMap& map) {
  // (T Exp(a)) (D Exp(b)) = T D Exp(Ad(D^-1) a + b).
  const Matrix6d Ad = AdjointSE3(T_kf_frame.inverse());
  covariance_ = Ad * covariance_ * Ad.transpose() + covariance_kf_frame;
  T_world_base_ = T_world_base_ * T_kf_frame;
  // The nearest known tag gives the most accurate absolute fix (errors grow with distance).
  const LandmarkObservation* best = nullptr;
  double best_range = std::numeric_limits<double>::infinity();
  for (const LandmarkObservation& o : observations) {
    if (map.tags.count(o.tag_id) == 0) continue;
    const double range = o.T_cam_tag.translation().norm();
    if (range < best_range) {
      best_range = range;
      best = &o;
    }
  }
  if (!best) return;
  T_world_base_ = BasePoseFromTag(map.tags.at(best->tag_id).T_world_tag, T_base_cam_,
                                  best->T_cam_tag);  // eq. (6)
  covariance_ = Matrix6d::Zero();                    // small next to the drift it corrects
}

double FrontendPoseTracker::position_sigma_m() const {
  const Eigen::Matrix2d Pxy = covariance_.topLeftCorner<2, 2>();
  return std::sqrt(
      std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(Pxy).eigenvalues()(1)));
}

double FrontendPoseTracker::heading_sigma_rad() const {
  return std::sqrt(std::max(0.0, covariance_(5, 5)));
}

}  // namespace tofslam::frontend
