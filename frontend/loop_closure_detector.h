// Geometric loop-closure detection: a compact record of every keyframe (its ICP cloud as a 16-bit
// depth grid, rebuilt on demand, and a few sample points for view-overlap tests), candidates among
// old keyframes predicted from the current pose estimate and gated by a drift bound per metre
// travelled and by view overlap, and verification by ICP from the predicted relative pose with a
// wider basin (coarse-to-fine, several initial yaws), accepted only when overlap, inlier ratio,
// residual, Hessian conditioning and consistency with the prediction all pass.
// Poses here are of the camera unless named _base; T_a_b maps b into a.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "frontend/depth_to_cloud.h"
#include "frontend/icp_registration.h"
#include "sensors/calibration.h"
#include "sensors/point_cloud.h"

namespace tofslam::frontend {

struct LoopClosureConfig {
  bool enabled = true;
  // Candidates: keyframes at least this many keyframes older than the current one (outside the
  // active window) and at least this far behind along the path travelled.
  int min_keyframe_separation = 20;
  double min_travel_m = 3.0;
  // Conservative bound of the relative pose error between two keyframes, growing with the path
  // travelled between them: floor + rate * distance (translation in metres, heading in radians).
  double drift_floor_m = 0.1;
  double drift_m_per_m = 0.03;
  double drift_floor_rad = 0.02;
  double drift_rad_per_m = 0.004;
  // The geometric search looks at most this far: a larger drift bound (a long loop, the bound
  // being conservative) is searched at this radius and the verification decides. A break in the
  // measurements (the robot carried) is what puts the older keyframes out of reach.
  double max_search_radius_m = 2.5;
  // Search gate: fraction of the candidate's sample points that fall into the current view at
  // the predicted pose (in the image, within range, and within the drift bound of the current
  // depth there).
  double min_search_overlap = 0.3;
  int max_candidates = 2;   // verified per keyframe, best overlap first
  int sample_points = 128;  // kept per keyframe for the overlap tests
  // Verification: ICP stages with these correspondence distances (metres, coarse to fine), from
  // the predicted pose and from yaw offsets of ±k·yaw_step_deg (k = 1..yaw_steps) about the base z.
  std::vector<double> stage_max_correspondence_m = {0.6, 0.3, 0.12};
  int stage_max_iterations = 12;
  double yaw_step_deg = 5.0;
  int yaw_steps = 1;
  double min_overlap = 0.5;  // view overlap at the verified pose, both ways (min of the two)
  double overlap_tolerance_m = 0.05;  // depth agreement for a point to count as overlapping there
  double min_inlier_fraction = 0.6;   // ICP inliers / selected source points
  double max_rmse_m = 0.03;           // ICP inlier RMSE
  // Hessian conditioning: at least min_constrained_directions eigenvalues of ICP's normalized
  // Hessian (per point, rotation scaled by the range) must reach min_hessian_eigenvalue. A flat
  // wall constrains 3 (its distance and the two tilts, which include the robot's heading); the
  // others stay weak in the factor's information, as they are in the keyframe ICP factors. On the
  // corridor the closures at the start of the loop see such a wall (eigenvalues ~3e-6 in 3
  // directions), and the heading they fix is most of the drift.
  double min_hessian_eigenvalue = 0.004;
  int min_constrained_directions = 3;
  // Prediction consistency: the verified relative pose within this many drift bounds of the
  // prediction.
  double max_prediction_bounds = 1.0;
  std::string Validate() const;  // "" when valid, else "field: problem"
};

struct LoopCandidate {
  int64_t keyframe_id = 0;
  Eigen::Isometry3d T_cand_cur_base_pred = Eigen::Isometry3d::Identity();
  double travelled_m = 0.0;               // path length between the two keyframes
  double bound_m = 0.0, bound_rad = 0.0;  // drift bound of the prediction
  double overlap = 0.0;                   // at the predicted pose
};

struct LoopVerification {
  bool accepted = false;
  std::string reason;  // "accepted" or the first failed check
  int64_t keyframe_id = 0;
  IcpResult icp;  // T_target_source = T_candcam_curcam, information in the current camera tangent
  Eigen::Isometry3d T_cand_cur_base = Eigen::Isometry3d::Identity();
  double overlap = 0.0, inlier_fraction = 0.0, rmse_m = 0.0, min_eigenvalue = 0.0;
  int constrained_directions = 0;                 // Hessian eigenvalues >= min_hessian_eigenvalue
  double deviation_m = 0.0, deviation_rad = 0.0;  // from the prediction
  int starts = 0;
};

class LoopClosureDetector {
 public:
  // `tof` and `cloud_config` describe how the ICP clouds were made (the same decimation), so that
  // stored keyframes are rebuilt the same way; `icp` is the pipeline's ICP configuration.
  LoopClosureDetector(const LoopClosureConfig& config, const TofParameters& tof,
                      const DepthToCloudConfig& cloud_config, const IcpConfig& icp,
                      const Eigen::Isometry3d& T_base_cam);

