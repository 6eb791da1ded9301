#include "apps/pipeline/slam_pipeline.h"

#include "frontend/cloud_colorizer.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sensors/geometry.h"

namespace tofslam::pipeline {

namespace {

// Information of a relative pose re-expressed from the camera frame to the base frame:
// T_base = T_base_cam T_cam T_cam_base, so the right perturbation maps as
// δ_base = Ad(T_base_cam) δ_cam and Λ_base = Ad^-T Λ_cam Ad^-1.
Matrix6d InformationCamToBase(const Matrix6d& info_cam, const Eigen::Isometry3d& T_base_cam) {
  const Matrix6d Ad_inv = AdjointSE3(T_base_cam.inverse());
  return Ad_inv.transpose() * info_cam * Ad_inv;
}

Matrix6d SafeInverse(const Matrix6d& cov) {
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(0.5 * (cov + cov.transpose()));
  Vector6d ev = es.eigenvalues();
  for (int i = 0; i < 6; ++i) ev[i] = 1.0 / std::max(ev[i], 1e-12);
  return es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
}

Matrix6d DiagonalCovariance(double sigma_m, double sigma_rad) {
  Vector6d d;
  d << Eigen::Vector3d::Constant(sigma_m * sigma_m), Eigen::Vector3d::Constant(sigma_rad * sigma_rad);
  return d.asDiagonal();
}

// Adds the extrinsic calibration uncertainty to a tag observation (tag-frame tangent [δp, δθ]).
Matrix6d InflateTagInformation(const Matrix6d& info, double distance_m, double sigma_m,
                               double sigma_rad) {
  Matrix6d cov = SafeInverse(info);
  const double st2 = sigma_m * sigma_m + distance_m * distance_m * sigma_rad * sigma_rad;
  cov.topLeftCorner<3, 3>() += st2 * Eigen::Matrix3d::Identity();
  cov.bottomRightCorner<3, 3>() += sigma_rad * sigma_rad * Eigen::Matrix3d::Identity();
  return SafeInverse(cov);
}

// Adds the extrinsic-calibration error and floors to a relative pose's covariance (base frame).
Matrix6d InflateRelativeInformation(const Matrix6d& info, const Eigen::Isometry3d& T_a_b,
                                    double extrinsic_sigma_rad, double min_sigma_m,
                                    double min_sigma_rad) {
  Matrix6d cov = SafeInverse(info);
  const double t = TranslationNorm(T_a_b);
  const double r = RotationAngle(T_a_b);
  cov.topLeftCorner<3, 3>() +=
      (min_sigma_m * min_sigma_m + t * t * extrinsic_sigma_rad * extrinsic_sigma_rad) *
      Eigen::Matrix3d::Identity();
  cov.bottomRightCorner<3, 3>() +=
      (min_sigma_rad * min_sigma_rad + r * r * extrinsic_sigma_rad * extrinsic_sigma_rad) *
      Eigen::Matrix3d::Identity();
  return SafeInverse(cov);
}

int DecimationFor(int width, int max_width) {
  int d = 1;
  while (width / d > max_width) d *= 2;
  return d;
}

}  // namespace

SlamPipeline::SlamPipeline(const RunConfig& run, const std::optional<LandmarkMap>& landmarks,
                           const PipelineConfig& config)
    : run_(run), config_(config) {
  const std::string err = config_.Validate();
  if (!err.empty()) throw std::invalid_argument("pipeline config: " + err);
  T_base_cam_ = run_.T_base_cam;
  T_cam_base_ = T_base_cam_.inverse();
  if (run_.has_wheels && config_.use_odometry) {
    wheels_ = std::make_unique<frontend::WheelOdometry>(run_.wheels, config_.wheel_odometry);
    if (config_.odometry_consistency.enabled) {
      encoder_gaps_ = std::make_unique<frontend::EncoderGapMonitor>(config_.odometry_consistency.max_encoder_gap_s);
    }
  }
  if (config_.icp_cloud.decimation <= 1) {
    config_.icp_cloud.decimation =
        DecimationFor(run_.tof.intrinsics.width_px, config_.icp_max_width_px);
  }
  icp_ = std::make_unique<frontend::IcpRegistration>(config_.icp);
  const LandmarkMap lm = landmarks.value_or(LandmarkMap{});
  landmarks_ = lm;
  if (config_.use_landmarks) {
    observer_ = std::make_unique<frontend::LandmarkObserver>(run_, lm, config_.tags,
                                                             config_.landmark_observer);
  }
  icp_grid_intrinsics_ =
      frontend::DecimatedIntrinsics(run_.tof.intrinsics, config_.icp_cloud.decimation);
  estimator_options_ = config_.estimator;
  // The planar-motion prior holds for wheeled robots; a run without wheel encoders (hand-held
  // RGB-D, 7-Scenes) moves in 6 DoF.
  if (!run_.has_wheels) estimator_options_.window.planar_prior = false;
  estimator_options_.T_base_cam = T_base_cam_;
  estimator_options_.landmarks = lm;
  estimator_ = backend::CreateEstimator(config_.mode, estimator_options_);
  tracker_ = std::make_unique<FrontendPoseTracker>(estimator_options_.T_world_base_initial,
                                                   T_base_cam_);
  if (config_.build_map) map_ = std::make_unique<map::ColorVoxelMap>(config_.map);
  map_clouds_ = config_.build_map;
}

void SlamPipeline::SetMapSink(MapSink sink) {
  map_sink_ = std::move(sink);
  map_.reset();
  map_clouds_ = static_cast<bool>(map_sink_);
}

SlamPipeline::~SlamPipeline() = default;

nlohmann::json SlamPipeline::landmark_report() const {
  if (!observer_) return nullptr;
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : frontend::ToJsonCounts(observer_->stats())) j[k] = v;
  return j;
}

