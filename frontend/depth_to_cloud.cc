// Depth image -> organized cloud. Steps: validity (depth, amplitude, range) per input pixel ->
// block decimation (lower median of the valid depths, so no value between two surfaces is made
// up) -> flying-pixel test on the output grid -> back-projection through a cached ray table ->
// normals from neighbour differences on the grid or plane fits, the points moved onto their planes.
#include "frontend/depth_to_cloud.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <vector>

#include "frontend/camera_projection.h"
#include "frontend/plane_fit.h"
#include "frontend/window_moments.h"

namespace tofslam::frontend {
namespace {

struct RayTable {
  CameraIntrinsics intrinsics;
  int decimation = 1;
  bool radial = false;
  int width = 0, height = 0;          // output grid
  std::vector<Eigen::Vector3f> rays;  // z-depth: (x, y, 1); radial: unit vector
  std::vector<uint8_t> valid;         // undistortion converged
};

bool SameIntrinsics(const CameraIntrinsics& a, const CameraIntrinsics& b) {
  return a.width_px == b.width_px && a.height_px == b.height_px && a.fx_px == b.fx_px &&
         a.fy_px == b.fy_px && a.cx_px == b.cx_px && a.cy_px == b.cy_px &&
         a.distortion == b.distortion;
}

std::shared_ptr<const RayTable> BuildRayTable(const CameraIntrinsics& K, int decimation,
                                              bool radial) {
  auto table = std::make_shared<RayTable>();
  table->intrinsics = K;
  table->decimation = decimation;
  table->radial = radial;
  table->width = K.width_px / decimation;
  table->height = K.height_px / decimation;
  const size_t n = static_cast<size_t>(table->width) * table->height;
  table->rays.resize(n);
  table->valid.assign(n, 0);
  const bool distorted = K.HasDistortion();
  const double half = 0.5 * (decimation - 1);
  for (int v = 0; v < table->height; ++v) {
    for (int u = 0; u < table->width; ++u) {
      const double xd = (u * decimation + half - K.cx_px) / K.fx_px;
      const double yd = (v * decimation + half - K.cy_px) / K.fy_px;
      Eigen::Vector2d xy(xd, yd);
      const bool ok = !distorted || UndistortCoordinates(K.distortion, {xd, yd}, &xy);
      const size_t i = static_cast<size_t>(v) * table->width + u;
      if (!ok) continue;
      Eigen::Vector3d ray(xy.x(), xy.y(), 1.0);
      if (radial) ray.normalize();
      table->rays[i] = ray.cast<float>();
      table->valid[i] = 1;
    }
  }
  return table;
}

// One cached table per thread (the last intrinsics used); rebuilding costs ~10 ms at 640x480.
std::shared_ptr<const RayTable> GetRayTable(const CameraIntrinsics& K, int decimation,
                                            bool radial) {
  thread_local std::shared_ptr<const RayTable> cached;
  if (!cached || cached->decimation != decimation || cached->radial != radial ||
      !SameIntrinsics(cached->intrinsics, K)) {
    cached = BuildRayTable(K, decimation, radial);
  }
  return cached;
}

// No plane where the window is not one: its scatter along the fitted normal, over its total
// scatter (the surface variation of Pauly et al. 2002, lambda_0 / trace for the eigenvector
// normal), above the bound marks a crease, a corner or clutter.
void DropCurvedWindows(const PlaneFitBatch& b, float max_surface_variation,
                       PlaneFitResult* planes) {
  for (size_t i = 0; i < b.size(); ++i) {
    const float x = planes->nx[i], y = planes->ny[i], z = planes->nz[i];
    const float along_normal = x * x * b.c00[i] + y * y * b.c11[i] + z * z * b.c22[i] +
                               2.0f * (x * y * b.c01[i] + x * z * b.c02[i] + y * z * b.c12[i]);
    const float total = b.c00[i] + b.c11[i] + b.c22[i];
    if (!(along_normal <= max_surface_variation * total)) planes->valid[i] = 0;
  }
}

// Plane-fit normals on the grid: each kept pixel's window moments (from the summed-area tables;
// neighbour by neighbour where the window holds a depth jump beyond the pixel's threshold), then
// all planes in one batch.
void FitGridPlanes(const std::vector<Eigen::Vector3f>& grid, const std::vector<uint8_t>& keep,
                   const std::vector<float>& z, const std::vector<float>& jump, int W, int H, int r,
                   bool line_of_sight, float max_surface_variation, PlaneFitResult* planes) {
  PlaneFitBatch batch;
  BoxMoments(grid, keep, W, H, r, &batch);
  std::vector<float> zmin, zmax;
  WindowDepthRange(z, keep, W, H, r, &zmin, &zmax);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const size_t i = static_cast<size_t>(v) * W + u;
      if (!keep[i]) {
        batch.count[i] = 0.0f;  // no plane for a dropped pixel
      } else if (zmax[i] - z[i] > jump[i] || z[i] - zmin[i] > jump[i]) {
        batch.Set(i, NeighbourMoments(grid, keep, z, W, H, u, v, r, jump[i]), grid[i]);
      }
    }
  }
  FitPlanes(batch, line_of_sight, planes);
  if (max_surface_variation > 0.0f) DropCurvedWindows(batch, max_surface_variation, planes);
}

