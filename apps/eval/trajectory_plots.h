// The two standard trajectory-evaluation pictures, from the result of eval::EvaluateTrajectory:
// a top-down (x, y) plot of the ground truth against the aligned estimate, and the absolute
// trajectory error over time.
#pragma once

#include <string>

#include "apps/eval/trajectory_metrics.h"

namespace tofslam::plot {

// "dir/name.png" -> "dir/name_error.png" (a path without ".png" just gets "_error.png").
std::string ErrorPlotPath(const std::string& path);

// Writes `path` (top-down trajectories, equal axes) and ErrorPlotPath(path) (ATE over time, with
// the RMSE as a dashed line). `label` names the estimate in titles and legends. Throws
// std::runtime_error when a file cannot be written; does nothing useful with errors.pairs == 0
// other than writing empty plots.
void TrajectoryPlotsPng(const std::string& path, const eval::TrajectoryErrors& errors,
                        const std::string& label);

}  // namespace tofslam::plot
