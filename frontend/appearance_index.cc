#include "frontend/appearance_index.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "frontend/descriptor_hash.h"

namespace tofslam::frontend {

std::string AppearanceConfig::Validate() const {
  std::ostringstream e;
  if (image_width_px < 64 || image_width_px > 4096)
    e << "image_width_px: must be in [64, 4096]";
  else if (!(index_spacing_m >= 0 && std::isfinite(index_spacing_m)))
    e << "index_spacing_m: must be >= 0";
  else if (max_features < 10 || max_features > 10000)
    e << "max_features: must be in [10, 10000]";
  else if (!(max_ratio > 0 && max_ratio <= 1))
    e << "max_ratio: must be in (0, 1]";
  else if (!(lift_radius_px > 0 && lift_radius_px <= 50))
    e << "lift_radius_px: must be in (0, 50]";
  else if (min_pnp_inliers < 4)
    e << "min_pnp_inliers: must be >= 4";
  else if (min_matches < min_pnp_inliers)
    e << "min_matches: must be >= min_pnp_inliers";
  else if (!(pnp_reprojection_px > 0 && pnp_reprojection_px <= 50))
    e << "pnp_reprojection_px: must be in (0, 50]";
  else if (max_candidates < 1 || max_candidates > 100)
    e << "max_candidates: must be in [1, 100]";
  else if (shortlist_size < 0 || shortlist_size > 10000)
    e << "shortlist_size: must be in [0, 10000]";
  else if (shortlist_max_distance_bits < 0 || shortlist_max_distance_bits > 256)
    e << "shortlist_max_distance_bits: must be in [0, 256]";
  else if (!(bound_m > 0 && std::isfinite(bound_m)))
    e << "bound_m: must be > 0";
  else if (!(bound_rad > 0 && bound_rad <= M_PI))
    e << "bound_rad: must be in (0, pi]";
  return e.str();
}

namespace {

// Grey image shrunk to at most `width_px`, its scale, and the camera matrix and distortion of it.
struct ShrunkImage {
  cv::Mat grey;
  cv::Mat K, dist;
};

ShrunkImage Shrink(const ColorImage& rgb, const CameraIntrinsics& k, int width_px) {
  ShrunkImage s;
  const ImageRgb8& im = rgb.image;
  if (im.width <= 0 || im.height <= 0 ||
      im.data.size() < static_cast<size_t>(im.width) * im.height * 3) {
    return s;  // no image: no features
  }
  const cv::Mat view(im.height, im.width, CV_8UC3, const_cast<uint8_t*>(im.data.data()));
  cv::Mat grey;
  cv::cvtColor(view, grey, cv::COLOR_RGB2GRAY);
  const double f = im.width > width_px ? static_cast<double>(width_px) / im.width : 1.0;
  if (f < 1.0) {
    cv::resize(grey, s.grey, cv::Size(), f, f, cv::INTER_AREA);
  } else {
    s.grey = grey;
  }
  // Pixel centres: x_shrunk + 0.5 = f (x + 0.5).
  s.K = (cv::Mat_<double>(3, 3) << k.fx_px * f, 0, (k.cx_px + 0.5) * f - 0.5, 0, k.fy_px * f,
         (k.cy_px + 0.5) * f - 0.5, 0, 0, 1);
  s.dist = cv::Mat(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) s.dist.at<double>(i) = k.distortion[i];
  return s;
}

// The cloud's points (ToF camera frame) projected into the shrunk image through T_rgb_cam: per
// pixel the index of the nearest point in depth (-1: none), and every point's image position.
struct ProjectedCloud {
  std::vector<int> nearest;  // w x h
  std::vector<cv::Point2f> uv;
  std::vector<int> index;  // into the cloud, per uv
  int w = 0, h = 0;
};

ProjectedCloud Project(const PointCloud& cloud_cam, const Eigen::Isometry3d& T_rgb_cam,
                       const ShrunkImage& s) {
  ProjectedCloud pc;
  pc.w = s.grey.cols;
  pc.h = s.grey.rows;
  pc.nearest.assign(static_cast<size_t>(pc.w) * pc.h, -1);
  std::vector<cv::Point3f> in_rgb;
  for (size_t i = 0; i < cloud_cam.size(); ++i) {
    const Eigen::Vector3d p = T_rgb_cam * cloud_cam.points[i].cast<double>();
    if (!(p.z() > 0.05) || !p.allFinite()) continue;  // behind the camera, or not a point
    in_rgb.emplace_back(p.x(), p.y(), p.z());
    pc.index.push_back(static_cast<int>(i));
  }
  if (in_rgb.empty()) return pc;
  cv::projectPoints(in_rgb, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), s.K, s.dist, pc.uv);
  for (size_t j = 0; j < pc.uv.size(); ++j) {
    const int u = static_cast<int>(std::lround(pc.uv[j].x));
    const int v = static_cast<int>(std::lround(pc.uv[j].y));
    if (u < 0 || v < 0 || u >= pc.w || v >= pc.h) continue;
    int& cell = pc.nearest[static_cast<size_t>(v) * pc.w + u];
    if (cell < 0 || in_rgb[j].z < in_rgb[cell].z) cell = static_cast<int>(j);
  }
  return pc;
}

// The cloud index of the projected point nearest to q within radius_px, or -1.
int NearestProjected(const ProjectedCloud& pc, const cv::Point2f& q, double radius_px) {
  const int rad = static_cast<int>(std::ceil(radius_px));
  const int u0 = static_cast<int>(std::lround(q.x)), v0 = static_cast<int>(std::lround(q.y));
  int best = -1;
  double best_d2 = radius_px * radius_px;
  for (int v = std::max(0, v0 - rad); v <= std::min(pc.h - 1, v0 + rad); ++v) {
    for (int u = std::max(0, u0 - rad); u <= std::min(pc.w - 1, u0 + rad); ++u) {
      const int j = pc.nearest[static_cast<size_t>(v) * pc.w + u];
      if (j < 0) continue;
      const double du = pc.uv[j].x - q.x, dv = pc.uv[j].y - q.y;
      if (du * du + dv * dv <= best_d2) {
        best_d2 = du * du + dv * dv;
        best = j;
      }
    }
  }
  return best < 0 ? -1 : pc.index[best];
}

Eigen::Isometry3d PoseOf(const cv::Vec3d& rvec, const cv::Vec3d& tvec) {
  cv::Matx33d R;
  cv::Rodrigues(rvec, R);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) T.linear()(a, b) = R(a, b);
    T.translation()(a) = tvec[a];
  }
  return T;
}

}  // namespace