// The output grid between the steps (one entry per output pixel).
struct DepthGrid {
  int width = 0, height = 0;
  std::vector<float> z;                 // z (or range) in metres, 0 = invalid
  std::vector<float> sigma;             // range noise from the amplitude; empty without a model
  bool has_amplitude = false;           // the frame came with an amplitude image (ToF)
  std::vector<uint8_t> keep;            // valid and not a flying pixel
  std::vector<float> jump;              // the pixel's depth-jump threshold, m
  std::vector<Eigen::Vector3f> points;  // back-projected kept pixels (zero elsewhere)
};

std::string CheckInputs(const DepthFrame& frame, const TofParameters& tof,
                        const DepthToCloudConfig& config) {
  const std::string config_error = config.Validate();
  if (!config_error.empty()) return "invalid DepthToCloudConfig: " + config_error;
  const CameraIntrinsics& K = tof.intrinsics;
  if (!K.Validate().empty()) return "invalid intrinsics: " + K.Validate();
  if (!(tof.depth_scale_per_m > 0) || !std::isfinite(tof.depth_scale_per_m))
    return "depth_scale_per_m must be > 0";
  const ImageU16& depth = frame.depth;
  if (depth.width != K.width_px || depth.height != K.height_px ||
      depth.data.size() != static_cast<size_t>(depth.width) * depth.height)
    return "depth image size does not match the intrinsics";
  if (!frame.amplitude.empty() &&
      (frame.amplitude.width != depth.width || frame.amplitude.height != depth.height ||
       frame.amplitude.data.size() != depth.data.size()))
    return "amplitude image size does not match the depth image";
  if (K.width_px < config.decimation || K.height_px < config.decimation)
    return "image smaller than the decimation block";
  return "";
}

