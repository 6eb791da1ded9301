#include "apps/eval/trajectory_metrics.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>
#include <tuple>

#include "sensors/geometry.h"
#include "sensors/text_table.h"

namespace tofslam::eval {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

double Rmse(const std::vector<double>& v) {
  if (v.empty()) return TrajectoryErrors::kNaN;
  double sum_sq = 0.0;
  for (double x : v) sum_sq += x * x;
  return std::sqrt(sum_sq / static_cast<double>(v.size()));
}

double Mean(const std::vector<double>& v) {
  if (v.empty()) return TrajectoryErrors::kNaN;
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

// numpy.median: the mean of the two middle values for an even count.
double Median(std::vector<double> v) {
  if (v.empty()) return TrajectoryErrors::kNaN;
  const size_t n = v.size();
  std::nth_element(v.begin(), v.begin() + n / 2, v.end());
  const double upper = v[n / 2];
  if (n % 2 == 1) return upper;
  const double lower = *std::max_element(v.begin(), v.begin() + n / 2);
  return 0.5 * (lower + upper);
}

// Indices of `poses` in increasing stamp order (inputs from files are sorted already; code callers
// might not be).
std::vector<size_t> StampOrder(const std::vector<StampedPose>& poses) {
  std::vector<size_t> order(poses.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return poses[a].stamp < poses[b].stamp; });
  return order;
}

// The relative-pose error of Sturm et al. (2012), eq. (1): E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j).
Eigen::Isometry3d RelativeError(const Eigen::Isometry3d& Q_i, const Eigen::Isometry3d& Q_j,
                                const Eigen::Isometry3d& P_i, const Eigen::Isometry3d& P_j) {
  return (Q_i.inverse() * Q_j).inverse() * (P_i.inverse() * P_j);
}

}  // namespace

std::string FormatValue(double v) {
  if (std::isnan(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}

std::string TrajectoryErrorOptions::Validate() const {
  if (!(std::isfinite(max_dt_s) && max_dt_s > 0.0)) return "max_dt_s must be > 0";
  if (!(std::isfinite(rpe_delta_s) && rpe_delta_s > 0.0)) return "rpe_delta_s must be > 0";
  if (!(std::isfinite(rpe_delta_m) && rpe_delta_m > 0.0)) return "rpe_delta_m must be > 0";
  return "";
}

std::vector<std::pair<size_t, size_t>> AssociateByStamp(const std::vector<StampedPose>& gt,
                                                        const std::vector<StampedPose>& est,
                                                        double max_dt_s) {
  const std::vector<size_t> gt_order = StampOrder(gt);
  std::vector<double> gt_stamps(gt.size());
  for (size_t k = 0; k < gt.size(); ++k) gt_stamps[k] = gt[gt_order[k]].stamp;

  // Every candidate (|dt|, t_gt, t_est) with |dt| < max_dt, like associate.py's potential_matches;
  // sorting the tuples orders by |dt|, then by the gt stamp, then by the estimate stamp.
  struct Candidate {
    double abs_dt, t_gt, t_est;
    size_t gi, ei;
  };
  std::vector<Candidate> candidates;
  for (size_t ei = 0; ei < est.size(); ++ei) {
    const double t = est[ei].stamp;
    if (!std::isfinite(t)) continue;
    auto it = std::lower_bound(gt_stamps.begin(), gt_stamps.end(), t - max_dt_s);
    // Step back one so that rounding in t - max_dt cannot drop a candidate; the |dt| test decides.
    if (it != gt_stamps.begin()) --it;
    for (; it != gt_stamps.end() && *it <= t + max_dt_s; ++it) {
      const double abs_dt = std::abs(*it - t);  // associate.py: abs(a - (b + offset)), offset 0
      if (abs_dt < max_dt_s) {
        const size_t k = static_cast<size_t>(it - gt_stamps.begin());
        candidates.push_back({abs_dt, *it, t, gt_order[k], ei});
      }
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return std::tie(a.abs_dt, a.t_gt, a.t_est) < std::tie(b.abs_dt, b.t_gt, b.t_est);
  });
  std::vector<bool> gt_used(gt.size(), false), est_used(est.size(), false);
  std::vector<std::pair<size_t, size_t>> matches;
  for (const Candidate& c : candidates) {
    if (gt_used[c.gi] || est_used[c.ei]) continue;
    gt_used[c.gi] = est_used[c.ei] = true;
    matches.emplace_back(c.gi, c.ei);
  }
  // associate.py returns the matches sorted by (t_gt, t_est).
  std::sort(matches.begin(), matches.end(), [&](const auto& a, const auto& b) {
    return std::make_pair(gt[a.first].stamp, est[a.second].stamp) <
           std::make_pair(gt[b.first].stamp, est[b.second].stamp);
  });
  return matches;
}

std::vector<StampedPose> ReadTumFileForEvaluation(const std::string& path, size_t* duplicates) {
  std::vector<StampedPose> poses;
  for (const TextRow& row : ReadTextTable(path)) {
    poses.push_back(ParseTumFields(row.fields, path, row.line));
  }
  // Stable: equal stamps keep file order, so the last of them is the one associate.py would use.
  std::stable_sort(poses.begin(), poses.end(),
                   [](const StampedPose& a, const StampedPose& b) { return a.stamp < b.stamp; });
  std::vector<StampedPose> unique;
  size_t replaced = 0;
  for (const StampedPose& p : poses) {
    if (!unique.empty() && unique.back().stamp == p.stamp) {
      unique.back() = p;
      ++replaced;
    } else {
      unique.push_back(p);
    }
  }
  if (duplicates) *duplicates = replaced;
  return unique;
}

Alignment AlignUmeyama(const std::vector<Eigen::Vector3d>& model,
                       const std::vector<Eigen::Vector3d>& data, bool with_scale) {
  Alignment out;
  const size_t n = model.size();
  if (n < 3 || data.size() != n) return out;
  Eigen::Vector3d mean_model = Eigen::Vector3d::Zero(), mean_data = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < n; ++k) {
    mean_model += model[k];
    mean_data += data[k];
  }
  mean_model /= static_cast<double>(n);
  mean_data /= static_cast<double>(n);
  // Cross-covariance Sigma = 1/n sum (d - mean_d)(m - mean_m)^T and the model's spread.
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  double var_model = 0.0;
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d m = model[k] - mean_model;
    sigma += (data[k] - mean_data) * m.transpose();
    var_model += m.squaredNorm();
  }
  sigma /= static_cast<double>(n);
  var_model /= static_cast<double>(n);
  if (!sigma.allFinite() || !std::isfinite(var_model)) return out;
  if (with_scale && var_model <= 1e-12) return out;  // positions within ~1 µm: no scale

  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d& U = svd.matrixU();
  const Eigen::Matrix3d& V = svd.matrixV();
  // Umeyama (1991) eq. (39)/(43): flip the smallest axis if U V^T would be a reflection.
  Eigen::Vector3d s(1.0, 1.0, 1.0);
  if (U.determinant() * V.determinant() < 0.0) s(2) = -1.0;
  const Eigen::Matrix3d R = U * s.asDiagonal() * V.transpose();
  out.scale = with_scale ? svd.singularValues().dot(s) / var_model : 1.0;
  out.T_data_model.linear() = R;
  out.T_data_model.translation() = mean_data - out.scale * R * mean_model;
  out.ok = true;
  return out;
}

