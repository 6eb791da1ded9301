// Measurement models shared by the estimators (no Ceres): the absolute pose fix of a tag
// observation (paper eqs. (4)-(6)) with its covariance, planar projections of relative
// measurements (the regularized inverse lives in sensors/covariance.h).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sensors/covariance.h"
#include "sensors/geometry.h"
#include "sensors/landmark_map.h"
#include "sensors/measurements.h"

namespace tofslam::backend {

// Square root L of a symmetric PSD information matrix (L^T L = information), through its eigen
// decomposition so rank-deficient ICP information (degenerate geometry) is allowed.
Matrix6d SqrtInformation(const Matrix6d& information);

// The fix itself, eq. (6), is BasePoseFromTag (sensors/landmark_map.h).
// Covariance of that fix in the base tangent (right perturbation of T_world_base), first order:
// T_cam_tag·Exp(δ) gives T_world_base·Exp(-Ad(T_base_tag) δ).
Matrix6d BasePoseFromTagCovariance(const Eigen::Isometry3d& T_base_cam,
                                   const Eigen::Isometry3d& T_cam_tag,
                                   const Matrix6d& tag_covariance);

// Planar part of a base-frame tangent covariance: rows/cols (δx, δy, δyaw) of the 6x6.
Eigen::Matrix3d PlanarBlock(const Matrix6d& covariance);

// Planar state helpers: x = (x, y, yaw). Compose(a, u) = a ⊕ u (u expressed in a's frame).
Eigen::Vector3d PlanarCompose(const Eigen::Vector3d& a, const Eigen::Vector3d& u);
// Relative planar pose of b in a's frame (a ⊖ b inverse of compose), yaw wrapped.
Eigen::Vector3d PlanarBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace tofslam::backend
