// Pinhole projection with Brown-Conrady distortion (OpenCV order k1 k2 p1 p2 k3), eqs. (14)-(17)
// of the paper plus distortion; shared by tag pose estimation, colouring and calibration.
#pragma once

#include <Eigen/Core>
#include <array>

#include "sensors/calibration.h"

namespace tofslam::frontend {

// Distorted pixel of a camera-frame point; false when the point is not in front (z <= 1e-9).
bool ProjectPoint(const CameraIntrinsics& k, const Eigen::Vector3d& p_cam, Eigen::Vector2d* px);
// Distorted pixel of undistorted normalized coordinates (x/z, y/z).
Eigen::Vector2d DistortNormalized(const CameraIntrinsics& k, const Eigen::Vector2d& xy);
// The distortion alone, on normalized coordinates (k1 k2 p1 p2 k3).
Eigen::Vector2d DistortCoordinates(const std::array<double, 5>& d, const Eigen::Vector2d& xy);
// Its inverse by the fixed-point iteration of cv::undistortPoints (at most 50 steps); false when
// it does not converge (the result distorts back more than 1e-6 away), as far outside a strongly
// distorted lens's image.
bool UndistortCoordinates(const std::array<double, 5>& d, const Eigen::Vector2d& distorted,
                          Eigen::Vector2d* undistorted);
// Undistorted normalized coordinates (x/z, y/z) of a (distorted) pixel; the last iterate when
// UndistortCoordinates does not converge.
Eigen::Vector2d UndistortPixel(const CameraIntrinsics& k, const Eigen::Vector2d& px);

// Whether a point of the ball (centre, radius; camera frame) can land in the image as the loop
// search projects (no distortion): floor(fx x / z + cx + 0.5) in [0, width), likewise v, and
// min_z < z < max_z. False only when no point can: the ball lies outside the frustum's planes.
bool BallMayProjectInto(const CameraIntrinsics& k, double min_z, double max_z,
                        const Eigen::Vector3d& centre, double radius);

}  // namespace tofslam::frontend
