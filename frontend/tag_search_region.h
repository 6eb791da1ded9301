// Where the known tags should appear in a camera image seen from a predicted pose: the union of
// their projected outlines, widened by the pose uncertainty, so the detector searches that part
// of the image instead of all of it (issue 19: tag detection per call).
#pragma once

#include <Eigen/Geometry>
#include <string>

#include "sensors/calibration.h"
#include "sensors/landmark_map.h"

namespace tofslam::frontend {

// [x0, x1) x [y0, y1), pixels.
struct PixelRegion {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
  bool empty() const { return x1 <= x0 || y1 <= y0; }
};

struct TagSearchRegionConfig {
  bool enabled = true;             // false: always the whole image
  double min_margin_px = 32;       // added around each predicted outline ...
  double size_margin = 0.5;        // ... plus this fraction of the outline's larger side ...
  double sigma_factor = 3.0;       // ... plus this many sigma of the pose uncertainty, in pixels
  double max_area_fraction = 0.5;  // larger regions: the whole image (no gain, more risk)
  // A predicted (not blind) detection for which no tag is predicted in the colour camera's view
  // (it was worthwhile for the ToF camera's) searches the amplitude image only; false: the whole
  // colour image as well.
  bool skip_colour_without_tags = true;
  std::string Validate() const;
};

// How far a tag at distance_m may appear from its predicted direction: sigma_factor sigma of the
// heading plus the position error seen from that distance, at most half_fov_rad (beyond that the
// tracker is lost and the blind detections take over).
double TagPredictionAngleRad(double half_fov_rad, double sigma_xy_m, double sigma_yaw_rad,
                             double distance_m, double sigma_factor);

// The region of the image (intrinsics k) where the tags of `map` closer than max_range_m (plus
// three sigma) project from the camera pose T_img_world, with position / heading uncertainties
// sigma_xy_m / sigma_yaw_rad (the tracker's).
// The whole image when the region would exceed max_area_fraction of it, when a tag straddles the
// image plane (partly behind the camera), or when disabled; an empty region when no tag is
// predicted in the image.
PixelRegion TagSearchRegion(const CameraIntrinsics& k, const Eigen::Isometry3d& T_img_world,
                            const LandmarkMap& map, double max_range_m, double sigma_xy_m,
                            double sigma_yaw_rad, const TagSearchRegionConfig& config);

}  // namespace tofslam::frontend