struct AppearanceIndex::Impl {
  struct Record {
    cv::Mat descriptors;                  // of the keypoints with a 3D point, one row each
    std::vector<cv::Point3f> points_cam;  // ToF camera frame at the depth stamp
  };
  cv::Ptr<cv::ORB> orb;
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d T_cam_rgb;
  std::map<int64_t, Record> records;
  DescriptorHash hash;  // every record's descriptors, for the shortlist

  // The records before `before_id` worth matching with `desc`: all of them, or the
  // shortlist_size with the most votes (ties: the older), in id order.
  std::vector<const std::pair<const int64_t, Record>*> Shortlist(const cv::Mat& desc,
                                                                 int64_t before_id,
                                                                 const AppearanceConfig& c) const;

  void Detect(const cv::Mat& grey, std::vector<cv::KeyPoint>* kps, cv::Mat* desc) const {
    orb->detectAndCompute(grey, cv::noArray(), *kps, *desc);
  }
};

std::vector<const std::pair<const int64_t, AppearanceIndex::Impl::Record>*>
AppearanceIndex::Impl::Shortlist(const cv::Mat& desc, int64_t before_id,
                                 const AppearanceConfig& c) const {
  std::vector<const std::pair<const int64_t, Record>*> out;
  const auto end = records.lower_bound(before_id);
  const size_t eligible = static_cast<size_t>(std::distance(records.begin(), end));
  if (c.shortlist_size == 0 || eligible <= static_cast<size_t>(c.shortlist_size)) {
    for (auto it = records.begin(); it != end; ++it) out.push_back(&*it);
    return out;
  }
  std::vector<std::pair<int, int64_t>> ranked;  // (-votes, id)
  for (const auto& [id, n] : hash.Votes(desc, before_id, c.shortlist_max_distance_bits))
    ranked.emplace_back(-n, id);
  std::sort(ranked.begin(), ranked.end());
  if (ranked.size() > static_cast<size_t>(c.shortlist_size)) ranked.resize(c.shortlist_size);
  std::vector<int64_t> ids;
  for (const auto& [v, id] : ranked) ids.push_back(id);
  std::sort(ids.begin(), ids.end());
  for (int64_t id : ids) out.push_back(&*records.find(id));
  return out;
}

AppearanceIndex::AppearanceIndex(const AppearanceConfig& config, const ColorCameraParameters& rgb,
                                 const Eigen::Isometry3d& T_cam_rgb)
    : config_(config), impl_(std::make_unique<Impl>()) {
  impl_->orb = cv::ORB::create(config.max_features, 1.2f, 8, 31, 0, 2, cv::ORB::HARRIS_SCORE, 31,
                               config.fast_threshold);
  impl_->intrinsics = rgb.intrinsics;
  impl_->T_cam_rgb = T_cam_rgb;
}

