// Appearance place recognition for when the pose is lost (issue 20, item 1): ORB features of each
// keyframe's colour image, lifted to 3D through its own depth cloud; a query image is matched
// against a shortlist of them (hashed near neighbours, then Hamming with Lowe's ratio test) and
// the best keyframes' relative poses are solved by PnP with RANSAC, so the geometric verification
// (LoopClosureDetector::Verify) can start from them. Poses here are of the ToF camera unless named
// _rgb; T_a_b maps b into a.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sensors/calibration.h"
#include "sensors/measurements.h"
#include "sensors/point_cloud.h"

namespace tofslam::frontend {

struct AppearanceConfig {
  bool enabled = true;
  int image_width_px = 320;  // images are converted to grey and shrunk to at most this width
  // A keyframe joins the index only this far along the path from the last one that joined
  // (the ORB features cost ~0.6 ms a keyframe; one match is enough to re-anchor).
  double index_spacing_m = 0.5;
  int max_features = 300;  // ORB keypoints per keyframe
  // FAST corner threshold in grey levels (OpenCV's default 20 finds few corners on plaster).
  int fast_threshold = 5;
  double max_ratio = 0.8;  // Lowe's ratio: best / second-best Hamming distance
  // A keypoint takes the depth of the nearest ToF point projected into the image within this
  // radius (pixels of the shrunk image); keypoints without one are not kept.
  double lift_radius_px = 3.0;
  int min_matches = 30;              // ratio-test matches with a 3D point, to try PnP
  int min_pnp_inliers = 20;          // RANSAC inliers, to propose the keyframe
  double pnp_reprojection_px = 3.0;  // RANSAC inlier threshold (shrunk image)
  int max_candidates = 2;            // proposed per query, most PnP inliers first
  // With more keyframes than this, only this many are matched and tried by PnP: those with the
  // most query features that have a near neighbour among theirs (frontend/descriptor_hash.h);
  // the rest are not compared one by one. 0: every keyframe (brute force).
  int shortlist_size = 10;
  int shortlist_max_distance_bits = 64;  // a near neighbour: at most this Hamming distance
  // The proposal's uncertainty for the verification's prediction-consistency check.
  double bound_m = 0.3;
  double bound_rad = 0.15;
  std::string Validate() const;  // "" when valid, else "field: problem"
};

struct AppearanceMatch {
  int64_t keyframe_id = 0;
  int matches = 0, inliers = 0;
  Eigen::Isometry3d T_cand_cur_cam = Eigen::Isometry3d::Identity();  // ToF cameras
};

class AppearanceIndex {
 public:
  AppearanceIndex(const AppearanceConfig& config, const ColorCameraParameters& rgb,
                  const Eigen::Isometry3d& T_cam_rgb);
  ~AppearanceIndex();

  // Keeps the features of keyframe `id`: its colour image and its depth cloud (ToF camera frame),
  // with T_camdepth_camrgb the ToF camera at the depth stamp from the one at the image stamp.
  void AddKeyframe(int64_t id, const ColorImage& rgb, const PointCloud& cloud_cam,
                   const Eigen::Isometry3d& T_camdepth_camrgb = Eigen::Isometry3d::Identity());
  // Keyframes before `before_id` that look like `rgb`, with their PnP relative poses.
  std::vector<AppearanceMatch> Query(
      const ColorImage& rgb, int64_t before_id,
      const Eigen::Isometry3d& T_camdepth_camrgb = Eigen::Isometry3d::Identity()) const;

  size_t size() const;
  size_t MemoryBytes() const;
  const AppearanceConfig& config() const { return config_; }

 private:
  struct Impl;
  AppearanceConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tofslam::frontend
