// Colouring of ToF points from the colour camera (paper section 4, eqs. 14-19, with the
// Brown-Conrady distortion): every point p of the cloud (ToF frame at the depth stamp) is moved to
// the colour camera at the colour image's stamp,
//   p_rgb = T_cam_rgb^-1 * T_camdepth_camrgbstamp^-1 * p          (eq. 18/19, motion compensated)
// projected with the colour intrinsics (eqs. 14-17 + distortion) and given the bilinearly
// interpolated colour there. A z-buffer in the colour image (cells of about one ToF pixel's
// footprint) rejects points hidden behind nearer points from the colour camera's viewpoint.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "sensors/calibration.h"
#include "sensors/image.h"
#include "sensors/point_cloud.h"

namespace tofslam::frontend {

struct ColorizeConfig {
  // z-buffer cell edge in colour pixels; 0 = from the cloud's angular point spacing.
  int zbuffer_cell_px = 0;
  double occlusion_margin_m = 0.05;      // a point this much behind the cell's nearest is hidden
  double occlusion_margin_per_m = 0.03;  // ... plus this fraction of its depth
  std::array<uint8_t, 3> uncolored = {128, 128, 128};  // colour of occluded / outside points
  std::string Validate() const;
};

struct ColorizeStats {
  size_t colored = 0;
  size_t occluded = 0;
  size_t outside = 0;  // behind the colour camera or outside its image
};

// Fills cloud_cam->colors (one per point; uncoloured points get config.uncolored).
ColorizeStats ColorizeCloud(const ImageRgb8& rgb, const CameraIntrinsics& rgb_intrinsics,
                            const Eigen::Isometry3d& T_cam_rgb,
                            const Eigen::Isometry3d& T_camdepth_camrgbstamp, PointCloud* cloud_cam,
                            const ColorizeConfig& config = {});

}  // namespace tofslam::frontend
