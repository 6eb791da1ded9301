// Covariance / information conversions shared by the frontend and the estimators, each written
// once: the regularized inverse of a symmetric 6x6 matrix and the change of frame of a relative
// pose's information (tangent order of sensors/geometry.h).
#pragma once

#include <Eigen/Geometry>

#include "sensors/geometry.h"

namespace tofslam {

// Inverse of a symmetric positive semi-definite 6x6 matrix through its eigen decomposition;
// eigenvalues below min_eigenvalue (unobservable directions, e.g. ICP along a corridor) are
// raised to it, so the inverse there is large but finite.
Matrix6d RegularizedInverse(const Matrix6d& m, double min_eigenvalue = 1e-12);

// Information of a relative pose re-expressed from the camera frame to the base frame:
// T_base = T_base_cam T_cam T_cam_base, so the right perturbation maps as
// δ_base = Ad(T_base_cam) δ_cam and Λ_base = Ad^-T Λ_cam Ad^-1.
Matrix6d InformationCamToBase(const Matrix6d& info_cam, const Eigen::Isometry3d& T_base_cam);

// Isotropic diagonal covariance: sigma_m on the translation, sigma_rad on the rotation.
Matrix6d DiagonalCovariance(double sigma_m, double sigma_rad);

}  // namespace tofslam
