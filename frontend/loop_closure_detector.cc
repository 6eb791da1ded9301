#include "frontend/loop_closure_detector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "frontend/camera_projection.h"
#include "sensors/geometry.h"

namespace tofslam::frontend {

std::string LoopClosureConfig::Validate() const {
  std::ostringstream e;
  auto positive = [&](const char* name, double v) {
    if (e.tellp() == 0 && !(v > 0 && std::isfinite(v))) e << name << ": must be > 0";
  };
  auto non_negative = [&](const char* name, double v) {
    if (e.tellp() == 0 && !(v >= 0 && std::isfinite(v))) e << name << ": must be >= 0";
  };
  auto fraction = [&](const char* name, double v) {
    if (e.tellp() == 0 && !(v >= 0 && v <= 1)) e << name << ": must be in [0, 1]";
  };
  if (min_keyframe_separation < 1) e << "min_keyframe_separation: must be >= 1";
  non_negative("min_travel_m", min_travel_m);
  non_negative("drift_floor_m", drift_floor_m);
  non_negative("drift_m_per_m", drift_m_per_m);
  non_negative("drift_floor_rad", drift_floor_rad);
  non_negative("drift_rad_per_m", drift_rad_per_m);
  positive("max_search_radius_m", max_search_radius_m);
  fraction("min_search_overlap", min_search_overlap);
  if (e.tellp() == 0 && (max_candidates < 1 || max_candidates > 100))
    e << "max_candidates: must be in [1, 100]";
  if (e.tellp() == 0 && (sample_points < 8 || sample_points > 10000))
    e << "sample_points: must be in [8, 10000]";
  if (e.tellp() == 0 && stage_max_correspondence_m.empty())
    e << "stage_max_correspondence_m: needs at least one stage";
  for (double d : stage_max_correspondence_m) positive("stage_max_correspondence_m", d);
  if (e.tellp() == 0 && (stage_max_iterations < 1 || stage_max_iterations > 1000))
    e << "stage_max_iterations: must be in [1, 1000]";
  non_negative("yaw_step_deg", yaw_step_deg);
  if (e.tellp() == 0 && (yaw_steps < 0 || yaw_steps > 10)) e << "yaw_steps: must be in [0, 10]";
  fraction("min_overlap", min_overlap);
  positive("overlap_tolerance_m", overlap_tolerance_m);
  fraction("min_inlier_fraction", min_inlier_fraction);
  positive("max_rmse_m", max_rmse_m);
  non_negative("min_hessian_eigenvalue", min_hessian_eigenvalue);
  if (e.tellp() == 0 && (min_constrained_directions < 1 || min_constrained_directions > 6))
    e << "min_constrained_directions: must be in [1, 6]";
  positive("max_prediction_bounds", max_prediction_bounds);
  return e.str();
}

namespace {

// z of the current cloud per grid pixel (0 = none), for the depth-agreement test.
std::vector<float> DepthLookup(const PointCloud& cloud) {
  std::vector<float> z(static_cast<size_t>(std::max(0, cloud.width * cloud.height)), 0.0f);
  for (size_t i = 0; i < cloud.size() && i < cloud.pixel_index.size(); ++i) {
    const int p = cloud.pixel_index[i];
    if (p >= 0 && p < static_cast<int>(z.size())) z[p] = cloud.points[i].z();
  }
  return z;
}

Eigen::Isometry3d YawAboutBase(double yaw_rad) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

}  // namespace

LoopClosureDetector::LoopClosureDetector(const LoopClosureConfig& config, const TofParameters& tof,
                                         const DepthToCloudConfig& cloud_config,
                                         const IcpConfig& icp, const Eigen::Isometry3d& T_base_cam)
    : config_(config),
      grid_tof_(tof),
      cloud_config_(cloud_config),
      T_base_cam_(T_base_cam),
      T_cam_base_(T_base_cam.inverse()) {
  // Stored grids are already decimated, in millimetres, without an amplitude image.
  grid_tof_.intrinsics = DecimatedIntrinsics(tof.intrinsics, std::max(1, cloud_config.decimation));
  grid_tof_.depth_scale_per_m = 1000.0;
  grid_tof_.amplitude_threshold = 0.0;
  cloud_config_.decimation = 1;
  cloud_config_.amplitude_threshold = 0.0;
  cloud_config_.noise_sigma_at_ref_m = 0.0;
  // Verification stages: kd-tree association (the projective window is too narrow for a wide
  // basin), no guess prior, coarse to fine.
  for (double d : config_.stage_max_correspondence_m) {
    IcpConfig c = icp;
    c.association = IcpAssociation::kKdTree;
    c.max_correspondence_m = d;
    c.max_iterations = config_.stage_max_iterations;
    c.min_inlier_fraction = 0.0;   // judged here, at the end
    c.kernel_cutoff_widths = 0.0;  // the tracking's cutoff would narrow the basin
    stages_.emplace_back(c);
  }
}

void LoopClosureDetector::AddKeyframe(int64_t id, double path_m, const PointCloud& cloud) {
  Record r;
  r.id = id;
  r.path_m = path_m;
  const int w = grid_tof_.intrinsics.width_px, h = grid_tof_.intrinsics.height_px;
  r.depth_mm.assign(static_cast<size_t>(w) * h, 0);
  if (cloud.width == w && cloud.height == h && cloud.pixel_index.size() == cloud.size()) {
    for (size_t i = 0; i < cloud.size(); ++i) {
      const double mm = std::round(1000.0 * cloud.points[i].z());
      if (mm > 0 && mm < 65535) r.depth_mm[cloud.pixel_index[i]] = static_cast<uint16_t>(mm);
    }
  }
  const size_t n = cloud.size();
  const size_t k = std::min<size_t>(n, config_.sample_points);
  for (size_t j = 0; j < k; ++j) r.samples.push_back(cloud.points[(j * n) / k]);
  if (!r.samples.empty()) {
    Eigen::Vector3f lo = r.samples.front(), hi = lo;
    for (const Eigen::Vector3f& p : r.samples) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    r.centre = 0.5f * (lo + hi);
    for (const Eigen::Vector3f& p : r.samples)
      r.radius_m = std::max(r.radius_m, (p - r.centre).norm());
  }
  records_[id] = std::move(r);
}

bool LoopClosureDetector::MayOverlap(const Record& r, const Eigen::Isometry3d& T_cur_other) const {
  return !r.samples.empty() &&
         BallMayProjectInto(grid_tof_.intrinsics, grid_tof_.min_range_m, grid_tof_.max_range_m,
                            T_cur_other * r.centre.cast<double>(), r.radius_m);
}

double LoopClosureDetector::Overlap(const std::vector<Eigen::Vector3f>& samples,
                                    const Eigen::Isometry3d& T_cur_other,
                                    const std::vector<float>& z_cur, double tolerance_m) const {
  if (samples.empty()) return 0.0;
  const CameraIntrinsics& k = grid_tof_.intrinsics;
  const Eigen::Isometry3f T = T_cur_other.cast<float>();
  int inside = 0;
  for (const Eigen::Vector3f& p_other : samples) {
    const Eigen::Vector3f p = T * p_other;
    if (!(p.z() > grid_tof_.min_range_m && p.z() < grid_tof_.max_range_m)) continue;
    const int u = static_cast<int>(std::floor(k.fx_px * p.x() / p.z() + k.cx_px + 0.5));
    const int v = static_cast<int>(std::floor(k.fy_px * p.y() / p.z() + k.cy_px + 0.5));
    if (u < 0 || v < 0 || u >= k.width_px || v >= k.height_px) continue;
    const size_t pixel = static_cast<size_t>(v) * k.width_px + u;
    const float z = pixel < z_cur.size() ? z_cur[pixel] : 0.0f;
    if (z > 0 && std::abs(z - p.z()) <= tolerance_m) ++inside;
  }
  return static_cast<double>(inside) / samples.size();
}

std::vector<LoopCandidate> LoopClosureDetector::FindCandidates(
    int64_t id, double path_m, const Eigen::Isometry3d& T_world_base_cur, const PointCloud& cloud,
    const std::map<int64_t, Eigen::Isometry3d>& T_world_base, int64_t first_candidate_id) const {
  std::vector<LoopCandidate> out;
  if (!config_.enabled || cloud.empty()) return out;
  const std::vector<float> z_cur = DepthLookup(cloud);
  std::vector<const Record*> reach;
  std::vector<double> positions;
  for (auto rit = records_.lower_bound(first_candidate_id); rit != records_.end(); ++rit) {
    if (rit->first > id - config_.min_keyframe_separation) break;  // records are in id order
    if (path_m - rit->second.path_m < config_.min_travel_m) continue;
    reach.push_back(&rit->second);
    positions.push_back(rit->second.path_m);
  }
  const std::vector<double> way = Distances(path_m, positions);
  for (size_t k = 0; k < reach.size(); ++k) {
    const Record& r = *reach[k];
    auto it = T_world_base.find(r.id);
    if (it == T_world_base.end()) continue;
    LoopCandidate c;
    c.keyframe_id = r.id;
    c.travelled_m = path_m - r.path_m;
    c.bound_m = std::min(config_.max_search_radius_m,
                         config_.drift_floor_m + config_.drift_m_per_m * way[k]);
    c.bound_rad = config_.drift_floor_rad + config_.drift_rad_per_m * way[k];
    c.T_cand_cur_base_pred = it->second.inverse() * T_world_base_cur;
    const Eigen::Isometry3d T_cur_cand_cam =
        T_cam_base_ * c.T_cand_cur_base_pred.inverse() * T_base_cam_;
    c.overlap =
        MayOverlap(r, T_cur_cand_cam) ? Overlap(r.samples, T_cur_cand_cam, z_cur, c.bound_m) : 0.0;
    if (c.overlap >= config_.min_search_overlap) out.push_back(c);
  }
  std::sort(out.begin(), out.end(),
            [](const LoopCandidate& a, const LoopCandidate& b) { return a.overlap > b.overlap; });
  if (static_cast<int>(out.size()) > config_.max_candidates) out.resize(config_.max_candidates);
  return out;
}

void LoopClosureDetector::AddClosure(int64_t candidate_id, double path_m) {
  auto it = records_.find(candidate_id);
  if (it != records_.end()) closures_.emplace_back(it->second.path_m, path_m);
}

// min(|p - x|, min over closures (a, b) of |p - b| + |a - x|, |p - a| + |b - x|) for every x,
// by two sweeps over the closure ends sorted by position (a lower envelope of V shapes).
std::vector<double> LoopClosureDetector::Distances(double p, const std::vector<double>& to) const {
  std::vector<std::pair<double, double>> ends;  // (position x_k, distance d_k from p to it)
  for (const auto& [a, b] : closures_) {
    ends.emplace_back(a, std::abs(p - b));
    ends.emplace_back(b, std::abs(p - a));
  }
  std::sort(ends.begin(), ends.end());
  std::vector<double> out(to.size());
  for (size_t i = 0; i < to.size(); ++i) out[i] = std::abs(p - to[i]);
  double best = std::numeric_limits<double>::infinity();  // min(d_k - x_k) over x_k <= x
  size_t e = 0;
  for (size_t i = 0; i < to.size(); ++i) {
    for (; e < ends.size() && ends[e].first <= to[i]; ++e)
      best = std::min(best, ends[e].second - ends[e].first);
    out[i] = std::min(out[i], best + to[i]);
  }
  best = std::numeric_limits<double>::infinity();  // min(d_k + x_k) over x_k >= x
  size_t f = ends.size();
  for (size_t i = to.size(); i-- > 0;) {
    for (; f > 0 && ends[f - 1].first >= to[i]; --f)
      best = std::min(best, ends[f - 1].second + ends[f - 1].first);
    out[i] = std::min(out[i], best - to[i]);
  }
  return out;
}

PointCloud LoopClosureDetector::Rebuild(const Record& r) const {
  DepthFrame f;
  f.depth.width = grid_tof_.intrinsics.width_px;
  f.depth.height = grid_tof_.intrinsics.height_px;
  f.depth.data = r.depth_mm;
  return DepthToCloud(f, grid_tof_, cloud_config_);
}

PointCloud LoopClosureDetector::Cloud(int64_t id) const {
  auto it = records_.find(id);
  return it == records_.end() ? PointCloud{} : Rebuild(it->second);
}

LoopVerification LoopClosureDetector::Verify(const LoopCandidate& c,
                                             const PointCloud& cloud) const {
  LoopVerification v;
  v.keyframe_id = c.keyframe_id;
  auto it = records_.find(c.keyframe_id);
  if (it == records_.end()) {
    v.reason = "unknown_keyframe";
    return v;
  }
  const PointCloud target_cloud = Rebuild(it->second);
  const IcpTarget target = stages_.front().PrepareTarget(target_cloud);
  // Several starts (yaw offsets about the current base's z axis), each coarse to fine; the one
  // with the most inliers (then the lowest RMSE) wins.
  bool have = false;
  for (int k = -config_.yaw_steps; k <= config_.yaw_steps; ++k) {
    const Eigen::Isometry3d guess_base =
        c.T_cand_cur_base_pred * YawAboutBase(k * config_.yaw_step_deg * M_PI / 180.0);
    Eigen::Isometry3d T = T_cam_base_ * guess_base * T_base_cam_;
    IcpResult r;
    for (const IcpRegistration& stage : stages_) {
      r = stage.Align(cloud, target, T);
      if (!r.converged) break;
      T = r.T_target_source;
    }
    ++v.starts;
    if (!r.converged) continue;
    const double inl = r.inlier_fraction();
    if (!have || inl > v.inlier_fraction + 1e-9 ||
        (std::abs(inl - v.inlier_fraction) <= 1e-9 && r.rmse_m < v.rmse_m)) {
      have = true;
      v.icp = r;
      v.inlier_fraction = inl;
      v.rmse_m = r.rmse_m;
    }
  }
  if (!have) {
    v.reason = "icp_not_converged";
    return v;
  }
  v.T_cand_cur_base = T_base_cam_ * v.icp.T_target_source * T_cam_base_;
  v.min_eigenvalue = v.icp.hessian_eigenvalues.minCoeff();
  for (int i = 0; i < 6; ++i)
    v.constrained_directions += v.icp.hessian_eigenvalues(i) >= config_.min_hessian_eigenvalue;
  const Eigen::Isometry3d dev = c.T_cand_cur_base_pred.inverse() * v.T_cand_cur_base;
  v.deviation_m = TranslationNorm(dev);
  v.deviation_rad = RotationAngle(dev);
  const double overlap_cur = Overlap(it->second.samples, v.icp.T_target_source.inverse(),
                                     DepthLookup(cloud), config_.overlap_tolerance_m);
  std::vector<Eigen::Vector3f> cur_samples;
  const size_t n = cloud.size(), k = std::min<size_t>(n, config_.sample_points);
  for (size_t j = 0; j < k; ++j) cur_samples.push_back(cloud.points[(j * n) / k]);
  const double overlap_cand = Overlap(cur_samples, v.icp.T_target_source, DepthLookup(target_cloud),
                                      config_.overlap_tolerance_m);
  v.overlap = std::min(overlap_cur, overlap_cand);
  if (v.overlap < config_.min_overlap)
    v.reason = "overlap";
  else if (v.inlier_fraction < config_.min_inlier_fraction)
    v.reason = "inlier_fraction";
  else if (v.rmse_m > config_.max_rmse_m)
    v.reason = "rmse";
  else if (v.constrained_directions < config_.min_constrained_directions)
    v.reason = "degenerate";
  else if (v.deviation_m > config_.max_prediction_bounds * c.bound_m ||
           v.deviation_rad > config_.max_prediction_bounds * c.bound_rad)
    v.reason = "inconsistent_with_prediction";
  else {
    v.accepted = true;
    v.reason = "accepted";
  }
  return v;
}

size_t LoopClosureDetector::MemoryBytes() const {
  size_t bytes = 0;
  for (const auto& [id, r] : records_) {
    bytes += sizeof(Record) + r.depth_mm.capacity() * sizeof(uint16_t) +
             r.samples.capacity() * sizeof(Eigen::Vector3f);
  }
  return bytes;
}

}  // namespace tofslam::frontend
