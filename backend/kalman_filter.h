// The baseline of the paper (section 3.3): a planar extended Kalman filter over x = (x, y, yaw) of
// the base and the odometry's calibration offsets c (steering zero, wheel-radius scale,
// right/left ratio, in prior sigmas: sensors/measurements.h), the "failure between the wheel
// encoder data and the image vectors" the paper's filter estimates. Per keyframe:
//   1. clone the previous state (delayed state, so ICP's displacement between the previous and
//      the current keyframe is a measurement of both, not of the current state alone);
//   2. predict the current state with the encoder odometry, calibrated by the current c (ICP when
//      a robot has no odometry);
//   3. correct with the ICP displacement (when odometry was the prediction): through the
//      prediction's dependence on c, this also corrects c;
//   4. correct with absolute landmark fixes: known tags through eq. (6), point landmarks through
//      range and bearing; every correction is gated by its Mahalanobis distance;
//   5. drop the clone.
// Known-tag fixes rejected by the gate join a streak (backend/relocalization.h); when they agree
// with each other the current state is reset onto them (relocalization) instead of waiting for the
// gate to reopen.
// The filter never revises the past, so every keyframe is final when it is added.
#pragma once

#include <Eigen/Core>

#include "backend/estimator.h"
#include "backend/relocalization.h"
#include "backend/reopening_gate.h"

namespace tofslam::backend {

class KalmanFilter : public Estimator {
 public:
  explicit KalmanFilter(const EstimatorOptions& options);

  std::string Name() const override { return "kf"; }
  void AddKeyframe(const KeyframeMeasurements& m) override;
  Eigen::Isometry3d LatestPose() const override;
  std::map<int64_t, Eigen::Isometry3d> Poses() const override { return poses_; }
  std::vector<FinalizedKeyframe> TakeFinalized() override;
  void Finish() override {}
  EstimatorStats Stats() const override { return stats_; }

  // Current planar state and covariance (for tests).
  const Eigen::Vector3d& state() const { return x_; }
  Eigen::Matrix3d covariance() const { return P_.topLeftCorner<3, 3>(); }

 private:
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  using Vector9 = Eigen::Matrix<double, 9, 1>;
  using Matrix9 = Eigen::Matrix<double, 9, 9>;
  // Gated EKF update of the augmented state xa = [x_prev; x_curr; c] with innovation y, Jacobian
  // H (m x 9) and noise R; `kind` names the counters. Returns whether it was applied.
  // *passed (optional) tells whether the chi2 was inside the gate (not only reopened).
  template <int M>
  bool Update(const Eigen::Matrix<double, M, 1>& y, const Eigen::Matrix<double, M, 9>& H,
              const Eigen::Matrix<double, M, M>& R, double gate_chi2, const std::string& kind,
              bool* passed = nullptr);
  // Returns whether the fix passed its gate; a rejected known-tag fix is appended to *rejected.
  bool CorrectWithTag(const LandmarkObservation& obs, int64_t keyframe_id, double stamp,
                      std::vector<RejectedFix>* rejected);
  void UpdateStreak(const KeyframeMeasurements& m, bool any_passed,
                    const std::vector<RejectedFix>& rejected);
  void CorrectWithRangeBearing(const RangeBearingObservation& obs);
  // The steps of AddKeyframe: the first state, the delayed-state prediction (returns the
  // relative measurement it used, if any) and the ICP displacement as a measurement of both.
  void Initialize(const KeyframeMeasurements& m);
  const RelativePoseMeasurement* Predict(const KeyframeMeasurements& m);
  const RelativePoseMeasurement* SelectPrediction(const KeyframeMeasurements& m);
  void CorrectWithIcp(const RelativePoseMeasurement& icp);

  EstimatorOptions options_;
  bool initialized_ = false;
  Eigen::Vector3d x_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d c_ = Eigen::Vector3d::Zero();  // calibration offsets, prior N(0, I)
  Matrix6 P_ = Matrix6::Identity();              // of [x; c]
  bool calibration_observed_ = false;            // an odometry increment depended on c
  Vector9 xa_ = Vector9::Zero();                 // augmented state during one keyframe
  Matrix9 Pa_ = Matrix9::Identity();
  ReopeningGate gate_;
  RejectionStreak streak_;
  std::map<int64_t, Eigen::Isometry3d> poses_;
  std::vector<FinalizedKeyframe> pending_;
  EstimatorStats stats_;
};

}  // namespace tofslam::backend
