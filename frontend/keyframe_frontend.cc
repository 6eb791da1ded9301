#include "frontend/keyframe_frontend.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "frontend/cloud_colorizer.h"
#include "sensors/covariance.h"
#include "sensors/geometry.h"

namespace tofslam::frontend {

namespace {

constexpr double kDegToRad = M_PI / 180.0;
// The constant-velocity guess is weak: its covariance makes the tag-visibility test look
// everywhere.
constexpr double kConstantVelocitySigmaM = 1.0;
constexpr double kConstantVelocitySigmaRad = 0.5;
// Colour images kept for pairing with depth frames (bounded memory).
constexpr double kColorBufferS = 2.0;
// Encoder samples kept behind the last keyframe (the colour stamp may lie before it).
constexpr double kEncoderHistoryS = 1.0;
// Colour pairing tolerance when the run has no colour rate.
constexpr double kDefaultColorPeriodS = 0.1;

// Adds the extrinsic calibration uncertainty to a tag observation (tag-frame tangent [δp, δθ]).
Matrix6d InflateTagInformation(const Matrix6d& info, double distance_m, double sigma_m,
                               double sigma_rad) {
  Matrix6d cov = RegularizedInverse(info);
  const double st2 = sigma_m * sigma_m + distance_m * distance_m * sigma_rad * sigma_rad;
  cov.topLeftCorner<3, 3>() += st2 * Eigen::Matrix3d::Identity();
  cov.bottomRightCorner<3, 3>() += sigma_rad * sigma_rad * Eigen::Matrix3d::Identity();
  return RegularizedInverse(cov);
}

// Adds the extrinsic-calibration error and floors to a relative pose's covariance (base frame).
Matrix6d InflateRelativeInformation(const Matrix6d& info, const Eigen::Isometry3d& T_a_b,
                                    double extrinsic_sigma_rad, double min_sigma_m,
                                    double min_sigma_rad) {
  Matrix6d cov = RegularizedInverse(info);
  const double t = TranslationNorm(T_a_b);
  const double r = RotationAngle(T_a_b);
  cov.topLeftCorner<3, 3>() +=
      (min_sigma_m * min_sigma_m + t * t * extrinsic_sigma_rad * extrinsic_sigma_rad) *
      Eigen::Matrix3d::Identity();
  cov.bottomRightCorner<3, 3>() +=
      (min_sigma_rad * min_sigma_rad + r * r * extrinsic_sigma_rad * extrinsic_sigma_rad) *
      Eigen::Matrix3d::Identity();
  return RegularizedInverse(cov);
}

// The power-of-two decimation that brings `width` to at most `max_width`.
int DecimationFor(int width, int max_width) {
  int d = 1;
  while (width / d > max_width) d *= 2;
  return d;
}

}  // namespace

struct KeyframeCompletion {
  DepthFrame frame;
  std::shared_ptr<KeyframeFrontend::PendingColor> color;  // nearest in time (null: none)
  // The ToF camera at the depth stamp from the one at the colour stamp.
  Eigen::Isometry3d T_camdepth_camrgb = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_kf_frame = Eigen::Isometry3d::Identity();  // tracking's, base frames
  Matrix6d motion_covariance = Matrix6d::Identity();             // for the tag tracker
};

int FootprintWindowPx(int source_decimation, int target_decimation) {
  const int ratio = std::max(1, source_decimation / std::max(1, target_decimation));
  return (ratio - 1) / 2;
}

std::string KeyframePolicy::Validate() const {
  if (!(min_translation_m > 0)) return "keyframes.min_translation_m must be positive";
  if (!(min_rotation_deg > 0)) return "keyframes.min_rotation_deg must be positive";
  if (!(max_interval_s > 0)) return "keyframes.max_interval_s must be positive";
  return "";
}

std::string KeyframeFrontendConfig::Validate() const {
  std::string e = keyframes.Validate();
  if (!e.empty()) return e;
  if (icp_max_width_px < 16) return "icp_max_width_px must be >= 16";
  if (icp_target_max_width_px < 16) return "icp_target_max_width_px must be >= 16";
  if (!(icp_refine_max_deviation_m > 0)) return "icp_refine_max_deviation_m must be positive";
  if (!(icp_refine_max_deviation_deg > 0 && icp_refine_max_deviation_deg <= 180)) {
    return "icp_refine_max_deviation_deg must be in (0, 180]";
  }
  if (map_max_width_px < 16) return "map_max_width_px must be >= 16";
  if (!(icp_information_scale > 0)) return "icp_information_scale must be positive";
  if (!(icp_min_inlier_fraction >= 0 && icp_min_inlier_fraction <= 1)) {
    return "icp_min_inlier_fraction must be in [0, 1]";
  }
  e = wheel_odometry.Validate();
  if (!e.empty()) return "wheel_odometry: " + e;
  e = pose_odometry.Validate();
  if (!e.empty()) return "pose_odometry: " + e;
  e = icp.Validate();
  if (!e.empty()) return "icp: " + e;
  e = tag_search.Validate();
  if (!e.empty()) return "tag_search: " + e;
  e = icp_cloud.Validate();
  if (!e.empty()) return "icp_cloud: " + e;
  e = odometry_consistency.Validate();
  if (!e.empty()) return "odometry_consistency." + e;
  return "";
}

KeyframeFrontend::KeyframeFrontend(const RunConfig& run, const LandmarkMap& landmarks,
                                   const KeyframeFrontendConfig& config,
                                   const Eigen::Isometry3d& T_world_base_initial)
    : run_(run), config_(config), landmarks_(landmarks) {
  const std::string err = config_.Validate();
  if (!err.empty()) throw std::invalid_argument("frontend config: " + err);
  T_base_cam_ = run_.T_base_cam;
  T_cam_base_ = T_base_cam_.inverse();
  const bool ticks = run_.has_wheels && config_.odometry_source != OdometrySource::kPoses;
  const bool poses =
      run_.has_odometry_increments && (config_.odometry_source == OdometrySource::kPoses || !ticks);
  if (config_.use_odometry && ticks) {
    wheels_ = std::make_unique<WheelOdometry>(run_.wheels, config_.wheel_odometry);
    odometry_ = wheels_.get();
  } else if (config_.use_odometry && poses) {
    pose_odometry_ = std::make_unique<PoseOdometry>(config_.pose_odometry);
    odometry_ = pose_odometry_.get();
  }
  if (odometry_) {
    if (config_.odometry_consistency.enabled) {
      encoder_gaps_ =
          std::make_unique<EncoderGapMonitor>(config_.odometry_consistency.max_encoder_gap_s);
    }
  }
  if (config_.icp_cloud.decimation <= 1) {
    config_.icp_cloud.decimation =
        DecimationFor(run_.tof.intrinsics.width_px, config_.icp_max_width_px);
  }
  if (config_.use_landmarks) {
    observer_ = std::make_unique<LandmarkObserver>(run_, landmarks_, config_.tags,
                                                   config_.landmark_observer);
  }
  icp_grid_intrinsics_ = DecimatedIntrinsics(run_.tof.intrinsics, config_.icp_cloud.decimation);
  icp_target_decimation_ =
      DecimationFor(run_.tof.intrinsics.width_px, config_.icp_target_max_width_px);
  icp_target_intrinsics_ = DecimatedIntrinsics(run_.tof.intrinsics, icp_target_decimation_);
  IcpConfig tracking = config_.icp, refine = config_.icp;
  if (config_.icp_window_from_footprint) {
    tracking.projective_window_px =
        FootprintWindowPx(config_.icp_cloud.decimation, icp_target_decimation_);
    refine.projective_window_px = 0;  // the fine cloud is on the target's grid
  }
  icp_ = std::make_unique<IcpRegistration>(tracking);
  icp_refine_ = std::make_unique<IcpRegistration>(refine);
  tracker_ = std::make_unique<FrontendPoseTracker>(T_world_base_initial, T_base_cam_);
}

KeyframeFrontend::~KeyframeFrontend() = default;

const LandmarkObserverStats* KeyframeFrontend::landmark_stats() const {
  return observer_ ? &observer_->stats() : nullptr;
}

void KeyframeFrontend::AddEncoder(const EncoderSample& sample) {
  if (!wheels_) return;
  wheels_->AddSample(sample);
  if (encoder_gaps_) encoder_gaps_->Add(sample.stamp);
  last_encoder_stamp_ = std::max(last_encoder_stamp_, sample.stamp);
}

void KeyframeFrontend::AddOdometryPose(const OdometryPoseSample& sample) {
  if (!pose_odometry_) return;
  pose_odometry_->AddSample(sample);
  if (encoder_gaps_) encoder_gaps_->Add(sample.stamp);
  last_encoder_stamp_ = std::max(last_encoder_stamp_, sample.stamp);
}

bool KeyframeFrontend::OdometryReady(double stamp) const {
  return !odometry_ || last_encoder_stamp_ >= stamp;
}

void KeyframeFrontend::AddColor(ColorImage image) {
  auto c = std::make_shared<PendingColor>();
  c->stamp = image.stamp;
  c->image = std::make_shared<ColorImage>(std::move(image));
  PushColor(std::move(c));
}

void KeyframeFrontend::AddColorLazy(double stamp, std::function<ColorImage()> load) {
  auto c = std::make_shared<PendingColor>();
  c->stamp = stamp;
  c->load = std::move(load);
  PushColor(std::move(c));
}

void KeyframeFrontend::PushColor(std::shared_ptr<PendingColor> c) {
  colors_.push_back(std::move(c));
  while (colors_.size() > 2 && colors_.back()->stamp - colors_.front()->stamp > kColorBufferS) {
    colors_.pop_front();
  }
}

StageTimes KeyframeFrontend::times() const {
  StageTimes all = times_;
  all.AddAll(completion_times_);
  return all;
}

// One depth frame, as its steps: cloud, odometry since the last keyframe, ICP against that
// keyframe, keyframe decision, motion model; a keyframe then gets its measurements.
FrameResult KeyframeFrontend::AddDepth(const DepthFrame& frame,
                                       std::optional<PreparedFrame> prepared) {
  ++counters_.depth_frames;
  FrameResult result;
  result.stamp = frame.stamp;
  if (!prepared) prepared = PrepareFrame(frame, &times_);
  if (prepared->icp_cloud.empty()) Reject("empty_cloud", &result);
  OdometryIncrement odo;
  if (odometry_ && last_keyframe_) {
    odo = odometry_->Integrate(last_keyframe_->stamp, frame.stamp);
    if (!odo.ok) Reject("odometry_" + odo.reason, &result);
    if (odo.ok && encoder_gaps_ && encoder_gaps_->GapWithin(last_keyframe_->stamp, frame.stamp)) {
      odo.ok = false;  // the wheels measured nothing while the encoders were off
      if (!encoder_gap_counted_) Reject("odometry_encoder_gap", &result);
      encoder_gap_counted_ = true;
    } else {
      encoder_gap_counted_ = false;
    }
  }
  const Tracking tracking = TrackFrame(*prepared, odo, frame.stamp, &result);
  const bool is_keyframe = IsKeyframe(tracking.T_kf_frame, frame.stamp);
  UpdateMotionModel(tracking.T_kf_frame, frame.stamp);
  if (!is_keyframe) {
    result.keyframe_id = last_keyframe_->id;
    result.T_kf_frame = tracking.T_kf_frame;
    T_kflast_prev_frame_ = tracking.T_kf_frame;
    return result;
  }
  MakeKeyframe(frame, std::move(prepared->icp_cloud), odo, tracking, &result);
  T_kflast_prev_frame_ = Eigen::Isometry3d::Identity();
  return result;
}

PreparedFrame KeyframeFrontend::PrepareFrame(const DepthFrame& frame, StageTimes* times) const {
  PreparedFrame p;
  {
    ScopedStage s(times, "cloud");
    p.icp_cloud = DepthToCloud(frame, run_.tof, config_.icp_cloud);
  }
  if (config_.use_icp && !p.icp_cloud.empty()) {
    ScopedStage s(times, "icp_select");
    p.icp_selected = icp_->SelectSource(p.icp_cloud);
  }
  return p;
}

std::vector<double> KeyframeFrontend::OdometryCalibration() const {
  if (calibration_.increments() == 0) return {};
  const Eigen::Vector3d& c = calibration_.offsets();
  return {c[0], c[1], c[2]};
}

Eigen::Isometry3d KeyframeFrontend::MotionGuess(const OdometryIncrement& odo, double t) const {
  if (odo.ok) return config_.icp_guess_calibrated ? calibration_.Calibrated(odo) : odo.T_a_b;
  if (velocity_dt_ > 0) {
    const double k = (t - prev_frame_stamp_) / velocity_dt_;
    return T_kflast_prev_frame_ * ExpSE3(k * LogSE3(velocity_step_));
  }
  return T_kflast_prev_frame_;
}

// ICP from the motion guess, accepted when it converged, kept enough inliers and agrees with the
// odometry; its information goes to the base frame with the extrinsic error and floors added.
KeyframeFrontend::Tracking KeyframeFrontend::TrackFrame(const PreparedFrame& frame,
                                                        const OdometryIncrement& odo, double t,
                                                        FrameResult* result) {
  const PointCloud& cloud = frame.icp_cloud;
  Tracking out;
  if (!last_keyframe_) return out;
  const Eigen::Isometry3d guess_base = MotionGuess(odo, t);
  out.T_kf_frame = guess_base;
  out.guess = guess_base;
  if (!config_.use_icp || cloud.empty() || !last_keyframe_->target ||
      last_keyframe_->target->empty()) {
    return out;
  }
  ScopedStage s(&times_, "icp");
  ++counters_.icp_runs;
  const IcpResult icp = icp_->Align(cloud, frame.icp_selected, *last_keyframe_->target,
                                    T_cam_base_ * guess_base * T_base_cam_);
  const Eigen::Isometry3d T_base = T_base_cam_ * icp.T_target_source * T_cam_base_;
  const Eigen::Isometry3d dev = guess_base.inverse() * T_base;
  const double inlier_fraction = icp.inlier_fraction();
  const OdometryConsistencyConfig& oc = config_.odometry_consistency;
  if (!odo.ok && oc.enabled && oc.max_guess_extrapolation_s > 0 &&
      t - prev_frame_stamp_ > oc.max_guess_extrapolation_s) {
    Reject("icp_no_motion_guess",
           result);  // a constant-velocity guess over a long gap means nothing
  } else if (!icp.converged) {
    Reject("icp_not_converged", result);
  } else if (inlier_fraction < config_.icp_min_inlier_fraction) {
    Reject("icp_few_inliers", result);
  } else if (odo.ok && (TranslationNorm(dev) > config_.icp_max_deviation_m ||
                        RotationAngle(dev) > config_.icp_max_deviation_deg * kDegToRad)) {
    Reject("icp_disagrees_with_odometry", result);
  } else {
    ++counters_.icp_converged;
    SetIcpMotion(icp, T_base, &out);
  }
  return out;
}

// The accepted ICP (T_base: its result in the base frame) as the tracking's motion and
// measurement, with its unobserved directions in the base frame.
void KeyframeFrontend::SetIcpMotion(const IcpResult& icp, const Eigen::Isometry3d& T_base,
                                    Tracking* out) const {
  out->T_kf_frame = T_base;
  RelativePoseMeasurement m;
  m.T_a_b = T_base;
  m.information = IcpInformationToBase(icp.information, T_base);
  out->icp = m;
  out->icp_degenerate.clear();
  const Matrix6d Ad_base_cam = AdjointSE3(T_base_cam_);
  for (const Vector6d& d : icp.degenerate_directions)
    out->icp_degenerate.push_back(Ad_base_cam * d);
}

// Slip / odometry-outlier detection (frontend/odometry_consistency.h): where ICP observes well
// and disagrees, the odometry loses its information; where ICP is blind it is kept.
// The calibration offsets' share (J Jᵀ) is taken out again for the estimators that estimate
// them; a flagged increment (slip) is no evidence about the calibration and keeps no Jacobian.
RelativePoseMeasurement KeyframeFrontend::CheckedOdometry(const OdometryIncrement& odo,
                                                          const KeyframeMeasurements& m,
                                                          FrameResult* result) {
  RelativePoseMeasurement out;
  out.T_a_b = odo.T_a_b;
  out.calibration_jacobian = odo.calibration_jacobian;
  Matrix6d covariance = odo.covariance;
  if (m.icp.has_value()) {
    const OdometryConsistencyResult r = CheckOdometryAgainstIcp(
        odo.T_a_b, odo.covariance, m.icp->T_a_b, m.icp->information, config_.odometry_consistency);
    if (!r.consistent) {
      Reject("odometry_inconsistent_with_icp", result);
      out.calibration_jacobian.setZero();
    }
    covariance = r.odometry_covariance;
  }
  out.information = RegularizedInverse(covariance);
  out.information_given_calibration = RegularizedInverse(
      covariance - out.calibration_jacobian * out.calibration_jacobian.transpose());
  return out;
}

// The first frame is always a keyframe; then on enough motion or time since the last one.
bool KeyframeFrontend::IsKeyframe(const Eigen::Isometry3d& T_kf_frame, double t) const {
  if (!last_keyframe_) return true;
  return TranslationNorm(T_kf_frame) >= config_.keyframes.min_translation_m ||
         RotationAngle(T_kf_frame) >= config_.keyframes.min_rotation_deg * kDegToRad ||
         t - last_keyframe_->stamp >= config_.keyframes.max_interval_s;
}

// Frame-to-frame motion in the last keyframe's frame, for the constant-velocity guess.
void KeyframeFrontend::UpdateMotionModel(const Eigen::Isometry3d& T_kf_frame, double t) {
  if (last_keyframe_) {
    const double dt = t - prev_frame_stamp_;
    if (dt > 0) {
      velocity_step_ = T_kflast_prev_frame_.inverse() * T_kf_frame;
      velocity_dt_ = dt;
    }
  }
  prev_frame_stamp_ = t;
}

// A new keyframe: odometry and ICP measurements, tags, the coloured map cloud, the tracker's
// update, and the keyframe's cloud prepared as the next ICP target.
void KeyframeFrontend::MakeKeyframe(const DepthFrame& frame, PointCloud cloud,
                                    const OdometryIncrement& odo, Tracking tracking,
                                    FrameResult* result) {
  const double t = frame.stamp;
  KeyframeMeasurements m;
  m.keyframe_id = next_keyframe_id_++;
  m.stamp = t;
  std::optional<PointCloud> fine_cloud = FineIcpCloud(frame);
  if (fine_cloud && tracking.icp && config_.icp_refine_keyframes) {
    RefineKeyframeIcp(*fine_cloud, &tracking);
  }
  if (tracking.icp) {
    m.icp = *tracking.icp;
  }
  if (odo.ok) {
    m.odometry = CheckedOdometry(odo, m, result);
    if (m.icp) {  // a flagged increment (slip) keeps no Jacobian and is no calibration evidence
      OdometryIncrement checked = odo;
      checked.calibration_jacobian = m.odometry->calibration_jacobian;
      calibration_.Add(checked, m.icp->T_a_b, m.icp->information, tracking.icp_degenerate);
    }
  }
  auto completion = std::make_shared<KeyframeCompletion>();
  completion->frame = frame;
  completion->color = run_.has_rgb ? NearestColor(t) : nullptr;
  if (completion->color && odometry_) {
    const OdometryIncrement r = odometry_->Integrate(t, completion->color->stamp);
    if (r.ok) completion->T_camdepth_camrgb = T_cam_base_ * r.T_a_b * T_base_cam_;
  }
  completion->T_kf_frame = tracking.T_kf_frame;
  // The tracker's motion covariance: ICP's when ICP gave the motion, else the odometry's, else
  // (constant-velocity guess) large enough to make the visibility test look everywhere.
  completion->motion_covariance =
      m.icp.has_value()
          ? RegularizedInverse(m.icp->information)
          : (m.odometry.has_value()
                 ? odo.covariance
                 : DiagonalCovariance(kConstantVelocitySigmaM, kConstantVelocitySigmaRad));
  ++counters_.keyframes;
  if (odometry_) odometry_->DropBefore(t - kEncoderHistoryS);
  {
    ScopedStage s(&times_, "icp_target");
    last_keyframe_ = LastKeyframe{m.keyframe_id, t, nullptr};
    last_keyframe_->target = std::make_shared<IcpTarget>(
        fine_cloud ? icp_->PrepareTarget(*fine_cloud, icp_target_intrinsics_)
                   : icp_->PrepareTarget(cloud, icp_grid_intrinsics_));
  }
  result->icp_cloud_cam = std::move(cloud);
  result->keyframe_id = m.keyframe_id;
  result->T_kf_frame = Eigen::Isometry3d::Identity();
  result->keyframe = std::move(m);
  result->completion = std::move(completion);
  if (!deferred_completion_) CompleteKeyframe(result);
}

// Colour, tags with the calibration error added, the coloured map cloud, the tracker's update.
void KeyframeFrontend::CompleteKeyframe(FrameResult* result) {
  if (!result->completion || !result->keyframe) return;
  const KeyframeCompletion& c = *result->completion;
  const std::shared_ptr<const ColorImage> rgb = c.color ? DecodeColor(c.color.get()) : nullptr;
  KeyframeMeasurements& m = *result->keyframe;
  m.landmarks =
      ObserveTags(c.frame, result->icp_cloud_cam, rgb.get(), c.T_camdepth_camrgb, c.T_kf_frame);
  if (map_clouds_) result->map_cloud_cam = MapCloud(c.frame, rgb.get(), c.T_camdepth_camrgb);
  result->keyframe_rgb = rgb;
  result->T_camdepth_camrgb = c.T_camdepth_camrgb;
  tracker_->AddKeyframe(c.T_kf_frame, c.motion_covariance, m.landmarks, landmarks_);
  result->completion.reset();
}

std::optional<PointCloud> KeyframeFrontend::FineIcpCloud(const DepthFrame& frame) {
  if (icp_target_decimation_ == config_.icp_cloud.decimation) return std::nullopt;
  ScopedStage s(&times_, "icp_target_cloud");
  DepthToCloudConfig target_cloud = config_.icp_cloud;
  target_cloud.decimation = icp_target_decimation_;
  return DepthToCloud(frame, run_.tof, target_cloud);
}

// The tracked keyframe's ICP again, from its fine cloud against the previous keyframe's fine
// target; kept when it converged with enough inliers and stayed within icp_refine_max_deviation_*
// of the tracked pose (else the tracked measurement stands). It starts from the motion guess, as
// the tracking did, not from the tracked pose: in the directions ICP cannot observe it then keeps
// the guess (which the calibration tracker and the estimators know to be an echo), not the
// coarse ICP's value there (on a 320x240 ToF corridor that pulled the wheel scale to nominal).
void KeyframeFrontend::RefineKeyframeIcp(const PointCloud& fine_cloud, Tracking* tracking) {
  if (!last_keyframe_ || !last_keyframe_->target || fine_cloud.empty()) return;
  ScopedStage s(&times_, "icp_refine");
  const IcpResult icp =
      icp_refine_->Align(fine_cloud, icp_refine_->SelectSource(fine_cloud), *last_keyframe_->target,
                         T_cam_base_ * tracking->guess * T_base_cam_);
  const Eigen::Isometry3d T_base = T_base_cam_ * icp.T_target_source * T_cam_base_;
  const Eigen::Isometry3d dev = tracking->T_kf_frame.inverse() * T_base;
  const double inlier_fraction = icp.inlier_fraction();
  if (!icp.converged || inlier_fraction < config_.icp_min_inlier_fraction ||
      TranslationNorm(dev) > config_.icp_refine_max_deviation_m ||
      RotationAngle(dev) > config_.icp_refine_max_deviation_deg * kDegToRad) {
    ++counters_.icp_refine_rejected;
    return;
  }
  ++counters_.icp_refined;
  SetIcpMotion(icp, T_base, tracking);
}

Matrix6d KeyframeFrontend::IcpInformationToBase(const Matrix6d& info_cam,
                                                const Eigen::Isometry3d& T_a_b) const {
  return InflateRelativeInformation(
      InformationCamToBase(config_.icp_information_scale * info_cam, T_base_cam_), T_a_b,
      config_.landmark_extrinsic_sigma_rad, config_.icp_min_sigma_m, config_.icp_min_sigma_rad);
}

// Tag observations of a keyframe, when a tag may be in view, with the calibration error added.
std::vector<LandmarkObservation> KeyframeFrontend::ObserveTags(
    const DepthFrame& frame, const PointCloud& cloud, const ColorImage* rgb,
    const Eigen::Isometry3d& T_camdepth_camrgb, const Eigen::Isometry3d& T_kf_frame) {
  // Predicted pose from the frontend's own tracker: never from the estimator, so every mode
  // receives the same measurements.
  const Eigen::Isometry3d T_world_cam_pred = tracker_->Predict(T_kf_frame) * T_base_cam_;
  bool blind = false;
  if (!observer_ || !TagDetectionWorthwhile(frame.stamp, T_world_cam_pred, &blind)) return {};
  ScopedStage s(&completion_times_, "landmarks");
  // Blind detections (and kAlways) search the whole colour image, the others the predicted
  // region (empty: none, or with skip_colour_without_tags off the whole image).
  PixelRegion region;
  const PixelRegion* search = nullptr;
  if (!blind && rgb) {
    region = TagSearchRegion(run_.rgb.intrinsics, (T_world_cam_pred * run_.T_cam_rgb).inverse(),
                             landmarks_, config_.tag_max_range_m, tracker_->position_sigma_m(),
                             tracker_->heading_sigma_rad(), config_.tag_search);
    if (!region.empty() || config_.tag_search.skip_colour_without_tags) search = &region;
  }
  std::vector<LandmarkObservation> obs =
      observer_->Observe(frame, &cloud, rgb, T_camdepth_camrgb, search);
  for (LandmarkObservation& o : obs) {
    o.information = InflateTagInformation(o.information, o.T_cam_tag.translation().norm(),
                                          config_.landmark_extrinsic_sigma_m,
                                          config_.landmark_extrinsic_sigma_rad);
  }
  return obs;
}

// The keyframe's cloud for the map: every valid pixel (normals not needed), coloured.
DepthToCloudConfig KeyframeFrontend::map_cloud_config() const {
  DepthToCloudConfig mc = config_.icp_cloud;
  mc.compute_normals = false;
  mc.keep_points_without_normal = true;
  mc.decimation = DecimationFor(run_.tof.intrinsics.width_px, config_.map_max_width_px);
  return mc;
}

PointCloud KeyframeFrontend::MapCloud(const DepthFrame& frame, const ColorImage* rgb,
                                      const Eigen::Isometry3d& T_camdepth_camrgb) {
  ScopedStage s(&completion_times_, "map_cloud");
  PointCloud cloud = DepthToCloud(frame, run_.tof, map_cloud_config());
  if (config_.colorize && rgb) {
    const ColorizeStats cs =
        ColorizeCloud(rgb->image, run_.rgb.intrinsics, run_.T_cam_rgb, T_camdepth_camrgb, &cloud);
    counters_.colored_points += cs.colored;
  }
  return cloud;
}

// The colour image nearest in time within one colour period (not decoded yet).
std::shared_ptr<KeyframeFrontend::PendingColor> KeyframeFrontend::NearestColor(double stamp) const {
  std::shared_ptr<PendingColor> best;
  double best_dt = 1e300;
  for (const std::shared_ptr<PendingColor>& c : colors_) {
    const double dt = std::abs(c->stamp - stamp);
    if (dt < best_dt) {
      best_dt = dt;
      best = c;
    }
  }
  const double max_dt = run_.has_rgb ? 1.0 / run_.rgb.rate_hz : kDefaultColorPeriodS;
  if (!best || best_dt > max_dt) return nullptr;
  return best;
}

// Decoded on first use; only keyframe completions decode, one after another.
std::shared_ptr<const ColorImage> KeyframeFrontend::DecodeColor(PendingColor* color) {
  if (!color->image) {
    ScopedStage s(&completion_times_, "load_rgb");
    color->image = std::make_shared<ColorImage>(color->load());
    color->load = nullptr;
  }
  return color->image;
}

bool KeyframeFrontend::TagDetectionWorthwhile(double stamp, const Eigen::Isometry3d& T_world_cam,
                                              bool* blind) {
  *blind = true;
  if (config_.tag_detection == TagDetectionPolicy::kAlways) return true;
  if (stamp - last_blind_tag_detection_ >= config_.tag_blind_interval_s) {
    last_blind_tag_detection_ = stamp;
    return true;
  }
  *blind = false;
  // Known tags: is the tag centre in front of the ToF or colour camera, within range, and inside
  // the image widened by a margin: a fixed one plus three sigma of the tracker's own
  // uncertainty (heading, and position seen from the tag's distance), so a tracker that has
  // drifted since its last tag fix looks wider instead of missing the tags that would correct it.
  const Eigen::Isometry3d T_cam_world = T_world_cam.inverse();
  const double sigma_xy = tracker_->position_sigma_m();
  const double sigma_yaw = tracker_->heading_sigma_rad();
  auto in_view = [&](const CameraIntrinsics& k, const Eigen::Vector3d& p) {
    if (p.z() < 0.1 || p.z() > config_.tag_max_range_m + 3 * sigma_xy) return false;
    const double half_fov = std::atan(0.5 * k.width_px / k.fx_px);
    const double angle = TagPredictionAngleRad(half_fov, sigma_xy, sigma_yaw, p.norm(), 3.0);
    const double u = k.fx_px * p.x() / p.z() + k.cx_px;
    const double v = k.fy_px * p.y() / p.z() + k.cy_px;
    const double mu = config_.tag_view_margin * k.width_px + k.fx_px * std::tan(angle);
    const double mv = config_.tag_view_margin * k.height_px + k.fy_px * std::tan(angle);
    return u > -mu && u < k.width_px + mu && v > -mv && v < k.height_px + mv;
  };
  for (const auto& [id, tag] : landmarks_.tags) {
    const Eigen::Vector3d p_cam = T_cam_world * tag.T_world_tag.translation();
    if (in_view(run_.tof.intrinsics, p_cam)) return true;
    if (run_.has_rgb && in_view(run_.rgb.intrinsics, run_.T_cam_rgb.inverse() * p_cam)) return true;
  }
  return false;
}

void KeyframeFrontend::Reject(const std::string& reason, FrameResult* result) {
  ++counters_.rejections[reason];
  result->rejections.push_back(reason);
}

}  // namespace tofslam::frontend
