// The keyframe frontend (DESIGN.md data flow, step 2): turns encoder samples, depth frames and
// colour images into one KeyframeMeasurements per keyframe. Per depth frame it builds the ToF
// cloud, integrates the wheel odometry since the last keyframe, registers the cloud against that
// keyframe by ICP (guess: odometry, else a constant-velocity model) and decides whether the frame
// is a new keyframe (paper section 3); a keyframe also gets its AprilTag observations and, for the
// map, its coloured cloud. It never reads the estimator, so every mode is handed the same
// measurements.
#pragma once

#include <cmath>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "frontend/depth_to_cloud.h"
#include "frontend/frontend_pose_tracker.h"
#include "frontend/icp_registration.h"
#include "frontend/landmark_observer.h"
#include "frontend/odometry_calibration_tracker.h"
#include "frontend/odometry_consistency.h"
#include "frontend/pose_odometry.h"
#include "frontend/tag_search_region.h"
#include "frontend/wheel_odometry.h"
#include "sensors/calibration.h"
#include "sensors/landmark_map.h"
#include "sensors/measurements.h"
#include "sensors/point_cloud.h"
#include "sensors/stage_timer.h"

namespace tofslam::frontend {

// When a depth frame becomes a keyframe (measured against the last keyframe). 0.15 m: with tags
// off, 19 of 20 corridor seeds within 0.08 m against 10 of 20 at 0.2 m (docs/experiments.md).
struct KeyframePolicy {
  double min_translation_m = 0.15;
  double min_rotation_deg = 10.0;
  double max_interval_s = 1.0;
  std::string Validate() const;
};

// Which keyframes run the tag detector: kPredicted only those where a known tag is predicted in
// view of a camera, plus a blind detection every tag_blind_interval_s for tags not in the map;
// kAlways every keyframe.
enum class TagDetectionPolicy { kPredicted, kAlways };

// Which odometry a run's keyframes get when it has both wheel ticks (odometry.txt) and reported
// poses (odometry_increments.txt): kAuto prefers the raw ticks.
enum class OdometrySource { kAuto, kTicks, kPoses };

// Tag detection in the pipeline: quad detection on a 2x decimated image (edges are refined at
// full resolution), about 4x faster than full resolution on 640x480 at equal corner accuracy; no
// segmentation where the contrast is under 15 grey levels (a printed tag has far more; figures in
// docs/experiments.md).
inline TagDetectorConfig DefaultTagConfig() {
  TagDetectorConfig c;
  c.decimate = 2.0;
  c.min_white_black_diff = 15;
  return c;
}

// The projective search radius that covers the target pixels whose centres lie inside one source
// pixel (source_decimation / target_decimation target pixels across; icp_window_from_footprint).
int FootprintWindowPx(int source_decimation, int target_decimation);

// Frame-to-keyframe ICP starts from the odometry guess, millimetres off: a pair beyond three
// kernel widths (about four robust sigmas) is a gross outlier there, not the edge of a far basin.
inline IcpConfig TrackingIcpConfig() {
  IcpConfig c;
  c.kernel_cutoff_widths = 3.0;
  return c;
}

struct KeyframeFrontendConfig {
  KeyframePolicy keyframes;
  bool use_odometry = true;   // wheel encoders, when the run has them
  bool use_icp = true;        // ICP between keyframes
  bool use_landmarks = true;  // AprilTag observations
  OdometrySource odometry_source = OdometrySource::kAuto;
  // Wheel odometry covariance: besides run.yaml's noise (noise_fraction, a random walk of each
  // wheel's distance; steering_noise_rad, per reading), the residual calibration uncertainty of a
  // robot measured by hand: a steering zero known to 0.3 deg, wheel radii to 2 % (common) and
  // 0.5 % (right vs left).
  WheelOdometryConfig wheel_odometry = [] {
    WheelOdometryConfig w;
    w.steering_offset_sigma_rad = 0.3 * M_PI / 180.0;
    w.scale_sigma = 0.02;
    w.differential_scale_sigma = 0.005;
    return w;
  }();
  // Odometry from reported poses (nav_msgs/Odometry): its noise model for readings without
  // covariance. The defaults are a little weaker than the wheel model's total for the same path.
  PoseOdometryConfig pose_odometry;
  // ICP input: decimate large depth images to at most this width (64x48 PMD frames stay as is).
  int icp_max_width_px = 160;
  // The keyframe's ICP target at up to this width (its own cloud, once per keyframe): each
  // decimated frame is then associated with the keyframe's finer grid (figures in
  // docs/experiments.md, "ICP target at full resolution"). 64x48 frames stay as they are.
  int icp_target_max_width_px = 640;
  // A keyframe's ICP measurement is refined at that width too: its own finer cloud against the
  // previous keyframe's target, from the same motion guess. The frames stay coarse (they only
  // find the keyframes); the keyframe chain, which the estimators integrate, gets the fine
  // grid's accuracy for one more point selection and ICP per keyframe.
  bool icp_refine_keyframes = true;
  // The refined pose must stay this close to the tracked one (which passed the tracking gates):
  // the two differ by the coarse grid's error (docs/experiments.md); farther, the fine ICP found
  // another minimum and the tracked pose stands.
  double icp_refine_max_deviation_m = 0.10;
  double icp_refine_max_deviation_deg = 3.0;
  DepthToCloudConfig icp_cloud;
  IcpConfig icp = TrackingIcpConfig();
  // The projective search covers the target pixels inside the source pixel's footprint: none
  // but the projected pixel when both grids have one resolution (64x48 ToF frames, the keyframe
  // refinement), +-1 when the target is 4x finer (640x480 keyframes for 160x120 frames). A wider
  // search picks the closest of several noisy candidates, and at the image border pairs points
  // outside the keyframe's view with its edge pixels: a yaw bias of the same sign on every step
  // (docs/experiments.md, "Projective search window"). false: icp.projective_window_px as set.
  bool icp_window_from_footprint = true;
  // ICP results whose inlier fraction is below this are dropped (counted as rejections).
  double icp_min_inlier_fraction = 0.3;
  // ICP information is the Hessian over the residual variance, which assumes independent
  // residuals; neighbouring ToF pixels are correlated and part of the error is systematic (depth
  // bias, calibration), repeated at every keyframe rather than averaging out, so it is scaled
  // down by this factor (docs/experiments.md has the figures that chose it).
  double icp_information_scale = 0.1;
  // The ICP motion reaches the base through T_base_cam: an extrinsic rotation error of
  // landmark_extrinsic_sigma_rad tilts a translation t by |t| * sigma (a 0.3 deg error makes a
  // 20 cm step 1 mm off sideways, far more than ICP's own millimetre-level precision), so that
  // term is added to the ICP covariance in the base frame, on top of these floors.
  double icp_min_sigma_m = 0.001;
  double icp_min_sigma_rad = 0.0005;
  // Largest disagreement accepted between ICP and the odometry guess (beyond: ICP rejected).
  double icp_max_deviation_m = 0.25;
  double icp_max_deviation_deg = 10.0;
  // ICP starts from the wheel motion with the calibration offsets the frontend estimates from
  // ICP's observed directions (frontend/odometry_calibration_tracker.h), not the nominal one:
  // along its blind directions ICP keeps the guess, and its information there would hold the
  // estimators' wheel scale at nominal.
  bool icp_guess_calibrated = true;
  // Wheel-slip / odometry-outlier detection against ICP (frontend/odometry_consistency.h): the
  // odometry of a keyframe that disagrees with ICP where ICP observes well loses its information
  // there ("odometry_inconsistent_with_icp"); an encoder dropout voids it ("odometry_encoder_gap"),
  // and ICP from a constant-velocity guess over a long frame gap is not used
  // ("icp_no_motion_guess").
  OdometryConsistencyConfig odometry_consistency;
  TagDetectorConfig tags = DefaultTagConfig();
  TagDetectionPolicy tag_detection = TagDetectionPolicy::kPredicted;
  double tag_blind_interval_s = 2.0;
  double tag_view_margin = 0.3;  // fraction of the image size added around it
  double tag_max_range_m = 6.0;
  // Predicted detections search the colour image only where the known tags should appear
  // (frontend/tag_search_region.h); the blind ones search all of it.
  TagSearchRegionConfig tag_search;
  LandmarkObserverConfig landmark_observer;
  // Uncertainty of the robot-camera calibration T_base_cam, added to every tag observation's
  // covariance: a landmark factor measures the tag through T_base_cam, so a 0.3 deg calibration
  // error is a 0.3 deg observation error however sharp the tag looks (section 2 calibration
  // targets 0.3 deg). Rotation adds d * sigma_rad of lever arm at tag distance d.
  double landmark_extrinsic_sigma_rad = 0.006;
  double landmark_extrinsic_sigma_m = 0.005;
  // Map input (coloured): decimate large depth images to at most this width.
  bool colorize = true;
  int map_max_width_px = 160;

