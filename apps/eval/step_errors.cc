#include "apps/eval/step_errors.h"

#include <cmath>
#include <numeric>
#include <stdexcept>

#include "apps/eval/trajectory_metrics.h"

namespace tofslam::eval {
namespace {

double Mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double StdDev(const std::vector<double>& v) {
  const double m = Mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size()));
}

double Lag1Autocorrelation(const std::vector<double>& v) {
  const double m = Mean(v);
  double num = 0.0, den = 0.0;
  for (size_t i = 0; i < v.size(); ++i) {
    den += (v[i] - m) * (v[i] - m);
    if (i + 1 < v.size()) num += (v[i] - m) * (v[i + 1] - m);
  }
  return den > 0 ? num / den : 0.0;
}

}  // namespace

std::string StepErrorOptions::Validate() const {
  if (!(max_dt_s > 0)) return "max_dt_s must be positive";
  if (!(max_turn_deg >= 0 && max_turn_deg <= 180)) return "max_turn_deg must be in [0, 180]";
  return "";
}

// One step's error: the translation of E in the ground truth's frame at i, split along the
// ground-truth step; the heading as E's rotation vector (in that frame) on the world z axis.
StepErrors EvaluateSteps(const std::vector<StampedPose>& gt, const std::vector<StampedPose>& est,
                         const StepErrorOptions& options) {
  const std::string invalid = options.Validate();
  if (!invalid.empty()) throw std::invalid_argument("StepErrorOptions: " + invalid);
  StepErrors r;
  const auto matches = AssociateByStamp(gt, est, options.max_dt_s);
  double length_sum = 0.0;
  for (size_t k = 0; k + 1 < matches.size(); ++k) {
    const Eigen::Isometry3d& Q_i = gt[matches[k].first].pose;
    const Eigen::Isometry3d& Q_j = gt[matches[k + 1].first].pose;
    const Eigen::Isometry3d& P_i = est[matches[k].second].pose;
    const Eigen::Isometry3d& P_j = est[matches[k + 1].second].pose;
    const Eigen::Isometry3d dQ = Q_i.inverse() * Q_j;
    if (Eigen::AngleAxisd(dQ.linear()).angle() > options.max_turn_deg * M_PI / 180.0) continue;
    const Eigen::Isometry3d E = dQ.inverse() * (P_i.inverse() * P_j);
    // E maps the estimate's end frame into the true one: its translation in Q_j's frame; the
    // along direction is the true step in Q_i's frame, rotated into Q_j's.
    const Eigen::Vector3d step_i = dQ.translation();
    const double length = step_i.norm();
    const Eigen::Vector3d dir_j = length > 0
                                      ? Eigen::Vector3d(dQ.linear().transpose() * step_i / length)
                                      : Eigen::Vector3d::Zero();
    const Eigen::Vector3d e = E.translation();
    const double along = e.dot(dir_j);
    const Eigen::AngleAxisd aa(E.linear());
    const Eigen::Vector3d rotvec_world = Q_j.linear() * (aa.angle() * aa.axis());
    r.stamps.push_back(est[matches[k].second].stamp);
    r.along_m.push_back(along);
    r.lateral_m.push_back((e - along * dir_j).norm());
    r.heading_deg.push_back(rotvec_world.z() * 180.0 / M_PI);
    length_sum += length;
  }
  if (r.along_m.size() < 2) {
    r.failure = "only " + std::to_string(r.along_m.size()) + " steps kept (2 needed)";
    return r;
  }
  r.steps = r.along_m.size();
  r.step_length_mean_m = length_sum / static_cast<double>(r.steps);
  r.along_bias_m = Mean(r.along_m);
  r.along_std_m = StdDev(r.along_m);
  r.along_bias_fraction = length_sum > 0 ? r.along_bias_m * r.steps / length_sum : 0.0;
  double lat2 = 0.0;
  for (double x : r.lateral_m) lat2 += x * x;
  r.lateral_rms_m = std::sqrt(lat2 / static_cast<double>(r.steps));
  r.heading_bias_deg = Mean(r.heading_deg);
  r.heading_std_deg = StdDev(r.heading_deg);
  r.heading_lag1_autocorrelation = Lag1Autocorrelation(r.heading_deg);
  return r;
}

std::string StepErrors::Summary() const {
  std::string s;
  auto line = [&](const char* key, const std::string& value) {
    s += std::string(key) + " " + value + "\n";
  };
  line("steps", std::to_string(steps));
  line("step_length_mean_m", FormatValue(step_length_mean_m));
  line("step_along_bias_m", FormatValue(along_bias_m));
  line("step_along_std_m", FormatValue(along_std_m));
  line("step_along_bias_fraction", FormatValue(along_bias_fraction));
  line("step_lateral_rms_m", FormatValue(lateral_rms_m));
  line("step_heading_bias_deg", FormatValue(heading_bias_deg));
  line("step_heading_std_deg", FormatValue(heading_std_deg));
  line("step_heading_lag1_autocorrelation", FormatValue(heading_lag1_autocorrelation));
  return s;
}

}  // namespace tofslam::eval
