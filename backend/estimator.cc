#include "backend/estimator.h"

#include <stdexcept>

#include "backend/dead_reckoning.h"
#include "backend/kalman_filter.h"
#include "backend/sliding_window_smoother.h"

namespace tofslam::backend {

std::vector<std::string> EstimatorModes() {
  std::vector<std::string> out;
  for (const auto& [name, mode] : kEstimatorModeNames) out.push_back(name);
  return out;
}

std::string EstimatorModeName(EstimatorMode mode) {
  for (const auto& [name, m] : kEstimatorModeNames) {
    if (m == mode) return name;
  }
  return "?";
}

EstimatorMode ParseEstimatorMode(const std::string& name) {
  std::string known;
  for (const auto& [n, m] : kEstimatorModeNames) {
    if (name == n) return m;
    known += (known.empty() ? "" : ", ") + std::string(n);
  }
  throw std::invalid_argument("unknown estimator mode '" + name + "' (" + known + ")");
}

std::unique_ptr<Estimator> CreateEstimator(EstimatorMode mode, const EstimatorOptions& options) {
  switch (mode) {
    case EstimatorMode::kWindow:
      if (auto e = options.window.Validate(); !e.empty()) throw std::invalid_argument(e);
      return std::make_unique<SlidingWindowSmoother>(options);
    case EstimatorMode::kKf:
      if (auto e = options.kf.Validate(); !e.empty()) throw std::invalid_argument(e);
      return std::make_unique<KalmanFilter>(options);
    case EstimatorMode::kOdometry:
      return std::make_unique<DeadReckoning>(DeadReckoning::Primary::kOdometry, options);
    case EstimatorMode::kIcp:
      return std::make_unique<DeadReckoning>(DeadReckoning::Primary::kIcp, options);
  }
  throw std::invalid_argument("unknown estimator mode");
}

}  // namespace tofslam::backend
