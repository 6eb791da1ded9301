#include "backend/estimator.h"

#include <stdexcept>

#include "backend/dead_reckoning.h"
#include "backend/kalman_filter.h"
#include "backend/sliding_window_smoother.h"

namespace tofslam::backend {

std::vector<std::string> EstimatorModes() { return {"window", "kf", "odometry", "icp"}; }

std::unique_ptr<Estimator> CreateEstimator(const std::string& mode,
                                           const EstimatorOptions& options) {
  if (mode == "window") {
    if (auto e = options.window.Validate(); !e.empty()) throw std::invalid_argument(e);
    return std::make_unique<SlidingWindowSmoother>(options);
  }
  if (mode == "kf") {
    if (auto e = options.kf.Validate(); !e.empty()) throw std::invalid_argument(e);
    return std::make_unique<KalmanFilter>(options);
  }
  if (mode == "odometry")
    return std::make_unique<DeadReckoning>(DeadReckoning::Primary::kOdometry, options);
  if (mode == "icp") return std::make_unique<DeadReckoning>(DeadReckoning::Primary::kIcp, options);
  throw std::invalid_argument("unknown estimator mode '" + mode + "' (window, kf, odometry, icp)");
}

}  // namespace tofslam::backend