void SlamPipeline::OnEncoder(const EncoderSample& sample) {
  if (wheels_) wheels_->AddSample(sample);
  if (encoder_gaps_) encoder_gaps_->Add(sample.stamp);
  last_encoder_stamp_ = std::max(last_encoder_stamp_, sample.stamp);
  ProcessReadyFrames(false);
}

void SlamPipeline::OnColor(ColorImage image) {
  PendingColor c;
  c.stamp = image.stamp;
  c.image = std::make_shared<ColorImage>(std::move(image));
  colors_.push_back(std::move(c));
  // Keep about two seconds of colour images (bounded memory).
  while (colors_.size() > 2 && colors_.back().stamp - colors_.front().stamp > 2.0) {
    colors_.pop_front();
  }
}

void SlamPipeline::OnColorLazy(double stamp, std::function<ColorImage()> load) {
  PendingColor c;
  c.stamp = stamp;
  c.load = std::move(load);
  colors_.push_back(std::move(c));
  while (colors_.size() > 2 && colors_.back().stamp - colors_.front().stamp > 2.0) {
    colors_.pop_front();
  }
}

void SlamPipeline::OnDepth(DepthFrame frame) {
  pending_depth_.push_back(std::move(frame));
  ProcessReadyFrames(false);
}

void SlamPipeline::ProcessReadyFrames(bool flush) {
  while (!pending_depth_.empty()) {
    const double t = pending_depth_.front().stamp;
    // Wait until the encoders have passed the frame's stamp, so odometry interpolates.
    if (!flush && wheels_ && last_encoder_stamp_ < t) return;
    DepthFrame f = std::move(pending_depth_.front());
    pending_depth_.pop_front();
    ProcessDepth(f);
  }
}

const ColorImage* SlamPipeline::NearestColor(double stamp) {
  PendingColor* best = nullptr;
  double best_dt = 1e300;
  for (PendingColor& c : colors_) {
    const double dt = std::abs(c.stamp - stamp);
    if (dt < best_dt) {
      best_dt = dt;
      best = &c;
    }
  }
  // Further than one colour period away: no partner.
  const double max_dt = run_.has_rgb ? 1.0 / run_.rgb.rate_hz : 0.1;
  if (!best || best_dt > max_dt) return nullptr;
  if (!best->image) {
    ScopedStage s(&times_, "load_rgb");
    best->image = std::make_shared<ColorImage>(best->load());
    best->load = nullptr;
  }
  return best->image.get();
}

