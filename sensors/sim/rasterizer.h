// Visibility for both cameras: for every camera ray, the nearest quad, its depth and texture
// coordinates (a "G-buffer"). Quads are projected one at a time; only the rays inside the
// projected bounding box are tested, and each of those is intersected exactly with the quad's
// plane, so the result per ray equals Raycast() (perspective-correct by construction) at a cost
// that is independent of the number of quads outside the view.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "sensors/calibration.h"
#include "sensors/sim/scene.h"

namespace tofslam::sim {

// The rays of a camera, as normalized image coordinates (x/z, y/z) in the optical frame.
struct RayGrid {
  int width = 0;
  int height = 0;
  std::vector<Eigen::Vector2d> xy;  // row-major
  // Regular pinhole grid: xy = ((u - cx) / fx, (v - cy) / fy); lets the rasterizer visit only the
  // pixel rectangle of a quad. Otherwise (lens distortion) every ray is checked against the box.
  bool regular = false;
  double fx = 1, fy = 1, cx = 0, cy = 0;

  // supersample x supersample rays per pixel, evenly spread over the pixel (OpenCV convention:
  // pixel u covers [u - 0.5, u + 0.5]). Distorted intrinsics are undistorted per ray.
  static RayGrid FromIntrinsics(const CameraIntrinsics& k, int supersample = 1);
};

struct GBuffer {
  int width = 0;
  int height = 0;
  std::vector<double> z;  // optical-axis depth; +inf where nothing was hit
  std::vector<int> quad;  // -1 where nothing was hit
  std::vector<float> s, t;
  void Reset(int w, int h);
  size_t size() const { return z.size(); }
};

// Renders quads (world frame) seen from T_world_cam into gbuffer (same size as the grid).
void Rasterize(const std::vector<Quad>& quads_world, const Eigen::Isometry3d& T_world_cam,
               const RayGrid& grid, double near_m, GBuffer* gbuffer);

}  // namespace tofslam::sim
