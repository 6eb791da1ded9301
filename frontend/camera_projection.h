// Pinhole projection with Brown-Conrady distortion (OpenCV order k1 k2 p1 p2 k3), eqs. (14)-(17)
// of the paper plus distortion; shared by tag pose estimation, colouring and calibration.
#pragma once

#include <Eigen/Core>

#include "sensors/calibration.h"

namespace tofslam::frontend {

// Distorted pixel of a camera-frame point; false when the point is not in front (z <= 1e-9).
bool ProjectPoint(const CameraIntrinsics& k, const Eigen::Vector3d& p_cam, Eigen::Vector2d* px);
// Distorted pixel of undistorted normalized coordinates (x/z, y/z).
Eigen::Vector2d DistortNormalized(const CameraIntrinsics& k, const Eigen::Vector2d& xy);
// Undistorted normalized coordinates (x/z, y/z) of a (distorted) pixel (fixed-point iteration).
Eigen::Vector2d UndistortPixel(const CameraIntrinsics& k, const Eigen::Vector2d& px);

}  // namespace tofslam::frontend
