#include "frontend/apriltag_detector.h"

#include <apriltag/apriltag.h>
#include <apriltag/apriltag_pose.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>

#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "frontend/camera_projection.h"
#include "sensors/geometry.h"

namespace tofslam::frontend {

namespace {

struct FamilyEntry {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};
const FamilyEntry kFamilies[] = {
    {"tag36h11", tag36h11_create, tag36h11_destroy},
    {"tag36h10", tag36h10_create, tag36h10_destroy},
    {"tag25h9", tag25h9_create, tag25h9_destroy},
    {"tag16h5", tag16h5_create, tag16h5_destroy},
    {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
    {"tagCircle49h12", tagCircle49h12_create, tagCircle49h12_destroy},
    {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
    {"tagStandard52h13", tagStandard52h13_create, tagStandard52h13_destroy},
};
const FamilyEntry* FindFamily(const std::string& name) {
  for (const auto& f : kFamilies) {
    if (name == f.name) return &f;
  }
  return nullptr;
}

// The ideal-tag corner coordinates of the library ((-1,1), (1,1), (1,-1), (-1,-1)).
constexpr double kIdealCorner[4][2] = {{-1, 1}, {1, 1}, {1, -1}, {-1, -1}};

// matd_* is not exported by Debian's libapriltag: a matd_t is one malloc block (header + data),
// freed with free(). See TOOLCHAIN.md.
matd_t* NewMatd(int rows, int cols) {
  auto* m = static_cast<matd_t*>(std::calloc(1, sizeof(matd_t) + sizeof(double) * rows * cols));
  m->nrows = rows;
  m->ncols = cols;
  return m;
}

// Homography mapping the ideal tag (+-1) to the given pixel corners (DLT on 4 points).
Eigen::Matrix3d HomographyFromCorners(const std::array<Eigen::Vector2d, 4>& px) {
  Eigen::Matrix<double, 8, 9> A = Eigen::Matrix<double, 8, 9>::Zero();
  for (int i = 0; i < 4; ++i) {
    const double X = kIdealCorner[i][0], Y = kIdealCorner[i][1];
    const double u = px[i].x(), v = px[i].y();
    A.row(2 * i) << X, Y, 1, 0, 0, 0, -u * X, -u * Y, -u;
    A.row(2 * i + 1) << 0, 0, 0, X, Y, 1, -v * X, -v * Y, -v;
  }
  Eigen::JacobiSVD<Eigen::Matrix<double, 8, 9>> svd(A, Eigen::ComputeFullV);
  const Eigen::Matrix<double, 9, 1> h = svd.matrixV().col(8);
  Eigen::Matrix3d H;
  H << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  return H / H(2, 2);
}

// libapriltag's own contrast floor (quad_thresh_params.min_white_black_diff).
constexpr int kLibraryContrastFloor = 5;

// The contrast floor for this image: the configured one, or an eighth of the image's bright end
// (its 99th-percentile grey level, from every 4th pixel of every 4th row) when that is less, but
// not under the library's. A tag's white is no brighter than the image's bright end and its black
// is near 0, so an underexposed image keeps the tags that a fixed floor would lose.
int ContrastFloor(const image_u8_t& im, int configured) {
  if (configured <= kLibraryContrastFloor) return configured;
  std::array<int, 256> histogram{};
  int n = 0;
  for (int y = 0; y < im.height; y += 4) {
    const uint8_t* row = im.buf + static_cast<size_t>(y) * im.stride;
    for (int x = 0; x < im.width; x += 4, ++n) ++histogram[row[x]];
  }
  const int rank = static_cast<int>(0.99 * (n - 1));
  int bright = 255;
  for (int g = 0, seen = 0; g < 256; ++g) {
    seen += histogram[g];
    if (seen > rank) {
      bright = g;
      break;
    }
  }
  return std::min(configured, std::max(kLibraryContrastFloor, bright / 8));
}

}  // namespace

std::string TagDetectorConfig::Validate() const {
  if (!FindFamily(family)) return "tag family '" + family + "' is not supported by libapriltag";
  if (!(decimate >= 1.0)) return "decimate must be >= 1";
  if (!(sigma_px >= 0.0)) return "sigma_px must be >= 0";
  if (threads < 1) return "threads must be >= 1";
  if (min_white_black_diff < 0 || min_white_black_diff > 255) {
    return "min_white_black_diff must be in 0..255 grey levels";
  }
  if (max_hamming < 0 || max_hamming > 2) return "max_hamming must be 0, 1 or 2";
  if (amplitude_upsample < 1 || amplitude_upsample > 16) return "amplitude_upsample in 1..16";
  if (!(amplitude_low_percentile >= 0 && amplitude_low_percentile < amplitude_high_percentile &&
        amplitude_high_percentile <= 100)) {
    return "amplitude percentiles must satisfy 0 <= low < high <= 100";
  }
  return "";
}

double TagDetection::MinSidePx() const {
  double m = 1e300;
  for (int i = 0; i < 4; ++i) m = std::min(m, (corners_px[(i + 1) % 4] - corners_px[i]).norm());
  return m;
}

bool IsSupportedTagFamily(const std::string& name) { return FindFamily(name) != nullptr; }

struct AprilTagDetector::Impl {
  const FamilyEntry* entry = nullptr;
  apriltag_family_t* family = nullptr;
  apriltag_detector_t* td = nullptr;
};

AprilTagDetector::AprilTagDetector(const TagDetectorConfig& config)
    : config_(config), impl_(std::make_unique<Impl>()) {
  const std::string err = config.Validate();
  if (!err.empty()) throw std::invalid_argument("TagDetectorConfig: " + err);
  impl_->entry = FindFamily(config.family);
  impl_->family = impl_->entry->create();
  impl_->td = apriltag_detector_create();
  apriltag_detector_add_family_bits(impl_->td, impl_->family, config.max_hamming);
  impl_->td->quad_decimate = static_cast<float>(config.decimate);
  impl_->td->quad_sigma = static_cast<float>(config.sigma_px);
  impl_->td->refine_edges = config.refine_edges;
  impl_->td->decode_sharpening = config.decode_sharpening;
  impl_->td->nthreads = config.threads;
}

AprilTagDetector::~AprilTagDetector() {
  if (impl_ && impl_->td) apriltag_detector_destroy(impl_->td);
  if (impl_ && impl_->family) impl_->entry->destroy(impl_->family);
}

std::vector<TagDetection> AprilTagDetector::DetectGray(int width, int height,
                                                       const uint8_t* data) const {
  return DetectGrayRegion(width, height, data, 0, 0, width, height);
}

std::vector<TagDetection> AprilTagDetector::DetectGrayRegion(int width, int height,
                                                             const uint8_t* data, int x0, int y0,
                                                             int region_width,
                                                             int region_height) const {
  std::vector<TagDetection> out;
  if (width <= 0 || height <= 0 || data == nullptr) return out;
  const int x1 = std::min(width, x0 + region_width), y1 = std::min(height, y0 + region_height);
  // The region starts on the grid of the library's threshold tiles (4 decimated pixels), so
  // that inside it the decimated pixels and tiles are those of the whole image: a tag away from
  // the region's border is found exactly as in the whole image.
  const int align = 8 * std::max(1, static_cast<int>(std::ceil(config_.decimate)));
  x0 = std::max(0, x0) / align * align;
  y0 = std::max(0, y0) / align * align;
  if (x1 - x0 < 8 || y1 - y0 < 8) return out;
  // The region as an image of its own (the library follows the stride); it only reads the
  // buffer, through a non-const pointer.
  image_u8_t im{x1 - x0, y1 - y0, width,
                const_cast<uint8_t*>(data) + static_cast<size_t>(y0) * width + x0};
  impl_->td->qtp.min_white_black_diff = ContrastFloor(im, config_.min_white_black_diff);
  zarray_t* dets = apriltag_detector_detect(impl_->td, &im);
  for (int i = 0; i < zarray_size(dets); ++i) {
    apriltag_detection_t* det = nullptr;
    zarray_get(dets, i, &det);
    // libapriltag puts pixel centres at +0.5 (pixel i spans [i, i+1]); tofslam and OpenCV put
    // them at integers (cx = 319.5 for 640 px), so shift by -0.5 (measured on rendered tags:
    // the library's corners are +0.49 px off without this).
    TagDetection d;
    d.id = det->id;
    d.hamming = det->hamming;
    d.decision_margin = det->decision_margin;
    d.center_px = {det->c[0] - 0.5 + x0, det->c[1] - 0.5 + y0};
    for (int k = 0; k < 4; ++k)
      d.corners_px[k] = {det->p[k][0] - 0.5 + x0, det->p[k][1] - 0.5 + y0};
    Eigen::Matrix3d H;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) H(r, c) = det->H->data[r * 3 + c];
    }
    Eigen::Matrix3d shift = Eigen::Matrix3d::Identity();
    shift(0, 2) = x0 - 0.5;
    shift(1, 2) = y0 - 0.5;
    d.H = shift * H;
    out.push_back(d);
  }
  apriltag_detections_destroy(dets);
  return out;
}

std::vector<TagDetection> AprilTagDetector::Detect(const ImageRgb8& rgb) const {
  if (rgb.empty() || rgb.data.size() != static_cast<size_t>(rgb.width) * rgb.height * 3) return {};
  cv::Mat m(rgb.height, rgb.width, CV_8UC3, const_cast<uint8_t*>(rgb.data.data()));
  cv::Mat gray;
  cv::cvtColor(m, gray, cv::COLOR_RGB2GRAY);
  return DetectGray(gray.cols, gray.rows, gray.ptr<uint8_t>());
}

std::vector<uint8_t> AmplitudeToGray8(const ImageU16& amplitude, double low_percentile,
                                      double high_percentile) {
  std::vector<uint8_t> out(amplitude.data.size(), 0);
  if (amplitude.data.empty()) return out;
  // The two order statistics by selection, not a full sort: the same values.
  std::vector<uint16_t> values = amplitude.data;
  auto at = [&](double pct) {
    const size_t i = std::min(static_cast<size_t>(std::lround(pct / 100.0 * (values.size() - 1))),
                              values.size() - 1);
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(i), values.end());
    return static_cast<double>(values[i]);
  };
  const double lo = at(low_percentile);
  const double hi = std::max(at(high_percentile), lo + 1.0);
  for (size_t i = 0; i < out.size(); ++i) {
    const double v = (amplitude.data[i] - lo) / (hi - lo) * 255.0;
    out[i] = static_cast<uint8_t>(std::lround(std::clamp(v, 0.0, 255.0)));
  }
  return out;
}