TrajectoryErrors EvaluateTrajectory(const std::vector<StampedPose>& gt,
                                    const std::vector<StampedPose>& est,
                                    const TrajectoryErrorOptions& options) {
  const std::string invalid = options.Validate();
  if (!invalid.empty()) throw std::invalid_argument("TrajectoryErrorOptions: " + invalid);
  TrajectoryErrors r;
  r.options = options;
  const auto matches = AssociateByStamp(gt, est, options.max_dt_s);
  if (matches.size() < 3) {
    r.failure = "only " + std::to_string(matches.size()) +
                " estimated poses have a ground-truth stamp within max_dt_s (3 needed)";
    return r;
  }

  std::vector<Eigen::Vector3d> p_est, p_gt;
  for (const auto& [gi, ei] : matches) {
    p_gt.push_back(gt[gi].pose.translation());
    p_est.push_back(est[ei].pose.translation());
  }
  const Alignment a = AlignUmeyama(p_est, p_gt, options.sim3);
  if (!a.ok || !std::isfinite(a.scale) || !(a.scale > 0) || !a.T_data_model.matrix().allFinite()) {
    r.failure =
        std::to_string(matches.size()) + " pairs associated, but the " +
        (options.sim3 ? std::string("Sim(3)") : std::string("SE(3)")) +
        " alignment is degenerate (the estimated positions are (nearly) all the same point)";
    return r;
  }
  r.pairs = matches.size();
  r.scale = a.scale;
  r.T_gt_est = a.T_data_model;

  // ATE: translational residuals after the alignment.
  for (size_t k = 0; k < matches.size(); ++k) {
    const StampedPose& g = gt[matches[k].first];
    const StampedPose& e = est[matches[k].second];
    StampedPose aligned;
    aligned.stamp = e.stamp;
    aligned.pose.linear() = a.T_data_model.linear() * e.pose.linear();
    aligned.pose.translation() =
        a.scale * (a.T_data_model.linear() * e.pose.translation()) + a.T_data_model.translation();
    r.stamps.push_back(e.stamp);
    r.ate_errors_m.push_back((g.pose.translation() - aligned.pose.translation()).norm());
    r.matched_gt.push_back(g);
    r.aligned_estimate.push_back(aligned);
  }
  r.ate_rmse_m = Rmse(r.ate_errors_m);
  r.ate_mean_m = Mean(r.ate_errors_m);
  r.ate_median_m = Median(r.ate_errors_m);
  r.ate_max_m = *std::max_element(r.ate_errors_m.begin(), r.ate_errors_m.end());
  r.duration_s = r.stamps.back() - r.stamps.front();

  const auto& Q = r.matched_gt;
  const auto& P = r.aligned_estimate;
  const size_t n = Q.size();

  // RPE at a fixed time offset, as evaluate_rpe.py --fixed_delta: for each start i the estimate
  // pose (of ALL estimate stamps) closest to t_i + Δ; the pair counts only when that pose has a
  // ground-truth match, so a gap in the ground truth drops pairs instead of stretching them
  // across the gap. Like evaluate_rpe.py, a closest pose that is the last estimate is skipped
  // (t_i + Δ runs past the end).
  std::vector<double> est_stamps;
  for (size_t k : StampOrder(est)) est_stamps.push_back(est[k].stamp);
  // matched index by estimate stamp (matches are in gt-stamp order, so sort separately)
  std::vector<std::pair<double, size_t>> matched_by_stamp;
  for (size_t k = 0; k < n; ++k) matched_by_stamp.emplace_back(r.stamps[k], k);
  std::sort(matched_by_stamp.begin(), matched_by_stamp.end());
  std::vector<double> trans_err, rot_err;
  for (size_t i = 0; i < n; ++i) {
    const double target = r.stamps[i] + options.rpe_delta_s;
    size_t c = static_cast<size_t>(std::lower_bound(est_stamps.begin(), est_stamps.end(), target) -
                                   est_stamps.begin());
    if (c > 0 && (c == est_stamps.size() || target - est_stamps[c - 1] < est_stamps[c] - target)) {
      --c;
    }
    if (c + 1 >= est_stamps.size()) continue;
    const auto it = std::lower_bound(matched_by_stamp.begin(), matched_by_stamp.end(),
                                     std::make_pair(est_stamps[c], size_t{0}));
    if (it == matched_by_stamp.end() || it->first != est_stamps[c]) continue;  // no gt there
    const size_t j = it->second;
    if (r.stamps[j] <= r.stamps[i]) continue;
    const Eigen::Isometry3d E = RelativeError(Q[i].pose, Q[j].pose, P[i].pose, P[j].pose);
    trans_err.push_back(TranslationNorm(E));
    rot_err.push_back(RotationAngle(E) * kRadToDeg);
  }
  r.rpe_pairs = trans_err.size();
  r.rpe_trans_rmse_m = Rmse(trans_err);
  r.rpe_rot_rmse_deg = Rmse(rot_err);

  // RPE per metre travelled: segments from each start i to the first j whose ground-truth path
  // length reaches Δ_m; errors divided by that length (the KITTI odometry convention).
  std::vector<double> path(n, 0.0);
  for (size_t k = 1; k < n; ++k) {
    path[k] = path[k - 1] + (Q[k].pose.translation() - Q[k - 1].pose.translation()).norm();
  }
  r.gt_length_m = path.back();
  std::vector<double> trans_per_m, rot_per_m;
  size_t j = 0;
  for (size_t i = 0; i < n; ++i) {
    j = std::max(j, i + 1);
    while (j < n && path[j] - path[i] < options.rpe_delta_m) ++j;
    if (j >= n) break;
    const double length = path[j] - path[i];
    const Eigen::Isometry3d E = RelativeError(Q[i].pose, Q[j].pose, P[i].pose, P[j].pose);
    trans_per_m.push_back(TranslationNorm(E) / length);
    rot_per_m.push_back(RotationAngle(E) * kRadToDeg / length);
  }
  r.rpe_segments = trans_per_m.size();
  r.rpe_trans_m_per_m = Mean(trans_per_m);
  r.rpe_rot_deg_per_m = Mean(rot_per_m);
  return r;
}

