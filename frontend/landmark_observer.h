// AprilTag landmark observations for one keyframe (paper section 3.1, eqs. 4-6): tags detected in
// the ToF amplitude image and in the colour image nearest in time, gated, posed with
// estimate_tag_pose, refined with the depth points on the tag, and expressed as T_cam_tag in the
// ToF camera frame at the depth stamp, with an information matrix (tag-frame tangent) that falls
// with distance and viewing angle. The absolute correction of eq. (6) is then
//   T_world_base = T_world_tag * (T_base_cam * T_cam_tag)^-1     (BasePoseFromTag, landmark_map.h).
// Every rejected detection is counted under a reason; nothing here throws per frame.
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "frontend/apriltag_detector.h"
#include "frontend/cloud_colorizer.h"  // the pipeline colours with the same rgb/depth pairing
#include "frontend/tag_pose_refiner.h"
#include "frontend/tag_search_region.h"
#include "sensors/calibration.h"
#include "sensors/landmark_map.h"
#include "sensors/measurements.h"
#include "sensors/point_cloud.h"

namespace tofslam::frontend {

struct LandmarkObserverConfig {
  bool use_amplitude = true;
  bool use_rgb = true;
  double max_rgb_depth_dt_s = 0.1;  // colour image further from the depth stamp: no depth partner
  double min_side_rgb_px = 10.0;    // "too_small"
  double min_side_amplitude_px = 4.0;
  double border_margin_px = 1.0;         // corner closer to the image edge: "partly_out_of_view"
  double max_blur_sigma_px = 2.0;        // estimated edge blur of a colour detection: "blurred"
  double max_object_space_error = 1e-3;  // estimate_tag_pose error (m^2): "pose_failed"
  TagCovarianceConfig covariance;
  TagRefineConfig refine;
  std::string Validate() const;
};

struct LandmarkObserverStats {
  size_t calls = 0;
  size_t amplitude_images = 0;
  size_t rgb_images = 0;
  size_t rgb_without_depth_partner = 0;
  size_t rgb_without_predicted_tag = 0;  // colour images not searched: no tag predicted in view
  size_t detections = 0;                 // raw detections of the library, both sources
  size_t accepted = 0;
  size_t accepted_rgb = 0;
  size_t accepted_amplitude = 0;
  size_t depth_refined = 0;
  // reason -> count: unknown_family, unknown_id, too_small, partly_out_of_view, low_margin,
  // blurred, no_depth_partner, pose_failed, duplicate_id
  std::map<std::string, size_t> rejected;
};

// Flat name -> count view of the stats (for report.json; converts to nlohmann::json).
std::map<std::string, size_t> ToJsonCounts(const LandmarkObserverStats& stats);

// Edge blur of a detection in an 8-bit grey image: the Gaussian sigma (pixels) of the tag's outer
// black-white edge estimated from its steepest gradient relative to its contrast.
double EstimateEdgeBlurPx(int width, int height, const uint8_t* gray, const TagDetection& det);

class LandmarkObserver {
 public:
  // Throws std::invalid_argument for an invalid config; a map family that libapriltag does not
  // provide is not an exception: every Observe() then counts "unknown_family".
  LandmarkObserver(const RunConfig& run, const LandmarkMap& map, const TagDetectorConfig& tags,
                   const LandmarkObserverConfig& config = {});
  ~LandmarkObserver();

  // depth: the keyframe's frame (its amplitude image is searched); cloud_cam: its cloud in the
  // ToF frame (nullable: computed from depth); rgb: the colour image nearest in time (nullable);
  // T_camdepth_camrgbstamp: the ToF camera at the colour stamp in the ToF camera at the depth
  // stamp (identity when unknown); rgb_region: where to search the colour image (nullable: all
  // of it; empty: not at all, counted as rgb_without_predicted_tag; tag_search_region.h).
  std::vector<LandmarkObservation> Observe(const DepthFrame& depth, const PointCloud* cloud_cam,
                                           const ColorImage* rgb,
                                           const Eigen::Isometry3d& T_camdepth_camrgbstamp,
                                           const PixelRegion* rgb_region = nullptr);

  const LandmarkObserverStats& stats() const { return stats_; }

 private:
  struct Candidate;
  bool Gate(const TagDetection& d, int width, int height, bool is_rgb, const uint8_t* gray);
  void Reject(const std::string& reason) { ++stats_.rejected[reason]; }

  RunConfig run_;
  LandmarkMap map_;
  LandmarkObserverConfig config_;
  std::unique_ptr<AprilTagDetector> detector_;  // null when the family is unknown
  LandmarkObserverStats stats_;
};

}  // namespace tofslam::frontend