  std::string Validate() const;
};

// Counters of what the frontend did, with reasons, for report.json.
struct FrontendCounters {
  int64_t depth_frames = 0;
  int64_t keyframes = 0;
  int64_t icp_runs = 0;
  int64_t icp_converged = 0;
  int64_t icp_refined = 0;          // keyframe measurements refined at the target's width ...
  int64_t icp_refine_rejected = 0;  // ... and those whose refinement failed its gates
  std::map<std::string, int64_t> rejections;  // reason -> count
  int64_t colored_points = 0;
};

// What one depth frame gave.
// The work on a depth frame that depends on the frame alone: its ICP cloud and the points ICP
// registers. slam_offline --threads 2 does it ahead on workers (KeyframeFrontend::PrepareFrame is
// const and thread-safe); AddDepth does it itself when given none.
struct PreparedFrame {
  PointCloud icp_cloud;
  std::vector<int> icp_selected;  // IcpRegistration::SelectSource(icp_cloud)
};

// A keyframe's work that needs its colour image or the tag tracker: colour decoding, tags, the
// coloured map cloud, the tracker's update (KeyframeFrontend::CompleteKeyframe).
struct KeyframeCompletion;

struct FrameResult {
  double stamp = 0.0;
  int64_t keyframe_id = 0;  // the keyframe the frame is expressed in (its own id for a keyframe)
  Eigen::Isometry3d T_kf_frame = Eigen::Isometry3d::Identity();  // base frames
  std::optional<KeyframeMeasurements> keyframe;  // set when the frame became a keyframe
  PointCloud map_cloud_cam;  // a keyframe's coloured cloud for the map (when map clouds are on)
  PointCloud icp_cloud_cam;  // a keyframe's ICP cloud (organized, camera frame), for loop closing
  // A keyframe's colour image (null: none near its stamp), and the ToF camera at the depth stamp
  // from the one at the image stamp.
  std::shared_ptr<const ColorImage> keyframe_rgb;
  Eigen::Isometry3d T_camdepth_camrgb = Eigen::Isometry3d::Identity();
  std::vector<std::string> rejections;  // what this frame had rejected, by reason
  // Set while a keyframe's completion is pending (deferred completion only): its landmarks,
  // map cloud and colour image are filled in by CompleteKeyframe.
  std::shared_ptr<KeyframeCompletion> completion;
};

class KeyframeFrontend {
 public:
  // T_world_base_initial seeds the frontend's own pose tracker (tag-visibility test only).
  // Throws std::invalid_argument when the configuration is invalid.
  KeyframeFrontend(const RunConfig& run, const LandmarkMap& landmarks,
                   const KeyframeFrontendConfig& config,
                   const Eigen::Isometry3d& T_world_base_initial);
  ~KeyframeFrontend();

