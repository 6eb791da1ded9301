#include "backend/global_graph_config.h"

#include <cmath>
#include <sstream>

namespace tofslam::backend {

std::string GlobalGraphConfig::Validate() const {
  std::ostringstream e;
  if (!(switch_prior_sigma > 0) || !std::isfinite(switch_prior_sigma))
    e << "switch_prior_sigma: must be > 0";
  else if (!(switch_off_below >= 0 && switch_off_below <= 1))
    e << "switch_off_below: must be in [0, 1]";
  else if (max_iterations < 1)
    e << "max_iterations: must be >= 1";
  else if (!(max_solve_time_s > 0))
    e << "max_solve_time_s: must be > 0";
  else if (landmark_outlier_rounds < 0)
    e << "landmark_outlier_rounds: must be >= 0";
  else if (!(odometry_fault_variance_factor == 0 || odometry_fault_variance_factor >= 1) ||
           !std::isfinite(odometry_fault_variance_factor))
    e << "odometry_fault_variance_factor: must be 0 (off) or >= 1";
  return e.str();
}

}  // namespace tofslam::backend