std::vector<TagDetection> AprilTagDetector::Detect(const ImageU16& amplitude) const {
  if (amplitude.empty() ||
      amplitude.data.size() != static_cast<size_t>(amplitude.width) * amplitude.height) {
    return {};
  }
  std::vector<uint8_t> gray8 = AmplitudeToGray8(amplitude, config_.amplitude_low_percentile,
                                                config_.amplitude_high_percentile);
  const int f = config_.amplitude_upsample;
  if (f == 1) return DetectGray(amplitude.width, amplitude.height, gray8.data());
  cv::Mat small(amplitude.height, amplitude.width, CV_8UC1, gray8.data());
  cv::Mat big;
  cv::resize(small, big, cv::Size(amplitude.width * f, amplitude.height * f), 0, 0,
             cv::INTER_CUBIC);
  std::vector<TagDetection> dets = DetectGray(big.cols, big.rows, big.ptr<uint8_t>());
  // cv::resize aligns pixel areas: x_small = (x_big + 0.5) / f - 0.5.
  Eigen::Matrix3d S;
  S << 1.0 / f, 0, 0.5 / f - 0.5, 0, 1.0 / f, 0.5 / f - 0.5, 0, 0, 1;
  auto down = [&](const Eigen::Vector2d& p) {
    return Eigen::Vector2d((p.x() + 0.5) / f - 0.5, (p.y() + 0.5) / f - 0.5);
  };
  for (auto& d : dets) {
    for (auto& c : d.corners_px) c = down(c);
    d.center_px = down(d.center_px);
    d.H = S * d.H;
  }
  return dets;
}

