// Depth image -> organized point cloud in the ToF camera's optical frame (z forward, x right,
// y down), with the ToF validity model of run.yaml (depth scale, amplitude threshold, min/max
// range), flying-pixel removal and normals from the organized pixel grid (no kd-tree).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sensors/calibration.h"
#include "sensors/measurements.h"
#include "sensors/point_cloud.h"

namespace tofslam::frontend {

struct DepthToCloudConfig {
  int flying_pixel_window_px = 1;  // neighbourhood radius (output grid) for the jump test; 0: off
  double flying_pixel_max_jump_m = 0.10;  // a neighbour further than this in depth marks a jump ...
  double flying_pixel_jump_per_m = 0.02;  // ... plus this much per metre of depth
  // With an amplitude image (a ToF camera): a pixel with a neighbour that has no measurable return
  // is flying too. At a silhouette against a far background, its phase mixes the background's
  // weak return in, which the jump test cannot see, and its plane fits spread that error over the
  // pixels around it: a yaw error at every wall end and box edge (docs/experiments.md, "Mixed
  // pixels at silhouettes"). Without an amplitude image (structured light: holes are shadows)
  // there is nothing to say it.
  bool flying_pixel_next_to_no_return = true;
  double amplitude_threshold = -1;            // < 0: use TofParameters::amplitude_threshold
  double min_range_m = -1, max_range_m = -1;  // < 0: use TofParameters
  bool compute_normals = true;
  // Normals: plane fit (PCA) over the (2r+1)^2 same-surface neighbours when normal_window_px = r
  // > 0 (robust to ToF noise at 64x48, where 1-pixel differences are mostly noise); with 0, the
  // cross product of the neighbour differences at distance normal_step_px.
  int normal_window_px = 3;
  // With the plane-fit normals: remove the bias that range noise (along the pixel rays, not along
  // the normal) puts into a least-squares plane fit: n ∝ cov^-1 u instead of the smallest
  // eigenvector of cov (u the pixel ray; frontend/plane_fit.h, FitPlanes). The bias depends on
  // the incidence angle, so it differs between two views of one wall and turns into a yaw drift
  // (docs/experiments.md, "Line-of-sight normals"). It takes all of the fit's residual as noise
  // along the rays, so like the local planes it is off in icp_odometry for 7-Scenes' Kinect frames.
  bool line_of_sight_normals = true;
  // With the plane-fit normals: move each point along its pixel ray onto its fitted plane, which
  // removes most of the range noise across the surface (as KinectFusion's bilateral filter does;
  // the jump test keeps the fit on one surface; not at grazing incidence, beyond 78 deg). It also
  // rounds creases by up to a pixel footprint within the window. It pays only together with the
  // line-of-sight normals and the smooth point selection (point_selection.h); figures in
  // docs/experiments.md, "Points on their local planes". Assumes independent range noise per
  // pixel: icp_odometry turns it off for the 7-Scenes Kinect frames (IcpOdometryConfig).
  bool project_to_local_plane = true;
  // With the plane-fit normals: no normal (so no ICP point) where the window is not a plane, i.e.
  // its scatter along the fitted normal exceeds this fraction of its total scatter (the surface
  // variation, at most 1/3; 0: off). At a crease the window blends two faces: the normal leans
  // between them and normal-space sampling favours exactly those rare normals. Off by default:
  // 0.05 helps the simulator's tags-on runs but drops thin or noisy surfaces and the corners
  // that a bare corridor's registration needs (docs/experiments.md, "Creases out of ICP").
  double max_surface_variation = 0.0;
  // Range noise per point (PointCloud::range_sigma_m, which ICP weighs its pairs by) from the
  // amplitude image, when the frame has one: fewer returned photons, more phase noise,
  //   sigma = noise_sigma_at_ref_m * (noise_ref_amplitude / A)^noise_amplitude_exponent,
  // capped at max_noise_sigma_m (a block of k valid pixels: the block mean amplitude, / sqrt(k)).
  // noise_sigma_at_ref_m = 0: no noise model. Only the ratios between points matter to ICP.
  // Off by default: its small gain on the simulator's runs vanished, and turned into a loss, when
  // the exponent was off the simulator's (docs/experiments.md, "Range noise from the amplitude").
  // Set all three from your camera's noise calibration to use it.
  double noise_sigma_at_ref_m = 0.0;
  double noise_ref_amplitude = 1000.0;
  double noise_amplitude_exponent = 0.75;
  double max_noise_sigma_m = 0.5;
  int normal_step_px = 1;
  // When normals are computed, points whose normal cannot be computed (no valid neighbour along x
  // or along y) are dropped, so that has_normals() holds; set this to keep them with a normal
  // along the viewing ray instead (for colouring / mapping, not for ICP).
  bool keep_points_without_normal = false;
  int decimation = 1;  // 1, 2, 4, ...: block-decimate (median of valid depths)
  // Depth PNG values are the z coordinate (Kinect, TUM, 7-Scenes). Set for sensors that store the
  // radial distance along the pixel ray (a raw PMD range image, eq. (1)).
  bool depth_is_radial = false;

  std::string Validate() const;
};

// Organized back-projection: one point per valid pixel, pixel_index = y*width+x of the
// (decimated) image, width/height of the (decimated) grid; normals from the organized grid (cross
// product of neighbour differences), oriented towards the camera. Undistorts with the intrinsics'
// distortion through a per-pixel ray table that is computed once per intrinsics and cached (per
// thread). NaN/inf never appear in the output. Bad input (size mismatch with the intrinsics,
// invalid config) gives an empty cloud.
PointCloud DepthToCloud(const DepthFrame& frame, const TofParameters& tof,
                        const DepthToCloudConfig& config);
// The same, and says why the cloud is empty when it is (empty string otherwise).
PointCloud DepthToCloud(const DepthFrame& frame, const TofParameters& tof,
                        const DepthToCloudConfig& config, std::string* error);

// The per-pixel rays DepthToCloud back-projects along (point = ray * depth; z-depth: (x, y, 1),
// radial: unit; zero where undistortion failed), row-major over the decimated grid.
std::shared_ptr<const std::vector<Eigen::Vector3f>> CloudRays(const TofParameters& tof,
                                                              const DepthToCloudConfig& config);

// Pinhole intrinsics of the decimated grid (block centres), with the same distortion applied in
// the normalized image plane: what projects a cloud point onto its (decimated) pixel.
CameraIntrinsics DecimatedIntrinsics(const CameraIntrinsics& intrinsics, int decimation);

}  // namespace tofslam::frontend