  // Keeps the compact record of a keyframe (its organized ICP cloud, camera frame).
  void AddKeyframe(int64_t id, double path_m, const PointCloud& cloud);
  // An accepted closure between stored keyframe `candidate_id` and the keyframe `path_m` along
  // the path: from then on the drift bound between two keyframes grows with the shortest way
  // between them along the path and through the closures, not with the path alone (after a
  // closure re-anchored the estimate, a later revisit is predicted from it, not from the whole
  // lap since).
  void AddClosure(int64_t candidate_id, double path_m);
  // Candidates for a new keyframe (not stored yet) at T_world_base_cur, `path_m` along the path,
  // against the stored keyframes at their current estimates T_world_base (missing ones skipped)
  // from `first_candidate_id` on (the older ones are out of geometric reach: see LoopClosing).
  std::vector<LoopCandidate> FindCandidates(
      int64_t id, double path_m, const Eigen::Isometry3d& T_world_base_cur, const PointCloud& cloud,
      const std::map<int64_t, Eigen::Isometry3d>& T_world_base,
      int64_t first_candidate_id = std::numeric_limits<int64_t>::min()) const;
  LoopVerification Verify(const LoopCandidate& candidate, const PointCloud& cloud) const;

  // The stored cloud of a keyframe rebuilt (empty when unknown).
  PointCloud Cloud(int64_t id) const;
  size_t MemoryBytes() const;
  size_t size() const { return records_.size(); }
  const LoopClosureConfig& config() const { return config_; }

 private:
  struct Record {
    int64_t id = 0;
    double path_m = 0.0;
    std::vector<uint16_t> depth_mm;        // grid_width x grid_height, z in millimetres, 0 = none
    std::vector<Eigen::Vector3f> samples;  // camera frame
    Eigen::Vector3f centre = Eigen::Vector3f::Zero();  // of the samples' bounding sphere
    float radius_m = 0.0f;
  };
  // False only when no sample can project into the current grid within range: the samples'
  // bounding sphere lies outside the view frustum (an exact shortcut of Overlap's zero).
  bool MayOverlap(const Record& r, const Eigen::Isometry3d& T_cur_other) const;
  double Overlap(const std::vector<Eigen::Vector3f>& samples, const Eigen::Isometry3d& T_cur_other,
                 const std::vector<float>& z_cur, double tolerance_m) const;
  PointCloud Rebuild(const Record& r) const;

  LoopClosureConfig config_;
  TofParameters grid_tof_;  // intrinsics of the ICP grid
  DepthToCloudConfig cloud_config_;
  std::vector<IcpRegistration> stages_;
  Eigen::Isometry3d T_base_cam_, T_cam_base_;
  // The way from path position `path_m` to each position in `to` (ascending): along the path or
  // through one closure.
  std::vector<double> Distances(double path_m, const std::vector<double>& to) const;

  std::map<int64_t, Record> records_;
  std::vector<std::pair<double, double>> closures_;  // path positions of both ends
};

}  // namespace tofslam::frontend
