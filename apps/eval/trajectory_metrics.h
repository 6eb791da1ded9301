// Trajectory error metrics with the TUM RGB-D benchmark definitions (Sturm et al., "A Benchmark for
// the Evaluation of RGB-D SLAM Systems", IROS 2012, sec. VI; the evaluate_ate.py / evaluate_rpe.py
// tools):
//  - association: each estimate stamp is paired with a ground-truth stamp closer than max_dt,
//    greedily from the list of all candidate pairs sorted by |dt|, each stamp used at most once
//    (associate.py with offset 0);
//  - ATE: RMSE (and mean/median/max) of the translational residuals ||p_gt - (s R p_est + t)||
//  after
//    the closed-form alignment (Horn / Umeyama) that minimises them; s = 1 unless Sim(3) is asked;
//  - RPE: E_i = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j) over pairs of matched poses (Q ground truth, P the
//    aligned estimate), RMSE of ||trans(E_i)|| and of the rotation angle of E_i, (a) for pairs
//    Δ seconds apart and (b) per metre travelled, for segments of a given ground-truth path length.
// Eigen only, so the backend and the apps can both use it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "sensors/io/tum_io.h"

namespace tofslam::eval {

struct TrajectoryErrorOptions {
  double max_dt_s = 0.02;    // association: |t_gt - t_est| must be < this (strict, as associate.py)
  bool sim3 = false;         // also estimate a scale (monocular estimates); SE(3) otherwise
  double rpe_delta_s = 1.0;  // RPE over pairs this many seconds apart
  double rpe_delta_m = 1.0;  // RPE per metre: segments of at least this ground-truth path length
  // Returns an empty string when valid, otherwise what is wrong.
  std::string Validate() const;
};

struct TrajectoryErrors {
  TrajectoryErrorOptions options;  // what these errors were computed with
  size_t pairs = 0;                // matched (gt, est) pairs; 0 when fewer than 3 could be matched
  std::string failure;             // when pairs == 0: why (association or a degenerate alignment)
  // Absolute trajectory error after aligning the estimate onto the ground truth, metres.
  double ate_rmse_m = kNaN;
  double ate_mean_m = kNaN;
  double ate_median_m = kNaN;
  double ate_max_m = kNaN;
  // The alignment: p_gt ≈ scale * R * p_est + t, with (R, t) = T_gt_est.
  double scale = 1.0;
  Eigen::Isometry3d T_gt_est = Eigen::Isometry3d::Identity();
  // RPE over pairs of matched poses rpe_delta_s apart in time (the end pose is the estimate pose
  // closest to t + Δ, used only when it has a ground-truth match; evaluate_rpe.py --fixed_delta).
  double rpe_trans_rmse_m = kNaN;
  double rpe_rot_rmse_deg = kNaN;
  size_t rpe_pairs = 0;
  // RPE per metre travelled: mean over segments (one per start pose) of ||trans(E)|| / length and
  // angle(E) / length, where length >= rpe_delta_m is the segment's ground-truth path length.
  double rpe_trans_m_per_m = kNaN;
  double rpe_rot_deg_per_m = kNaN;
  size_t rpe_segments = 0;
  double gt_length_m = kNaN;  // path length of the matched ground truth
  double duration_s = kNaN;   // from the first to the last matched stamp
  // Per matched pair, in stamp order (for error-over-time plots): the estimate stamps and errors.
  std::vector<double> stamps;
  std::vector<double> ate_errors_m;
  std::vector<StampedPose> matched_gt;        // the matched ground-truth poses
  std::vector<StampedPose> aligned_estimate;  // the matched estimate poses after the alignment

  // "key value" lines, one per metric (what trajectory_eval prints): pairs, ate_rmse_m, ate_mean_m,
  // ate_median_m, ate_max_m, alignment (se3|sim3), scale, rpe_delta_s, rpe_pairs, rpe_trans_rmse_m,
  // rpe_rot_rmse_deg, rpe_delta_m, rpe_segments, rpe_trans_m_per_m, rpe_rot_deg_per_m, gt_length_m,
  // duration_s.
  std::string Summary() const;

  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
};

// A metric's value as the "key value" summaries print it: %.9g, "nan" for NaN.
std::string FormatValue(double v);

// Index pairs (gt index, est index), sorted by stamp, as TUM's associate.py chooses them.
std::vector<std::pair<size_t, size_t>> AssociateByStamp(const std::vector<StampedPose>& gt,
                                                        const std::vector<StampedPose>& est,
                                                        double max_dt_s);

struct Alignment {
  bool ok = false;  // false with fewer than 3 points or a degenerate (zero-spread) estimate
  Eigen::Isometry3d T_data_model = Eigen::Isometry3d::Identity();
  double scale = 1.0;
};
// Least-squares alignment data ≈ scale * R * model + t (Umeyama 1991, via SVD of the
// cross-covariance, with the reflection fix); scale fixed to 1 unless with_scale.
Alignment AlignUmeyama(const std::vector<Eigen::Vector3d>& model,
                       const std::vector<Eigen::Vector3d>& data, bool with_scale);

// Reads a TUM trajectory the way TUM's tools do (associate.py keys a dict by stamp): lines in any
// order are sorted by stamp and, of several lines with the same stamp, the last one wins (the real
// fr2/desk ground truth has such a pair). Field errors still throw InputError "file:line: ...".
// `duplicates`, when given, receives the number of lines that were replaced.
std::vector<StampedPose> ReadTumFileForEvaluation(const std::string& path,
                                                  size_t* duplicates = nullptr);

// All metrics above; never throws on bad data (too few pairs: pairs = 0 and NaN metrics).
TrajectoryErrors EvaluateTrajectory(const std::vector<StampedPose>& gt,
                                    const std::vector<StampedPose>& est,
                                    const TrajectoryErrorOptions& options);

}  // namespace tofslam::eval