Eigen::Vector3d TagCornerInTag(int i, double tag_size_m) {
  return Eigen::Vector3d(kIdealCorner[i][0], kIdealCorner[i][1], 0.0) * (0.5 * tag_size_m);
}

TagPoseEstimate EstimateTagPose(const TagDetection& detection, const CameraIntrinsics& k,
                                double tag_size_m) {
  TagPoseEstimate out;
  if (!(tag_size_m > 0)) {
    out.reason = "tag size must be positive";
    return out;
  }
  // libapriltag asserts (aborts) inside its SVD on absurd intrinsics or non-finite corners:
  // never hand it those (the run.yaml reader rejects such cameras already).
  if (const std::string bad = k.Validate(); !bad.empty()) {
    out.reason = "invalid intrinsics: " + bad;
    return out;
  }
  for (const Eigen::Vector2d& p : detection.corners_px) {
    if (!p.allFinite()) {
      out.reason = "non-finite corner";
      return out;
    }
  }
  if (!detection.H.allFinite()) {
    out.reason = "non-finite homography";
    return out;
  }
  // Undistorted corners in a pinhole image with the same fx, fy, cx, cy.
  std::array<Eigen::Vector2d, 4> px = detection.corners_px;
  Eigen::Matrix3d H = detection.H;
  if (k.HasDistortion()) {
    for (auto& p : px) {
      const Eigen::Vector2d xy = UndistortPixel(k, p);
      p = {k.fx_px * xy.x() + k.cx_px, k.fy_px * xy.y() + k.cy_px};
    }
    H = HomographyFromCorners(px);
  }
  apriltag_detection_t det{};
  det.id = detection.id;
  det.H = NewMatd(3, 3);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) det.H->data[r * 3 + c] = H(r, c);
  }
  for (int i = 0; i < 4; ++i) {
    det.p[i][0] = px[i].x();
    det.p[i][1] = px[i].y();
  }
  const Eigen::Vector3d c = H * Eigen::Vector3d(0, 0, 1);
  det.c[0] = c.x() / c.z();
  det.c[1] = c.y() / c.z();
  apriltag_detection_info_t info{&det, tag_size_m, k.fx_px, k.fy_px, k.cx_px, k.cy_px};
  apriltag_pose_t pose{nullptr, nullptr};
  out.object_space_error = estimate_tag_pose(&info, &pose);
  std::free(det.H);
  if (pose.R == nullptr || pose.t == nullptr) {
    std::free(pose.R);
    std::free(pose.t);
    out.reason = "estimate_tag_pose returned no pose";
    return out;
  }
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r) {
    for (int cc = 0; cc < 3; ++cc) R(r, cc) = pose.R->data[r * 3 + cc];
  }
  const Eigen::Vector3d t(pose.t->data[0], pose.t->data[1], pose.t->data[2]);
  std::free(pose.R);
  std::free(pose.t);
  if (!R.allFinite() || !t.allFinite() || !(t.z() > 0)) {
    out.reason = "degenerate tag pose";
    return out;
  }
  out.T_cam_tag.linear() = R;
  out.T_cam_tag.translation() = t;
  out.T_cam_tag = Orthonormalized(out.T_cam_tag);
  out.ok = true;
  return out;
}

}  // namespace tofslam::frontend