std::string TrajectoryErrors::Summary() const {
  std::string s;
  auto line = [&](const char* key, const std::string& value) {
    s += std::string(key) + " " + value + "\n";
  };
  line("pairs", std::to_string(pairs));
  line("ate_rmse_m", FormatValue(ate_rmse_m));
  line("ate_mean_m", FormatValue(ate_mean_m));
  line("ate_median_m", FormatValue(ate_median_m));
  line("ate_max_m", FormatValue(ate_max_m));
  line("alignment", options.sim3 ? "sim3" : "se3");
  line("scale", FormatValue(scale));
  line("rpe_delta_s", FormatValue(options.rpe_delta_s));
  line("rpe_pairs", std::to_string(rpe_pairs));
  line("rpe_trans_rmse_m", FormatValue(rpe_trans_rmse_m));
  line("rpe_rot_rmse_deg", FormatValue(rpe_rot_rmse_deg));
  line("rpe_delta_m", FormatValue(options.rpe_delta_m));
  line("rpe_segments", std::to_string(rpe_segments));
  line("rpe_trans_m_per_m", FormatValue(rpe_trans_m_per_m));
  line("rpe_rot_deg_per_m", FormatValue(rpe_rot_deg_per_m));
  line("gt_length_m", FormatValue(gt_length_m));
  line("duration_s", FormatValue(duration_s));
  return s;
}

}  // namespace tofslam::eval