AppearanceIndex::~AppearanceIndex() = default;

// Each keypoint takes the cloud point whose projection is nearest to it (within lift_radius_px).
void AppearanceIndex::AddKeyframe(int64_t id, const ColorImage& rgb, const PointCloud& cloud_cam,
                                  const Eigen::Isometry3d& T_camdepth_camrgb) {
  const ShrunkImage s = Shrink(rgb, impl_->intrinsics, config_.image_width_px);
  std::vector<cv::KeyPoint> kps;
  cv::Mat desc;
  Impl::Record r;
  if (s.grey.empty()) {
    impl_->records[id] = std::move(r);
    return;
  }
  impl_->Detect(s.grey, &kps, &desc);
  const ProjectedCloud pc = Project(cloud_cam, (T_camdepth_camrgb * impl_->T_cam_rgb).inverse(), s);
  for (size_t k = 0; k < kps.size() && !pc.uv.empty(); ++k) {
    const int i = NearestProjected(pc, kps[k].pt, config_.lift_radius_px);
    if (i < 0) continue;
    const Eigen::Vector3f& p = cloud_cam.points[i];
    r.points_cam.emplace_back(p.x(), p.y(), p.z());
    r.descriptors.push_back(desc.row(static_cast<int>(k)));
  }
  impl_->hash.Add(id, r.descriptors);
  impl_->records[id] = std::move(r);
}

std::vector<AppearanceMatch> AppearanceIndex::Query(
    const ColorImage& rgb, int64_t before_id, const Eigen::Isometry3d& T_camdepth_camrgb) const {
  std::vector<AppearanceMatch> out;
  const ShrunkImage s = Shrink(rgb, impl_->intrinsics, config_.image_width_px);
  std::vector<cv::KeyPoint> kps;
  cv::Mat desc;
  if (!s.grey.empty()) impl_->Detect(s.grey, &kps, &desc);
  if (kps.size() < 2) return out;
  cv::BFMatcher matcher(cv::NORM_HAMMING);
  for (const auto* it : impl_->Shortlist(desc, before_id, config_)) {
    const Impl::Record& r = it->second;
    if (r.descriptors.rows < config_.min_matches) continue;
    std::vector<std::vector<cv::DMatch>> knn;
    matcher.knnMatch(r.descriptors, desc, knn, 2);
    std::vector<cv::Point3f> object;
    std::vector<cv::Point2f> image;
    for (const auto& m : knn) {
      if (m.size() == 2 && m[0].distance < config_.max_ratio * m[1].distance) {
        object.push_back(r.points_cam[m[0].queryIdx]);
        image.push_back(kps[m[0].trainIdx].pt);
      }
    }
    if (static_cast<int>(object.size()) < config_.min_matches) continue;
    cv::Vec3d rvec, tvec;
    std::vector<int> inliers;
    if (!cv::solvePnPRansac(object, image, s.K, s.dist, rvec, tvec, false, 200,
                            static_cast<float>(config_.pnp_reprojection_px), 0.999, inliers,
                            cv::SOLVEPNP_ITERATIVE) ||
        static_cast<int>(inliers.size()) < config_.min_pnp_inliers) {
      continue;
    }
    const Eigen::Isometry3d T_currgb_candcam = PoseOf(rvec, tvec);
    AppearanceMatch m;
    m.keyframe_id = it->first;
    m.matches = static_cast<int>(object.size());
    m.inliers = static_cast<int>(inliers.size());
    m.T_cand_cur_cam = (T_camdepth_camrgb * impl_->T_cam_rgb * T_currgb_candcam).inverse();
    out.push_back(m);
  }
  std::sort(out.begin(), out.end(), [](const AppearanceMatch& a, const AppearanceMatch& b) {
    return a.inliers > b.inliers;
  });
  if (static_cast<int>(out.size()) > config_.max_candidates) out.resize(config_.max_candidates);
  return out;
}

size_t AppearanceIndex::size() const { return impl_->records.size(); }

size_t AppearanceIndex::MemoryBytes() const {
  size_t bytes = impl_->hash.MemoryBytes();
  for (const auto& [id, r] : impl_->records) {
    bytes += sizeof(Impl::Record) + r.descriptors.total() * r.descriptors.elemSize() +
             r.points_cam.capacity() * sizeof(cv::Point3f);
  }
  return bytes;
}

}  // namespace tofslam::frontend