  void AddEncoder(const EncoderSample& sample);
  void AddOdometryPose(const OdometryPoseSample& sample);
  void AddColor(ColorImage image);
  // A colour image that is decoded only if a keyframe uses it (offline runs: most are not).
  void AddColorLazy(double stamp, std::function<ColorImage()> load);
  // Whether the encoders have passed `stamp` (or the run has none), so that odometry to a depth
  // frame at `stamp` interpolates instead of extrapolating.
  bool OdometryReady(double stamp) const;
  // The frame's cloud and ICP points (stages "cloud" and "icp_select" timed into *times).
  PreparedFrame PrepareFrame(const DepthFrame& frame, StageTimes* times) const;
  // prepared: PrepareFrame's result when it was computed ahead, else computed here.
  FrameResult AddDepth(const DepthFrame& frame, std::optional<PreparedFrame> prepared = {});

  // Coloured map clouds for keyframes (off: FrameResult::map_cloud_cam stays empty).
  void set_map_clouds(bool on) { map_clouds_ = on; }
  // Deferred: AddDepth leaves a keyframe's completion (colour decoding, tags, map cloud, the tag
  // tracker's update) to CompleteKeyframe, which may run on another thread, one keyframe after
  // another in order, while AddDepth goes on: tracking never reads what completion writes.
  // Off (default): AddDepth completes the keyframe itself.
  void set_deferred_completion(bool on) { deferred_completion_ = on; }
  // The pending completion of a keyframe's result (nothing when there is none).
  void CompleteKeyframe(FrameResult* result);
  const FrontendCounters& counters() const { return counters_; }
  // The wheel offsets ICP's guess applies (in prior sigmas); empty before any evidence.
  std::vector<double> OdometryCalibration() const;
  // Tracking's stages and the keyframe completions' (after the last CompleteKeyframe).
  StageTimes times() const;
  const LandmarkObserverStats* landmark_stats() const;  // null without landmarks
  int icp_decimation() const { return config_.icp_cloud.decimation; }
  // ICP information (camera tangent) of a relative pose T_a_b of the base -> the base-frame
  // information of the keyframe ICP factor (scaling and inflation as for TrackFrame's ICP).
  Matrix6d IcpInformationToBase(const Matrix6d& info_cam, const Eigen::Isometry3d& T_a_b) const;
  // The ICP cloud configuration actually used (decimation resolved).
  const DepthToCloudConfig& icp_cloud_config() const { return config_.icp_cloud; }
  // How the keyframes' map clouds are made (no normals, at most map_max_width_px wide).
  DepthToCloudConfig map_cloud_config() const;