// 1. Validity (depth range, amplitude) and block decimation: the lower median of a block's valid
// depths, when at least half of the block is valid (else it straddles a hole or an edge).
DepthGrid ValidDepths(const DepthFrame& frame, const TofParameters& tof,
                      const DepthToCloudConfig& config, const RayTable& table) {
  const ImageU16& depth = frame.depth;
  const bool use_amplitude = !frame.amplitude.empty();
  const double amp_threshold =
      config.amplitude_threshold >= 0 ? config.amplitude_threshold : tof.amplitude_threshold;
  const double min_m = config.min_range_m >= 0 ? config.min_range_m : tof.min_range_m;
  const double max_m = config.max_range_m >= 0 ? config.max_range_m : tof.max_range_m;
  const double scale = 1.0 / tof.depth_scale_per_m;
  // Valid raw values are those in [lo, hi] (integers, so compare in PNG units).
  const double lo = std::max(1.0, std::ceil(min_m * tof.depth_scale_per_m));
  const double hi = std::floor(max_m * tof.depth_scale_per_m);
  DepthGrid g;
  g.width = table.width;
  g.height = table.height;
  const size_t n = static_cast<size_t>(g.width) * g.height;
  g.z.assign(n, 0.0f);
  g.has_amplitude = use_amplitude;
  const bool noise_model = use_amplitude && config.noise_sigma_at_ref_m > 0;
  g.sigma.assign(noise_model ? n : 0, 0.0f);
  auto sigma_of = [&](double amplitude) {
    const double a = std::max(amplitude, 1e-3);
    return std::min(config.max_noise_sigma_m,
                    config.noise_sigma_at_ref_m *
                        std::pow(config.noise_ref_amplitude / a, config.noise_amplitude_exponent));
  };
  auto pixel_ok = [&](size_t src) {
    const double raw = depth.data[src];
    if (raw < lo || raw > hi) return false;
    return !(use_amplitude && amp_threshold > 0 && frame.amplitude.data[src] < amp_threshold);
  };
  const int d = config.decimation;
  std::vector<uint16_t> block;
  block.reserve(static_cast<size_t>(d) * d);
  for (int v = 0; v < g.height; ++v) {
    for (int u = 0; u < g.width; ++u) {
      const size_t i = static_cast<size_t>(v) * g.width + u;
      if (d == 1) {
        if (!pixel_ok(i)) continue;
        g.z[i] = static_cast<float>(depth.data[i] * scale);
        if (noise_model) g.sigma[i] = static_cast<float>(sigma_of(frame.amplitude.data[i]));
        continue;
      }
      block.clear();
      double amplitude_sum = 0.0;
      for (int dy = 0; dy < d; ++dy) {
        const size_t row = static_cast<size_t>(v * d + dy) * depth.width;
        for (int dx = 0; dx < d; ++dx) {
          const size_t src = row + u * d + dx;
          if (!pixel_ok(src)) continue;
          block.push_back(depth.data[src]);
          if (noise_model) amplitude_sum += frame.amplitude.data[src];
        }
      }
      if (block.empty() || static_cast<int>(block.size()) * 2 < d * d) continue;
      auto mid = block.begin() + (block.size() - 1) / 2;
      std::nth_element(block.begin(), mid, block.end());
      g.z[i] = static_cast<float>(*mid * scale);
      if (noise_model)
        g.sigma[i] = static_cast<float>(sigma_of(amplitude_sum / block.size()) /
                                        std::sqrt(static_cast<double>(block.size())));
    }
  }
  for (size_t i = 0; i < n; ++i)
    if (!table.valid[i]) g.z[i] = 0.0f;
  return g;
}

// 2. Flying pixels: a pixel with a depth jump to any valid neighbour lies on (or between) depth
// discontinuities, where ToF and structured-light sensors mix foreground and background. It is
// flying when its window's largest or smallest valid depth is beyond its threshold, or (ToF, with
// flying_pixel_next_to_no_return) when its window holds a pixel without a measurable return.
void RejectFlyingPixels(const DepthToCloudConfig& config, DepthGrid* g) {
  const size_t n = g->z.size();
  std::vector<uint8_t> valid(n);
  g->keep.assign(n, 0);
  g->jump.resize(n);
  for (size_t i = 0; i < n; ++i) {
    valid[i] = g->z[i] > 0.0f;
    g->jump[i] = static_cast<float>(config.flying_pixel_max_jump_m +
                                    config.flying_pixel_jump_per_m * g->z[i]);
  }
  std::vector<float> zmin, zmax;
  WindowDepthRange(g->z, valid, g->width, g->height, config.flying_pixel_window_px, &zmin, &zmax);
  for (size_t i = 0; i < n; ++i) {
    g->keep[i] = valid[i] && zmax[i] - g->z[i] <= g->jump[i] && g->z[i] - zmin[i] <= g->jump[i];
  }
  if (config.flying_pixel_next_to_no_return && g->has_amplitude) {
    // The window's largest "no return" flag (1 where the pixel has no depth).
    std::vector<float> no_return(n), lowest, highest;
    for (size_t i = 0; i < n; ++i) no_return[i] = valid[i] ? 0.0f : 1.0f;
    const std::vector<uint8_t> every(n, 1);
    WindowDepthRange(no_return, every, g->width, g->height, config.flying_pixel_window_px, &lowest,
                     &highest);
    for (size_t i = 0; i < n; ++i) g->keep[i] = g->keep[i] && highest[i] < 0.5f;
  }
  g->points.assign(n, Eigen::Vector3f::Zero());
}

