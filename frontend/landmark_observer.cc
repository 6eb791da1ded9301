#include "frontend/landmark_observer.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "frontend/depth_to_cloud.h"
#include "sensors/covariance.h"
#include "sensors/geometry.h"

namespace tofslam::frontend {

namespace {

double SampleBilinear(int w, int h, const uint8_t* g, double x, double y) {
  x = std::clamp(x, 0.0, w - 1.0);
  y = std::clamp(y, 0.0, h - 1.0);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
  const double ax = x - x0, ay = y - y0;
  return (1 - ay) * ((1 - ax) * g[y0 * w + x0] + ax * g[y0 * w + x1]) +
         ay * ((1 - ax) * g[y1 * w + x0] + ax * g[y1 * w + x1]);
}

}  // namespace

std::string LandmarkObserverConfig::Validate() const {
  if (!(max_rgb_depth_dt_s >= 0)) return "max_rgb_depth_dt_s must be >= 0";
  if (!(min_side_rgb_px >= 0) || !(min_side_amplitude_px >= 0)) return "min sides must be >= 0";
  if (!(border_margin_px >= 0)) return "border_margin_px must be >= 0";
  if (!(max_blur_sigma_px > 0)) return "max_blur_sigma_px must be positive";
  std::string e = covariance.Validate();
  if (!e.empty()) return "covariance: " + e;
  e = refine.Validate();
  if (!e.empty()) return "refine: " + e;
  return "";
}

std::map<std::string, size_t> ToJsonCounts(const LandmarkObserverStats& s) {
  std::map<std::string, size_t> m;
  m["calls"] = s.calls;
  m["amplitude_images"] = s.amplitude_images;
  m["rgb_images"] = s.rgb_images;
  m["rgb_without_depth_partner"] = s.rgb_without_depth_partner;
  m["rgb_without_predicted_tag"] = s.rgb_without_predicted_tag;
  m["detections"] = s.detections;
  m["accepted"] = s.accepted;
  m["accepted_rgb"] = s.accepted_rgb;
  m["accepted_amplitude"] = s.accepted_amplitude;
  m["depth_refined"] = s.depth_refined;
  for (const auto& [reason, count] : s.rejected) m["rejected_" + reason] = count;
  return m;
}

double EstimateEdgeBlurPx(int w, int h, const uint8_t* g, const TagDetection& det) {
  // Profiles across the outer edge of the black border, at 5 places on each side. The white
  // border outside and the black border inside are each one cell (1/8 of the side) wide.
  const double cell = 0.125 * det.MinSidePx();
  const double reach = std::clamp(0.8 * cell, 1.5, 6.0);
  const double step = 0.25;
  std::vector<double> sigmas;
  for (int e = 0; e < 4; ++e) {
    const Eigen::Vector2d a = det.corners_px[e], b = det.corners_px[(e + 1) % 4];
    const Eigen::Vector2d along = (b - a).normalized();
    Eigen::Vector2d normal(-along.y(), along.x());
    if (normal.dot(a - det.center_px) < 0) normal = -normal;  // outward
    for (int k = 1; k <= 5; ++k) {
      const Eigen::Vector2d p = a + (b - a) * (k / 6.0);
      std::vector<double> prof;
      for (double s = -reach; s <= reach + 1e-9; s += step) {
        const Eigen::Vector2d q = p + s * normal;
        prof.push_back(SampleBilinear(w, h, g, q.x(), q.y()));
      }
      const double contrast = prof.back() - prof.front();  // white outside minus black inside
      if (contrast < 20.0) continue;
      double max_grad = 0.0;
      for (size_t i = 0; i + 1 < prof.size(); ++i) {
        max_grad = std::max(max_grad, (prof[i + 1] - prof[i]) / step);
      }
      if (max_grad <= 0) continue;
      // A step of height C blurred by a Gaussian of sigma has a maximum slope C / (sigma
      // sqrt(2pi)).
      sigmas.push_back(contrast / (max_grad * std::sqrt(2.0 * M_PI)));
    }
  }
  if (sigmas.empty()) return 1e9;  // no usable edge at all: as good as blurred
  std::nth_element(sigmas.begin(), sigmas.begin() + sigmas.size() / 2, sigmas.end());
  return sigmas[sigmas.size() / 2];
}

LandmarkObserver::LandmarkObserver(const RunConfig& run, const LandmarkMap& map,
                                   const TagDetectorConfig& tags,
                                   const LandmarkObserverConfig& config)
    : run_(run), map_(map), config_(config) {
  const std::string err = config.Validate();
  if (!err.empty()) throw std::invalid_argument("LandmarkObserverConfig: " + err);
  TagDetectorConfig tc = tags;
  if (!map.family.empty()) tc.family = map.family;  // the map says what is on the walls
  if (IsSupportedTagFamily(tc.family)) detector_ = std::make_unique<AprilTagDetector>(tc);
}

LandmarkObserver::~LandmarkObserver() = default;

bool LandmarkObserver::Gate(const TagDetection& d, int width, int height, bool is_rgb,
                            const uint8_t* gray) {
  const TagDetectorConfig& tc = detector_->config();
  const Landmark* lm = map_.Find(d.id);
  if (lm == nullptr) {
    Reject("unknown_id");
    return false;
  }
  const double m = config_.border_margin_px;
  for (const auto& c : d.corners_px) {
    if (c.x() < m - 0.5 || c.y() < m - 0.5 || c.x() > width - 0.5 - m || c.y() > height - 0.5 - m) {
      Reject("partly_out_of_view");
      return false;
    }
  }
  if (d.MinSidePx() < (is_rgb ? config_.min_side_rgb_px : config_.min_side_amplitude_px)) {
    Reject("too_small");
    return false;
  }
  if (d.decision_margin < tc.min_decision_margin) {
    Reject("low_margin");
    return false;
  }
  if (is_rgb && gray != nullptr &&
      EstimateEdgeBlurPx(width, height, gray, d) > config_.max_blur_sigma_px) {
    Reject("blurred");
    return false;
  }
  return true;
}

std::vector<LandmarkObservation> LandmarkObserver::Observe(
    const DepthFrame& depth, const PointCloud* cloud_cam, const ColorImage* rgb,
    const Eigen::Isometry3d& T_camdepth_camrgbstamp, const PixelRegion* rgb_region) {
  ++stats_.calls;
  std::vector<LandmarkObservation> out;
  if (!detector_) {
    Reject("unknown_family");
    return out;
  }
  PointCloud own_cloud;
  const bool have_depth = !depth.depth.empty();
  if ((cloud_cam == nullptr || cloud_cam->empty()) && have_depth) {
    DepthToCloudConfig dc;
    dc.compute_normals = false;
    own_cloud = DepthToCloud(depth, run_.tof, dc);
    cloud_cam = &own_cloud;
  }
  struct Obs {
    LandmarkObservation o;
    double trace;
  };
  std::map<int, Obs> best;  // one observation per tag id (the most certain one)
  auto add = [&](int id, const RefinedTagPose& r, const char* source) {
    LandmarkObservation o;
    o.tag_id = id;
    o.T_cam_tag = r.T_cam_tag;
    o.information = RegularizedInverse(r.covariance);
    o.source = source;
    const double tr = r.covariance.trace();
    auto it = best.find(id);
    if (it != best.end()) {
      Reject("duplicate_id");
      if (it->second.trace <= tr) return;
    }
    best[id] = {o, tr};
  };
  // A gated detection in an image with intrinsics k (T_img_cam: ToF camera to that image's
  // frame): pose from the corners, its covariance, refined with the depth points.
  auto pose_and_refine = [&](const TagDetection& d, const CameraIntrinsics& k,
                             const Eigen::Isometry3d& T_img_cam, RefinedTagPose* r) {
    const double size = map_.Find(d.id)->size_m;
    const TagPoseEstimate pe = EstimateTagPose(d, k, size);
    if (!pe.ok || pe.object_space_error > config_.max_object_space_error) {
      Reject("pose_failed");
      return false;
    }
    const Matrix6d P = ImageTagCovariance(pe.T_cam_tag, size, k.fx_px, config_.covariance);
    *r = RefineTagPoseWithDepth(pe.T_cam_tag, P, d, k, T_img_cam, cloud_cam, config_.refine);
    if (r->depth_refined) ++stats_.depth_refined;
    return true;
  };

  // ToF amplitude image: detections are already in the ToF frame.
  if (config_.use_amplitude && !depth.amplitude.empty()) {
    ++stats_.amplitude_images;
    const auto dets = detector_->Detect(depth.amplitude);
    stats_.detections += dets.size();
    const CameraIntrinsics& k = run_.tof.intrinsics;
    for (const auto& d : dets) {
      if (!Gate(d, depth.amplitude.width, depth.amplitude.height, false, nullptr)) continue;
      RefinedTagPose r;
      if (!pose_and_refine(d, k, Eigen::Isometry3d::Identity(), &r)) continue;
      ++stats_.accepted_amplitude;
      add(d.id, r, "amplitude");
    }
  }

  // Colour image: needs a depth partner close in time (the detection is brought into the ToF
  // frame and refined with the depth points).
  if (config_.use_rgb && rgb != nullptr && rgb_region != nullptr && rgb_region->empty()) {
    ++stats_.rgb_without_predicted_tag;
  } else if (config_.use_rgb && rgb != nullptr && run_.has_rgb && !rgb->image.empty() &&
             rgb->image.data.size() ==
                 static_cast<size_t>(rgb->image.width) * rgb->image.height * 3) {
    ++stats_.rgb_images;
    cv::Mat m(rgb->image.height, rgb->image.width, CV_8UC3,
              const_cast<uint8_t*>(rgb->image.data.data()));
    cv::Mat gray;
    cv::cvtColor(m, gray, cv::COLOR_RGB2GRAY);
    const PixelRegion r = rgb_region ? *rgb_region : PixelRegion{0, 0, gray.cols, gray.rows};
    const auto dets = detector_->DetectGrayRegion(gray.cols, gray.rows, gray.ptr<uint8_t>(), r.x0,
                                                  r.y0, r.width(), r.height());
    stats_.detections += dets.size();
    const bool partner =
        have_depth && std::abs(rgb->stamp - depth.stamp) <= config_.max_rgb_depth_dt_s;
    if (!partner) {
      ++stats_.rgb_without_depth_partner;
      for (size_t i = 0; i < dets.size(); ++i) Reject("no_depth_partner");
    } else {
      const CameraIntrinsics& k = run_.rgb.intrinsics;
      const Eigen::Isometry3d T_img_cam = (T_camdepth_camrgbstamp * run_.T_cam_rgb).inverse();
      for (const auto& d : dets) {
        if (!Gate(d, gray.cols, gray.rows, true, gray.ptr<uint8_t>())) continue;
        RefinedTagPose r;
        if (!pose_and_refine(d, k, T_img_cam, &r)) continue;
        ++stats_.accepted_rgb;
        add(d.id, r, "rgb");
      }
    }
  }
  for (auto& [id, ob] : best) out.push_back(ob.o);
  stats_.accepted += out.size();
  return out;
}

}  // namespace tofslam::frontend