 private:
  struct LastKeyframe {
    int64_t id = 0;
    double stamp = 0.0;
    std::shared_ptr<IcpTarget> target;  // prepared once, target of the next ICPs
  };
  friend struct KeyframeCompletion;
  // A colour image, decoded on first use (by the keyframe completion that needs it).
  struct PendingColor {
    double stamp = 0.0;
    std::function<ColorImage()> load;  // empty once loaded
    std::shared_ptr<const ColorImage> image;
  };
  // ICP of a frame against the last keyframe, gated; the motion either way.
  struct Tracking {
    Eigen::Isometry3d T_kf_frame = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();  // ICP's initial guess (base)
    std::optional<RelativePoseMeasurement> icp;
    std::vector<Vector6d> icp_degenerate;  // ICP's unobserved directions, in the base frame
  };

  Tracking TrackFrame(const PreparedFrame& frame, const OdometryIncrement& odo, double t,
                      FrameResult* result);
  Eigen::Isometry3d MotionGuess(const OdometryIncrement& odo, double t) const;
  bool IsKeyframe(const Eigen::Isometry3d& T_kf_frame, double t) const;
  // Slip detection: the keyframe's odometry measurement after comparing it with ICP's.
  RelativePoseMeasurement CheckedOdometry(const OdometryIncrement& odo,
                                          const KeyframeMeasurements& m, FrameResult* result);
  void UpdateMotionModel(const Eigen::Isometry3d& T_kf_frame, double t);
  void MakeKeyframe(const DepthFrame& frame, PointCloud cloud, const OdometryIncrement& odo,
                    Tracking tracking, FrameResult* result);
  // The keyframe's ICP cloud at icp_target_max_width_px; none when that is the frames' width.
  std::optional<PointCloud> FineIcpCloud(const DepthFrame& frame);
  void RefineKeyframeIcp(const PointCloud& fine_cloud, Tracking* tracking);
  void SetIcpMotion(const IcpResult& icp, const Eigen::Isometry3d& T_base, Tracking* out) const;
  std::vector<LandmarkObservation> ObserveTags(const DepthFrame& frame, const PointCloud& cloud,
                                               const ColorImage* rgb,
                                               const Eigen::Isometry3d& T_camdepth_camrgb,
                                               const Eigen::Isometry3d& T_kf_frame);
  PointCloud MapCloud(const DepthFrame& frame, const ColorImage* rgb,
                      const Eigen::Isometry3d& T_camdepth_camrgb);
  std::shared_ptr<PendingColor> NearestColor(double stamp) const;
  std::shared_ptr<const ColorImage> DecodeColor(PendingColor* color);
  void PushColor(std::shared_ptr<PendingColor> c);
  // *blind: this is the periodic whole-image detection (not one for predicted tags).
  bool TagDetectionWorthwhile(double stamp, const Eigen::Isometry3d& T_world_cam, bool* blind);
  void Reject(const std::string& reason, FrameResult* result);