// 4a. The fitted plane's normal, oriented towards the camera; the point is moved onto the plane
// along its pixel ray (where the range noise is, so it stays on its pixel: n.(s p) = n.p -
// offset), except at grazing incidence (|cos| < 0.2), where a small offset means a large range
// change. False when there is no plane.
bool PlaneNormal(const PlaneFitResult& planes, size_t i, bool project, Eigen::Vector3f* p,
                 Eigen::Vector3f* normal) {
  *normal = Eigen::Vector3f(planes.nx[i], planes.ny[i], planes.nz[i]);
  const float offset_m = planes.offset_m[i];
  if (!planes.valid[i]) normal->setZero();
  if (!normal->allFinite() || normal->squaredNorm() < 0.5f) return false;
  if (project && std::isfinite(offset_m)) {
    const float np = normal->dot(*p);
    if (std::abs(np) >= 0.2f * p->norm()) *p *= 1.0f - offset_m / np;
  }
  if (normal->dot(*p) > 0.0f) *normal = -*normal;
  return true;
}

// 4b. Cross product of the horizontal and vertical differences (central when both neighbours are
// on the same surface, one-sided otherwise), oriented towards the camera.
bool DifferenceNormal(const DepthGrid& g, int u, int v, int s, Eigen::Vector3f* normal) {
  const int W = g.width;
  const size_t i = static_cast<size_t>(v) * W + u;
  auto same_surface = [&](int uu, int vv) -> bool {
    if (uu < 0 || uu >= W || vv < 0 || vv >= g.height) return false;
    const size_t j = static_cast<size_t>(vv) * W + uu;
    return g.keep[j] && std::abs(g.z[j] - g.z[i]) <= g.jump[i];
  };
  const bool r_ok = same_surface(u + s, v), l_ok = same_surface(u - s, v);
  const bool d_ok = same_surface(u, v + s), u_ok = same_surface(u, v - s);
  if (!((r_ok || l_ok) && (d_ok || u_ok))) return false;
  const Eigen::Vector3f& p = g.points[i];
  const size_t row = static_cast<size_t>(s) * W;
  const Eigen::Vector3f dx = (r_ok ? g.points[i + s] : p) - (l_ok ? g.points[i - s] : p);
  const Eigen::Vector3f dy = (d_ok ? g.points[i + row] : p) - (u_ok ? g.points[i - row] : p);
  *normal = dx.cross(dy);
  const float len = normal->norm();
  if (!(len > 1e-12f && std::isfinite(len))) return false;
  *normal /= len;
  if (normal->dot(p) > 0.0f) *normal = -*normal;
  return true;
}

// 5. The kept pixels with their normals (plane fits when given, else differences) in grid order.
PointCloud AssembleCloud(const DepthGrid& g, const DepthToCloudConfig& config,
                         const PlaneFitResult* planes) {
  PointCloud cloud;
  cloud.width = g.width;
  cloud.height = g.height;
  const size_t n = g.z.size();
  cloud.points.reserve(n);
  cloud.pixel_index.reserve(n);
  if (config.compute_normals) cloud.normals.reserve(n);
  if (!g.sigma.empty()) cloud.range_sigma_m.reserve(n);
  for (int v = 0; v < g.height; ++v) {
    for (int u = 0; u < g.width; ++u) {
      const size_t i = static_cast<size_t>(v) * g.width + u;
      if (!g.keep[i]) continue;
      Eigen::Vector3f p = g.points[i];
      if (!p.allFinite()) continue;
      Eigen::Vector3f normal = Eigen::Vector3f::Zero();
      if (config.compute_normals) {
        const bool ok = planes ? PlaneNormal(*planes, i, config.project_to_local_plane, &p, &normal)
                               : DifferenceNormal(g, u, v, config.normal_step_px, &normal);
        if (!ok) {
          if (!config.keep_points_without_normal) continue;
          normal = -p.normalized();
          if (!normal.allFinite()) continue;
        }
      }
      cloud.points.push_back(p);
      cloud.pixel_index.push_back(static_cast<int>(i));
      if (!g.sigma.empty()) cloud.range_sigma_m.push_back(g.sigma[i]);
      if (config.compute_normals) cloud.normals.push_back(normal);
    }
  }
  return cloud;
}

}  // namespace

