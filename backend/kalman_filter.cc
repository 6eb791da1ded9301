#include "backend/kalman_filter.h"

#include <chrono>
#include <cmath>
#include <limits>

#include "backend/dead_reckoning.h"
#include "backend/measurement_models.h"

namespace tofslam::backend {
namespace {

Eigen::Matrix3d PlanarRotation(double yaw) {
  Eigen::Matrix3d G = Eigen::Matrix3d::Identity();
  G.topLeftCorner<2, 2>() = Eigen::Rotation2Dd(yaw).toRotationMatrix();
  return G;
}

// Planar covariance in the world frame of a quantity whose noise is given in the base tangent at
// yaw (the right-perturbation covariance of sensors/geometry.h): x_true = x ⊕ δ.
Eigen::Matrix3d WorldCovariance(const Eigen::Matrix3d& base_cov, double yaw) {
  const Eigen::Matrix3d G = PlanarRotation(yaw);
  return G * base_cov * G.transpose();
}

// Planar rows (δx, δy, δyaw) of a base-frame tangent Jacobian.
Eigen::Matrix3d PlanarRows(const Eigen::Matrix<double, 6, 3>& J) {
  Eigen::Matrix3d out;
  out << J.row(0), J.row(1), J.row(5);
  return out;
}

}  // namespace

KalmanFilter::KalmanFilter(const EstimatorOptions& options)
    : options_(options), gate_(options.kf.gate_reopen_after), streak_(options.kf.relocalization) {}

Eigen::Isometry3d KalmanFilter::LatestPose() const { return Se2ToSe3(x_); }

template <int M>
bool KalmanFilter::Update(const Eigen::Matrix<double, M, 1>& y,
                          const Eigen::Matrix<double, M, 9>& H,
                          const Eigen::Matrix<double, M, M>& R, double gate_chi2,
                          const std::string& kind, bool* passed) {
  Eigen::Matrix<double, M, M> S = H * Pa_ * H.transpose() + R;
  const double chi2 = y.dot(S.ldlt().solve(y));
  if (passed) *passed = chi2 <= gate_chi2;
  const GateDecision decision = gate_.Decide(chi2, gate_chi2, kind, &stats_.rejections);
  if (decision == GateDecision::kReject) return false;
  if (decision == GateDecision::kReopen) {
    // Re-acceptance after a run of rejections: S is inflated to S * chi2 / gate, which is the same
    // as a measurement noise R' = a R + (a - 1) H P H^T >= R, so the correction is a gentle pull.
    S *= chi2 / gate_chi2;
  }
  // Standard EKF update (Joseph form for symmetry): K = P H^T S^-1.
  const Eigen::Matrix<double, 9, M> K = Pa_ * H.transpose() * S.inverse();
  xa_ += K * y;
  xa_(2) = WrapAngle(xa_(2));
  xa_(5) = WrapAngle(xa_(5));
  const Matrix9 I_KH = Matrix9::Identity() - K * H;
  const Eigen::Matrix<double, M, M> R_eff = S - H * Pa_ * H.transpose();
  Pa_ = I_KH * Pa_ * I_KH.transpose() + K * R_eff * K.transpose();
  Pa_ = 0.5 * (Pa_ + Pa_.transpose());
  return true;
}

bool KalmanFilter::CorrectWithTag(const LandmarkObservation& obs, int64_t keyframe_id, double stamp,
                                  std::vector<RejectedFix>* rejected) {
  const Landmark* tag = options_.landmarks.Find(obs.tag_id);
  if (tag == nullptr) {
    ++stats_.rejections["landmark_unknown_id"];  // the filter keeps no landmark states
    return false;
  }
  // Eq. (6): absolute base pose from the tag, T_world_base = T_world_tag (T_base_cam T_cam_tag)^-1,
  // with its covariance propagated from the observation's information (base tangent), as a direct
  // planar observation z = (x, y, yaw) of the current state.
  const Eigen::Isometry3d T_world_base =
      BasePoseFromTag(tag->T_world_tag, options_.T_base_cam, obs.T_cam_tag);
  const Matrix6d cov_tag =
      RegularizedInverse(obs.information, options_.kf.min_information_eigenvalue);
  const Eigen::Vector3d z = Se3ToSe2(T_world_base);
  const Eigen::Matrix3d R = WorldCovariance(
      PlanarBlock(BasePoseFromTagCovariance(options_.T_base_cam, obs.T_cam_tag, cov_tag)), z.z());
  Eigen::Vector3d y = z - xa_.segment<3>(3);
  y.z() = WrapAngle(y.z());
  Eigen::Matrix<double, 3, 9> H = Eigen::Matrix<double, 3, 9>::Zero();
  H.middleCols<3>(3).setIdentity();
  bool passed = false;
  if (Update<3>(y, H, R, options_.kf.tag_gate_chi2, "landmark", &passed))
    ++stats_.factors["landmark"];
  if (!passed) rejected->push_back({keyframe_id, stamp, obs, T_world_base});
  return passed;
}

void KalmanFilter::UpdateStreak(const KeyframeMeasurements& m, bool any_passed,
                                const std::vector<RejectedFix>& rejected) {
  if (any_passed) {
    streak_.Clear();
    return;
  }
  if (rejected.empty()) return;
  for (const RejectedFix& f : rejected) streak_.Add(f);
  std::map<int64_t, Eigen::Isometry3d> poses = poses_;
  poses[m.keyframe_id] = Se2ToSe3(xa_.segment<3>(3));
  const std::optional<RelocalizationFix> fix = streak_.Check(poses, m.keyframe_id);
  if (!fix) return;
  // Reset the current state onto the agreeing fixes, with the covariance of the most certain one
  // (their mean is at least as good) and no correlation with the previous state or the offsets
  // (the fix says nothing about them).
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  double best_trace = std::numeric_limits<double>::infinity();
  for (const RejectedFix& f : fix->agreeing) {
    const Matrix6d cov =
        RegularizedInverse(f.observation.information, options_.kf.min_information_eigenvalue);
    const Eigen::Vector3d z = Se3ToSe2(f.T_world_base_fix);
    const Eigen::Matrix3d Rf = WorldCovariance(
        PlanarBlock(BasePoseFromTagCovariance(options_.T_base_cam, f.observation.T_cam_tag, cov)),
        z.z());
    if (Rf.trace() < best_trace) {
      best_trace = Rf.trace();
      R = Rf;
    }
  }
  xa_.segment<3>(3) = Se3ToSe2(fix->T_world_base_newest);
  Pa_.middleRows<3>(3).setZero();
  Pa_.middleCols<3>(3).setZero();
  Pa_.block<3, 3>(3, 3) = R;
  streak_.Clear();
  gate_.Reset();
  ++stats_.factors["relocalization"];
}

void KalmanFilter::CorrectWithRangeBearing(const RangeBearingObservation& obs) {
  auto it = options_.point_landmarks.find(obs.landmark_id);
  if (it == options_.point_landmarks.end()) {
    ++stats_.rejections["range_bearing_unknown_id"];
    return;
  }
  // h(x) = [|l - p|, atan2(l_y - y, l_x - x) - yaw]: range and bearing in the base frame.
  const double dx = it->second.x() - xa_(3), dy = it->second.y() - xa_(4);
  const double q = dx * dx + dy * dy, r = std::sqrt(q);
  if (r < 1e-6) {
    ++stats_.rejections["range_bearing_invalid"];
    return;
  }
  Eigen::Vector2d y(obs.range_m - r, WrapAngle(obs.bearing_rad - (std::atan2(dy, dx) - xa_(5))));
  Eigen::Matrix<double, 2, 9> H = Eigen::Matrix<double, 2, 9>::Zero();
  H(0, 3) = -dx / r;
  H(0, 4) = -dy / r;
  H(1, 3) = dy / q;
  H(1, 4) = -dx / q;
  H(1, 5) = -1.0;
  const Eigen::Matrix2d R = Eigen::Vector2d(obs.sigma_range_m * obs.sigma_range_m,
                                            obs.sigma_bearing_rad * obs.sigma_bearing_rad)
                                .asDiagonal();
  if (Update<2>(y, H, R, options_.kf.range_bearing_gate_chi2, "range_bearing"))
    ++stats_.factors["range_bearing"];
}

void KalmanFilter::AddKeyframe(const KeyframeMeasurements& m) {
  const auto start = std::chrono::steady_clock::now();
  if (!initialized_) Initialize(m);
  // 1.-2. Delayed state and prediction.
  const RelativePoseMeasurement* predict = Predict(m);
  // 3. ICP as a measurement of both states, when the odometry made the prediction.
  if (m.odometry && predict == &*m.odometry && m.icp) CorrectWithIcp(*m.icp);
  // 4. Absolute corrections.
  bool any_passed = false;
  std::vector<RejectedFix> rejected;
  for (const LandmarkObservation& obs : m.landmarks)
    any_passed |= CorrectWithTag(obs, m.keyframe_id, m.stamp, &rejected);
  UpdateStreak(m, any_passed, rejected);
  for (const RangeBearingObservation& obs : m.range_bearing) CorrectWithRangeBearing(obs);
  // 5. Marginalize the clone: keep the current block and the offsets.
  x_ = xa_.segment<3>(3);
  c_ = xa_.tail<3>();
  P_ = Pa_.bottomRightCorner<6, 6>();
  if (calibration_observed_) stats_.odometry_calibration = {c_(0), c_(1), c_(2)};
  const Eigen::Isometry3d T = Se2ToSe3(x_);
  poses_[m.keyframe_id] = T;
  pending_.push_back({m.keyframe_id, m.stamp, T});
  stats_.solve_ms.push_back(
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
}

void KalmanFilter::Initialize(const KeyframeMeasurements& m) {
  bool from_landmark = false;
  x_ = Se3ToSe2(InitialPose(options_, m, &from_landmark));
  const double sm = from_landmark ? 1.0 : options_.kf.initial_sigma_m;
  const double sr = from_landmark ? 1.0 : options_.kf.initial_sigma_rad;
  P_.setIdentity();  // the offsets' prior N(0, I)
  P_.topLeftCorner<3, 3>() = Eigen::Vector3d(sm * sm, sm * sm, sr * sr).asDiagonal();
  initialized_ = true;
}

// 1. Delayed state: xa = [x_prev; x_curr; c] with x_curr = x_prev (fully correlated).
// 2. Prediction x_curr = x_prev (+) u(c), u(c) = u0 (+) J_c c the odometry calibrated by the
//    offsets (its first-order model, sensors/measurements.h); the noise of u is in the current
//    base tangent, so in the world it is rotated by the predicted yaw: Q_w = G(yaw_curr) Q G^T.
//    With [x_prev; c] -> [x_prev; x_curr; c] linearized as A = [I 0; F F_c; 0 I],
//    Pa = A P A^T + diag(0, Q_w, 0), F = d(x (+) u)/dx and F_c = G(yaw_curr) J_c.
const RelativePoseMeasurement* KalmanFilter::Predict(const KeyframeMeasurements& m) {
  const RelativePoseMeasurement* predict = SelectPrediction(m);
  Eigen::Vector3d x_curr = x_;
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity(), F_c = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();
  if (predict != nullptr) {
    const bool calibrated =
        options_.window.estimate_odometry_calibration && predict->HasCalibration();
    const Eigen::Matrix3d J_c =
        calibrated ? PlanarRows(predict->calibration_jacobian) : Eigen::Matrix3d::Zero();
    const Eigen::Vector3d u = PlanarCompose(Se3ToSe2(predict->T_a_b), J_c * c_);
    x_curr = PlanarCompose(x_, u);
    const double c = std::cos(x_.z()), s = std::sin(x_.z());
    F(0, 2) = -s * u.x() - c * u.y();
    F(1, 2) = c * u.x() - s * u.y();
    F_c = PlanarRotation(x_curr.z()) * J_c;
    const Matrix6d& information =
        calibrated ? predict->information_given_calibration : predict->information;
    Q = WorldCovariance(
        PlanarBlock(RegularizedInverse(information, options_.kf.min_information_eigenvalue)),
        x_curr.z());
    calibration_observed_ |= calibrated;
  } else if (!poses_.empty()) {
    // Nothing says how the robot moved (a kidnap, sensors off): the state is held with a
    // covariance grown by 1 m and 1 rad, as the window's weak identity factor, so the next tag
    // fix can bring it back.
    ++stats_.rejections["no_relative_measurement"];
    Q = Eigen::Matrix3d::Identity();
  }
  Eigen::Matrix<double, 9, 6> A = Eigen::Matrix<double, 9, 6>::Zero();
  A.topLeftCorner<3, 3>().setIdentity();
  A.block<3, 3>(3, 0) = F;
  A.block<3, 3>(3, 3) = F_c;
  A.bottomRightCorner<3, 3>().setIdentity();
  xa_ << x_, x_curr, c_;
  Pa_ = A * P_ * A.transpose();
  Pa_.block<3, 3>(3, 3) += Q;
  return predict;
}

// What predicts the current state: the odometry, else ICP, else nothing.
const RelativePoseMeasurement* KalmanFilter::SelectPrediction(const KeyframeMeasurements& m) {
  if (m.odometry.has_value()) {
    ++stats_.factors["odometry"];
    return &*m.odometry;
  }
  if (m.icp.has_value()) {
    ++stats_.factors["icp"];
    return &*m.icp;
  }
  return nullptr;
}

// The ICP displacement as a measurement of both states: h = x_prev (-) x_curr (in x_prev's
// frame).
void KalmanFilter::CorrectWithIcp(const RelativePoseMeasurement& icp) {
  const Eigen::Vector3d z = Se3ToSe2(icp.T_a_b);
  const Eigen::Vector3d xp = xa_.head<3>(), xc = xa_.segment<3>(3);
  const Eigen::Vector3d h = PlanarBetween(xp, xc);
  Eigen::Vector3d y = z - h;
  y.z() = WrapAngle(y.z());
  const double c = std::cos(xp.z()), s = std::sin(xp.z());
  const Eigen::Vector2d d = xc.head<2>() - xp.head<2>();
  Eigen::Matrix<double, 3, 9> H = Eigen::Matrix<double, 3, 9>::Zero();
  H.block<2, 2>(0, 0) << -c, -s, s, -c;
  H(0, 2) = -s * d.x() + c * d.y();
  H(1, 2) = -c * d.x() - s * d.y();
  H(2, 2) = -1.0;
  H.block<2, 2>(0, 3) << c, s, -s, c;
  H(2, 5) = 1.0;
  // The ICP noise is in the current base tangent; in x_prev's frame it is rotated by z's yaw.
  const Eigen::Matrix3d R = WorldCovariance(
      PlanarBlock(RegularizedInverse(icp.information, options_.kf.min_information_eigenvalue)),
      z.z());
  if (Update<3>(y, H, R, options_.kf.icp_gate_chi2, "icp")) ++stats_.factors["icp"];
}

std::vector<FinalizedKeyframe> KalmanFilter::TakeFinalized() {
  std::vector<FinalizedKeyframe> out;
  out.swap(pending_);
  return out;
}

}  // namespace tofslam::backend