  RunConfig run_;
  KeyframeFrontendConfig config_;
  LandmarkMap landmarks_;
  Eigen::Isometry3d T_base_cam_, T_cam_base_;
  std::unique_ptr<WheelOdometry> wheels_;            // ticks, when the run has wheels
  std::unique_ptr<PoseOdometry> pose_odometry_;      // reported poses, when the run has them
  OdometryModel* odometry_ = nullptr;                // the one the keyframes use (or none)
  std::unique_ptr<EncoderGapMonitor> encoder_gaps_;  // odometry across a dropout is void
  bool encoder_gap_counted_ = false;                 // one count per dropout, not per frame
  std::unique_ptr<IcpRegistration> icp_;             // frames against the keyframe
  std::unique_ptr<IcpRegistration> icp_refine_;      // a keyframe's fine cloud against the last one
  std::unique_ptr<LandmarkObserver> observer_;
  std::unique_ptr<FrontendPoseTracker> tracker_;  // for the tag-visibility test only
  OdometryCalibrationTracker calibration_;        // the wheel offsets ICP's guess applies
  CameraIntrinsics icp_grid_intrinsics_;
  int icp_target_decimation_ = 1;  // from icp_target_max_width_px
  CameraIntrinsics icp_target_intrinsics_;
  bool map_clouds_ = false;

  bool deferred_completion_ = false;

  std::deque<std::shared_ptr<PendingColor>> colors_;
  double last_blind_tag_detection_ = -1e300;
  double last_encoder_stamp_ = -1e300;
  std::optional<LastKeyframe> last_keyframe_;
  int64_t next_keyframe_id_ = 0;
  // Constant-velocity model: the previous frame in the last keyframe's frame, and the last
  // frame-to-frame motion over velocity_dt_ seconds.
  Eigen::Isometry3d T_kflast_prev_frame_ = Eigen::Isometry3d::Identity();
  double prev_frame_stamp_ = 0.0;
  Eigen::Isometry3d velocity_step_ = Eigen::Isometry3d::Identity();
  double velocity_dt_ = 0.0;

  StageTimes times_;             // tracking's stages
  StageTimes completion_times_;  // the keyframe completions' (load_rgb, landmarks, map_cloud)
  FrontendCounters counters_;
};

}  // namespace tofslam::frontend