std::string DepthToCloudConfig::Validate() const {
  std::ostringstream e;
  if (flying_pixel_window_px < 0 || flying_pixel_window_px > 5)
    e << "flying_pixel_window_px must be in [0, 5]; ";
  if (!(flying_pixel_max_jump_m > 0)) e << "flying_pixel_max_jump_m must be > 0; ";
  if (!(flying_pixel_jump_per_m >= 0)) e << "flying_pixel_jump_per_m must be >= 0; ";
  if (std::isnan(amplitude_threshold)) e << "amplitude_threshold is NaN; ";
  if (std::isnan(min_range_m) || std::isnan(max_range_m)) e << "range is NaN; ";
  if (min_range_m >= 0 && max_range_m >= 0 && max_range_m <= min_range_m)
    e << "max_range_m must exceed min_range_m; ";
  if (normal_step_px < 1 || normal_step_px > 5) e << "normal_step_px must be in [1, 5]; ";
  if (normal_window_px < 0 || normal_window_px > 5) e << "normal_window_px must be in [0, 5]; ";
  if (!(max_surface_variation >= 0 && max_surface_variation <= 1.0 / 3.0))
    e << "max_surface_variation must be in [0, 1/3]; ";
  if (!(noise_sigma_at_ref_m >= 0) || !std::isfinite(noise_sigma_at_ref_m))
    e << "noise_sigma_at_ref_m must be >= 0; ";
  if (!(noise_ref_amplitude > 0) || !std::isfinite(noise_ref_amplitude))
    e << "noise_ref_amplitude must be > 0; ";
  if (!(noise_amplitude_exponent >= 0 && noise_amplitude_exponent <= 3))
    e << "noise_amplitude_exponent must be in [0, 3]; ";
  if (!(max_noise_sigma_m > 0) || !std::isfinite(max_noise_sigma_m))
    e << "max_noise_sigma_m must be > 0; ";
  if (decimation < 1 || decimation > 16) e << "decimation must be in [1, 16]; ";
  return e.str();
}

CameraIntrinsics DecimatedIntrinsics(const CameraIntrinsics& K, int decimation) {
  CameraIntrinsics out = K;
  if (decimation <= 1) return out;
  const double half = 0.5 * (decimation - 1);
  out.width_px = K.width_px / decimation;
  out.height_px = K.height_px / decimation;
  out.fx_px = K.fx_px / decimation;
  out.fy_px = K.fy_px / decimation;
  out.cx_px = (K.cx_px - half) / decimation;
  out.cy_px = (K.cy_px - half) / decimation;
  return out;
}

PointCloud DepthToCloud(const DepthFrame& frame, const TofParameters& tof,
                        const DepthToCloudConfig& config) {
  return DepthToCloud(frame, tof, config, nullptr);
}

std::shared_ptr<const std::vector<Eigen::Vector3f>> CloudRays(const TofParameters& tof,
                                                              const DepthToCloudConfig& config) {
  const auto table = GetRayTable(tof.intrinsics, config.decimation, config.depth_is_radial);
  return std::shared_ptr<const std::vector<Eigen::Vector3f>>(table, &table->rays);
}

PointCloud DepthToCloud(const DepthFrame& frame, const TofParameters& tof,
                        const DepthToCloudConfig& config, std::string* error) {
  if (error) error->clear();
  if (const std::string why = CheckInputs(frame, tof, config); !why.empty()) {
    if (error) *error = why;
    return PointCloud();
  }
  const auto table = GetRayTable(tof.intrinsics, config.decimation, config.depth_is_radial);
  DepthGrid g = ValidDepths(frame, tof, config, *table);  // 1.
  RejectFlyingPixels(config, &g);                         // 2.
  for (size_t i = 0; i < g.z.size(); ++i)                 // 3.
    if (g.keep[i]) g.points[i] = table->rays[i] * g.z[i];
  const bool plane_fit = config.compute_normals && config.normal_window_px > 0;
  PlaneFitResult planes;  // 4.
  if (plane_fit) {
    FitGridPlanes(g.points, g.keep, g.z, g.jump, g.width, g.height, config.normal_window_px,
                  config.line_of_sight_normals, static_cast<float>(config.max_surface_variation),
                  &planes);
  }
  PointCloud cloud = AssembleCloud(g, config, plane_fit ? &planes : nullptr);
  if (cloud.points.empty() && error) *error = "no valid depth pixel";
  return cloud;
}

}  // namespace tofslam::frontend