bool SlamPipeline::TagDetectionWorthwhile(double stamp, const Eigen::Isometry3d& T_world_cam) {
  if (config_.tag_detection == "always") return true;
  if (stamp - last_blind_tag_detection_ >= config_.tag_blind_interval_s) {
    last_blind_tag_detection_ = stamp;
    return true;
  }
  // Known tags: is the tag centre in front of the ToF or colour camera, within range, and inside
  // the image widened by a margin: a fixed one plus three sigma of the tracker's own
  // uncertainty (heading, and position seen from the tag's distance), so a tracker that has
  // drifted since its last tag fix looks wider instead of missing the tags that would correct it.
  const Eigen::Isometry3d T_cam_world = T_world_cam.inverse();
  const double sigma_xy = tracker_->position_sigma_m();
  const double sigma_yaw = tracker_->heading_sigma_rad();
  auto in_view = [&](const CameraIntrinsics& k, const Eigen::Vector3d& p) {
    if (p.z() < 0.1 || p.z() > config_.tag_max_range_m + 3 * sigma_xy) return false;
    // At most one field of view on each side: beyond that the tracker is lost, and the blind
    // detection every tag_blind_interval_s takes over.
    const double half_fov = std::atan(0.5 * k.width_px / k.fx_px);
    const double angle =
        std::min(half_fov, 3.0 * (sigma_yaw + sigma_xy / std::max(0.5, p.norm())));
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

void SlamPipeline::ProcessDepth(const DepthFrame& frame) {
  ++counters_.depth_frames;
  const double t = frame.stamp;
  PointCloud cloud;
  {
    ScopedStage s(&times_, "cloud");
    std::string why;
    cloud = frontend::DepthToCloud(frame, run_.tof, config_.icp_cloud, &why);
    if (cloud.empty()) ++counters_.rejections["empty_cloud"];
  }

  // Odometry from the last keyframe to this frame.
  frontend::WheelOdometry::Result odo;
  if (wheels_ && last_keyframe_) {
    odo = wheels_->Integrate(last_keyframe_->stamp, t);
    if (!odo.ok) ++counters_.rejections["odometry_" + odo.reason];
    if (odo.ok && encoder_gaps_ && encoder_gaps_->GapWithin(last_keyframe_->stamp, t)) {
      odo.ok = false;  // the wheels measured nothing while the encoders were off
      if (!encoder_gap_counted_) ++counters_.rejections["odometry_encoder_gap"];
      encoder_gap_counted_ = true;
    } else {
      encoder_gap_counted_ = false;
    }
  }

  KeyframeMeasurements m;
  Eigen::Isometry3d T_kf_frame = Eigen::Isometry3d::Identity();  // base frames
  frontend::IcpResult icp_result;
  if (last_keyframe_) {
    // Initial guess: odometry, else a constant-velocity model from the previous frames.
    Eigen::Isometry3d guess_base = T_kflast_prev_frame_;
    if (odo.ok) {
      guess_base = odo.T_a_b;
    } else if (velocity_dt_ > 0) {
      const double k = (t - prev_frame_stamp_) / velocity_dt_;
      guess_base = T_kflast_prev_frame_ * ExpSE3(k * LogSE3(velocity_step_));
    }
    T_kf_frame = guess_base;
    if (config_.use_icp && !cloud.empty() && last_keyframe_->target &&
        !last_keyframe_->target->empty()) {
      ScopedStage s(&times_, "icp");
      ++counters_.icp_runs;
      const Eigen::Isometry3d guess_cam = T_cam_base_ * guess_base * T_base_cam_;
      icp_result = icp_->Align(cloud, *last_keyframe_->target, guess_cam);
      const Eigen::Isometry3d T_base = T_base_cam_ * icp_result.T_target_source * T_cam_base_;
      const Eigen::Isometry3d dev = guess_base.inverse() * T_base;
      const double inlier_fraction =
          icp_result.num_selected > 0
              ? static_cast<double>(icp_result.num_inliers) / icp_result.num_selected
              : 0.0;
      const frontend::OdometryConsistencyConfig& oc = config_.odometry_consistency;
      if (!odo.ok && oc.enabled && oc.max_guess_extrapolation_s > 0 &&
          t - prev_frame_stamp_ > oc.max_guess_extrapolation_s) {
        ++counters_.rejections["icp_no_motion_guess"];
      } else if (!icp_result.converged) {
        ++counters_.rejections["icp_not_converged"];
      } else if (inlier_fraction < config_.icp_min_inlier_fraction) {
        ++counters_.rejections["icp_few_inliers"];
      } else if (odo.ok && (TranslationNorm(dev) > config_.icp_max_deviation_m ||
                            RotationAngle(dev) > config_.icp_max_deviation_deg * M_PI / 180.0)) {
        ++counters_.rejections["icp_disagrees_with_odometry"];
      } else {
        ++counters_.icp_converged;
        T_kf_frame = T_base;
        m.has_icp = true;
        m.icp.T_a_b = T_base;
        m.icp.information = InflateRelativeInformation(
            InformationCamToBase(config_.icp_information_scale * icp_result.information,
                                 T_base_cam_),
            T_base, config_.landmark_extrinsic_sigma_rad, config_.icp_min_sigma_m,
            config_.icp_min_sigma_rad);
      }
    }
  }

  // Keyframe decision (the first frame is always one).
  bool is_keyframe = !last_keyframe_.has_value();
  if (!is_keyframe) {
    is_keyframe = TranslationNorm(T_kf_frame) >= config_.keyframes.min_translation_m ||
                  RotationAngle(T_kf_frame) >= config_.keyframes.min_rotation_deg * M_PI / 180.0 ||
                  t - last_keyframe_->stamp >= config_.keyframes.max_interval_s;
  }
  // Motion model bookkeeping (frame to frame, in the last keyframe's frame).
  if (last_keyframe_) {
    const double dt = t - prev_frame_stamp_;
    if (dt > 0) {
      velocity_step_ = T_kflast_prev_frame_.inverse() * T_kf_frame;
      velocity_dt_ = dt;
    }
  }
  prev_frame_stamp_ = t;

  if (!is_keyframe) {
    frames_.push_back({t, last_keyframe_->id, T_kf_frame});
    T_kflast_prev_frame_ = T_kf_frame;
    if (on_pose) {
      on_pose(t, estimator_->LatestPose() * T_kf_frame * GtFrameOffset());
    }
    return;
  }

  // A new keyframe: its measurements.
  Keyframe kf;
  kf.id = next_keyframe_id_++;
  kf.stamp = t;
  kf.icp_cloud = std::move(cloud);
  m.keyframe_id = kf.id;
  m.stamp = t;
  if (odo.ok) {
    m.has_odometry = true;
    m.odometry.T_a_b = odo.T_a_b;
    m.odometry.information = CheckedOdometryInformation(odo, m);
  }

  const ColorImage* rgb = run_.has_rgb ? NearestColor(t) : nullptr;
  Eigen::Isometry3d T_camdepth_camrgb = Eigen::Isometry3d::Identity();
  if (rgb && wheels_) {
    const frontend::WheelOdometry::Result r = wheels_->Integrate(t, rgb->stamp);
    if (r.ok) T_camdepth_camrgb = T_cam_base_ * r.T_a_b * T_base_cam_;
  }
  // Predicted pose of this keyframe (for the tag-visibility test), from the frontend's own
  // tracker: never from the estimator, so every mode receives the same measurements.
  const Eigen::Isometry3d T_world_cam_pred = tracker_->Predict(T_kf_frame) * T_base_cam_;
  if (observer_ && TagDetectionWorthwhile(t, T_world_cam_pred)) {
    ScopedStage s(&times_, "landmarks");
    m.landmarks = observer_->Observe(frame, &kf.icp_cloud, rgb, T_camdepth_camrgb);
    for (LandmarkObservation& o : m.landmarks) {
      o.information = InflateTagInformation(o.information, o.T_cam_tag.translation().norm(),
                                            config_.landmark_extrinsic_sigma_m,
                                            config_.landmark_extrinsic_sigma_rad);
    }
  }
  if (map_clouds_) {
    ScopedStage s(&times_, "map_cloud");
    frontend::DepthToCloudConfig mc = config_.icp_cloud;
    mc.compute_normals = false;
    mc.keep_points_without_normal = true;
    mc.decimation = DecimationFor(run_.tof.intrinsics.width_px, config_.map_max_width_px);
    kf.map_cloud = frontend::DepthToCloud(frame, run_.tof, mc);
    if (config_.colorize && rgb) {
      const frontend::ColorizeStats cs = frontend::ColorizeCloud(
          rgb->image, run_.rgb.intrinsics, run_.T_cam_rgb, T_camdepth_camrgb, &kf.map_cloud);
      counters_.colored_points += cs.colored;
    }
  }
  // The tracker's motion covariance: ICP's when ICP gave the motion, else the odometry's, else
  // (constant-velocity guess) large enough to make the visibility test look everywhere.
  const Matrix6d motion_covariance =
      m.has_icp ? SafeInverse(m.icp.information)
                : (m.has_odometry ? odo.covariance
                                  : DiagonalCovariance(1.0, 0.5));
  tracker_->AddKeyframe(T_kf_frame, motion_covariance, m.landmarks, landmarks_);
  {
    ScopedStage s(&times_, "estimator");
    estimator_->AddKeyframe(m);
  }
  ++counters_.keyframes;
  measurements_.push_back(m);
  keyframe_stamps_[kf.id] = t;
  frames_.push_back({t, kf.id, Eigen::Isometry3d::Identity()});
  if (wheels_) wheels_->DropBefore(t - 1.0);
  {
    ScopedStage s(&times_, "icp_target");
    last_keyframe_ = Keyframe{kf.id, kf.stamp, PointCloud{}, nullptr, PointCloud{}};
    last_keyframe_->target = std::make_shared<frontend::IcpTarget>(
        icp_->PrepareTarget(kf.icp_cloud, icp_grid_intrinsics_));
  }
  unfinalized_[kf.id] = std::move(kf);
  T_kflast_prev_frame_ = Eigen::Isometry3d::Identity();
  if (on_pose) on_pose(t, estimator_->LatestPose() * GtFrameOffset());
  InsertFinalized();
}

Matrix6d SlamPipeline::CheckedOdometryInformation(const frontend::WheelOdometry::Result& odo,
                                                  const KeyframeMeasurements& m) {
  if (!m.has_icp) return SafeInverse(odo.covariance);
  const frontend::OdometryConsistencyResult r = frontend::CheckOdometryAgainstIcp(
      odo.T_a_b, odo.covariance, m.icp.T_a_b, m.icp.information, config_.odometry_consistency);
  if (!r.consistent) ++counters_.rejections["odometry_inconsistent_with_icp"];
  return SafeInverse(r.odometry_covariance);
}

void SlamPipeline::InsertFinalized() {
  std::vector<backend::FinalizedKeyframe> done;
  {
    ScopedStage s(&times_, "estimator");
    done = estimator_->TakeFinalized();
  }
  for (const backend::FinalizedKeyframe& f : done) {
    final_poses_[f.keyframe_id] = f.T_world_base;
    auto it = unfinalized_.find(f.keyframe_id);
    if (it == unfinalized_.end()) continue;
    if (map_sink_ && !it->second.map_cloud.empty()) {
      map_sink_(f.keyframe_id, std::move(it->second.map_cloud), f.T_world_base * T_base_cam_);
      ++counters_.map_insertions;
    } else if (map_ && !config_.final_batch && !it->second.map_cloud.empty()) {
      ScopedStage s(&times_, "map_insert");
      map_->Insert(it->second.map_cloud, f.T_world_base * T_base_cam_);
      ++counters_.map_insertions;
    }
    if (config_.final_batch) {
      batch_clouds_[f.keyframe_id] = std::move(it->second.map_cloud);
    }
    unfinalized_.erase(it);
  }
}

void SlamPipeline::Finish() {
  ProcessReadyFrames(true);
  {
    ScopedStage s(&times_, "estimator");
    estimator_->Finish();
  }
  InsertFinalized();
  for (const auto& [id, T] : estimator_->Poses()) {
    if (!final_poses_.count(id)) final_poses_[id] = T;
  }
}

void SlamPipeline::ReplaceKeyframePoses(const std::map<int64_t, Eigen::Isometry3d>& poses) {
  for (const auto& [id, T] : poses) final_poses_[id] = T;
  if (map_ && config_.final_batch) {
    for (auto& [id, cloud] : batch_clouds_) {
      auto it = final_poses_.find(id);
      if (it == final_poses_.end() || cloud.empty()) continue;
      ScopedStage s(&times_, "map_insert");
      map_->Insert(cloud, it->second * T_base_cam_);
      ++counters_.map_insertions;
    }
    batch_clouds_.clear();
  }
}

Eigen::Isometry3d SlamPipeline::GtFrameOffset() const {
  return run_.groundtruth_frame == GroundTruthFrame::kCamera ? T_base_cam_
                                                             : Eigen::Isometry3d::Identity();
}

std::vector<StampedPose> SlamPipeline::FrameTrajectory() const {
  std::vector<StampedPose> out;
  out.reserve(frames_.size());
  const Eigen::Isometry3d offset = GtFrameOffset();
  for (const FrameRecord& f : frames_) {
    auto it = final_poses_.find(f.keyframe_id);
    if (it == final_poses_.end()) continue;
    out.push_back({f.stamp, it->second * f.T_kf_frame * offset});
  }
  return out;
}

std::vector<StampedPose> SlamPipeline::KeyframeTrajectory() const {
  std::vector<StampedPose> out;
  const Eigen::Isometry3d offset = GtFrameOffset();
  for (const auto& [id, T] : final_poses_) {
    auto st = keyframe_stamps_.find(id);
    if (st != keyframe_stamps_.end()) out.push_back({st->second, T * offset});
  }
  std::sort(out.begin(), out.end(),
            [](const StampedPose& a, const StampedPose& b) { return a.stamp < b.stamp; });
  return out;
}

}  // namespace tofslam::pipeline
