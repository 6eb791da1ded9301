// The estimator's initial pose from a run's ground truth, the same for slam_offline and a
// slam_live replay: the ground truth interpolated at the first depth frame (where the first
// keyframe is), moved to the base frame when it describes the camera.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "sensors/calibration.h"
#include "sensors/io/tum_io.h"

namespace tofslam::pipeline {

// T_world_base at `first_depth_stamp`; nullopt when the ground truth does not cover it (more
// than 0.05 s before its first or after its last pose).
std::optional<Eigen::Isometry3d> InitialPoseFromGroundTruth(const std::vector<StampedPose>& gt,
                                                            const RunConfig& run,
                                                            double first_depth_stamp);

}  // namespace tofslam::pipeline
