#include "frontend/rgb_tof_calibration.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "frontend/apriltag_detector.h"  // AmplitudeToGray8

namespace tofslam::frontend {

std::string ChessboardSpec::Validate() const {
  if (inner_cols < 2 || inner_rows < 2) return "the board needs at least 2 x 2 inner corners";
  if (!(square_m > 0)) return "square_m must be > 0";
  return "";
}

std::vector<Eigen::Vector3d> ChessboardSpec::ObjectPoints() const {
  std::vector<Eigen::Vector3d> p;
  for (int j = 0; j < inner_rows; ++j) {
    for (int i = 0; i < inner_cols; ++i) p.emplace_back(i * square_m, j * square_m, 0.0);
  }
  return p;
}

bool ParseDistortionModel(const std::string& s, DistortionModel* out) {
  for (DistortionModel m : {DistortionModel::kNone, DistortionModel::kK1, DistortionModel::kK1K2,
                            DistortionModel::kK1K2P1P2, DistortionModel::kFull}) {
    if (s == ToString(m)) {
      *out = m;
      return true;
    }
  }
  return false;
}

std::string ToString(DistortionModel m) {
  switch (m) {
    case DistortionModel::kNone:
      return "none";
    case DistortionModel::kK1:
      return "k1";
    case DistortionModel::kK1K2:
      return "k1k2";
    case DistortionModel::kK1K2P1P2:
      return "k1k2p1p2";
    case DistortionModel::kFull:
      return "full";
  }
  return "?";
}

std::string RgbTofCalibrationConfig::Validate() const {
  const std::string e = board.Validate();
  if (!e.empty()) return "board: " + e;
  if (amplitude_upsample < 1 || amplitude_upsample > 16) return "amplitude_upsample in [1, 16]";
  if (rgb_subpix_half_window_px < 1) return "rgb_subpix_half_window_px must be >= 1";
  if (min_views < 3) return "min_views must be >= 3";
  if (frame_step < 1) return "frame_step must be >= 1";
  if (max_views < min_views) return "max_views must be >= min_views";
  return "";
}

namespace {

int CalibrationFlags(DistortionModel m, bool fix_principal_point,
                     const RgbTofCalibrationConfig& c) {
  int f = cv::CALIB_USE_INTRINSIC_GUESS;
  if (c.fix_aspect_ratio) f |= cv::CALIB_FIX_ASPECT_RATIO;
  if (fix_principal_point) f |= cv::CALIB_FIX_PRINCIPAL_POINT;
  switch (m) {
    case DistortionModel::kNone:
      f |= cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST;
      break;
    case DistortionModel::kK1:
      f |= cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST;
      break;
    case DistortionModel::kK1K2:
      f |= cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST;
      break;
    case DistortionModel::kK1K2P1P2:
      f |= cv::CALIB_FIX_K3;
      break;
    case DistortionModel::kFull:
      break;
  }
  return f;
}

// One camera's intrinsic model: which distortion terms are estimated, whether cx, cy are.
struct CameraModel {
  DistortionModel distortion = DistortionModel::kNone;
  bool fix_principal_point = false;
  std::string ToString() const {
    return frontend::ToString(distortion) +
           (fix_principal_point ? ", principal point kept" : ", principal point free");
  }
};

// cv::stereoCalibrate's distortion flags are shared by both cameras (and ZERO_TANGENT_DIST
// would zero an estimated term), so the joint refinement fixes only what both models fix.
int StereoFlags(const CameraModel& tof, const CameraModel& rgb, const RgbTofCalibrationConfig& c) {
  if (!c.stereo_refine_intrinsics) return cv::CALIB_FIX_INTRINSIC;
  const int a = CalibrationFlags(tof.distortion, tof.fix_principal_point, c);
  const int b = CalibrationFlags(rgb.distortion, rgb.fix_principal_point, c);
  return a & b;
}

int DistortionParameters(DistortionModel m) {
  switch (m) {
    case DistortionModel::kNone:
      return 0;
    case DistortionModel::kK1:
      return 1;
    case DistortionModel::kK1K2:
      return 2;
    case DistortionModel::kK1K2P1P2:
      return 4;
    case DistortionModel::kFull:
      return 5;
  }
  return 5;
}

// cv::calibrateCamera of one camera for every candidate model (see select_models); K and D of
// the lowest-BIC candidate are returned with its RMS, and the candidate in *chosen.
double CalibrateCameraSelected(const std::vector<std::vector<cv::Point3f>>& obj,
                               const std::vector<std::vector<cv::Point2f>>& pts, cv::Size size,
                               DistortionModel max_model, const RgbTofCalibrationConfig& c,
                               const cv::TermCriteria& crit, cv::Mat* K, cv::Mat* D,
                               CameraModel* chosen) {
  std::vector<CameraModel> candidates;
  for (int m = 0; m <= static_cast<int>(max_model); ++m) {
    if (!c.select_models && m != static_cast<int>(max_model)) continue;
    for (const bool fix_pp : {false, true}) {
      if (fix_pp != c.fix_principal_point && (c.fix_principal_point || !c.select_models)) continue;
      candidates.push_back({static_cast<DistortionModel>(m), fix_pp});
    }
  }
  size_t points = 0;
  for (const auto& v : pts) points += v.size();
  const double n = 2.0 * static_cast<double>(points);  // residuals
  const cv::Mat K0 = K->clone();
  double best_bic = std::numeric_limits<double>::infinity(), best_rms = 0.0;
  for (const CameraModel& cand : candidates) {
    cv::Mat Kc = K0.clone(), Dc = cv::Mat::zeros(1, 5, CV_64F);
    std::vector<cv::Mat> rv, tv;
    const double rms =
        cv::calibrateCamera(obj, pts, size, Kc, Dc, rv, tv,
                            CalibrationFlags(cand.distortion, cand.fix_principal_point, c), crit);
    const int k = (c.fix_aspect_ratio ? 1 : 2) + (cand.fix_principal_point ? 0 : 2) +
                  DistortionParameters(cand.distortion);
    const double rss = std::max(rms * rms * static_cast<double>(points), 1e-300);
    const double bic = n * std::log(rss / n) + k * std::log(n);
    if (std::isfinite(rms) && bic < best_bic) {
      best_bic = bic;
      best_rms = rms;
      *K = Kc;
      *D = Dc;
      *chosen = cand;
    }
  }
  return best_rms;
}

cv::Matx33d CameraMatrix(const CameraIntrinsics& k) {
  return {k.fx_px, 0, k.cx_px, 0, k.fy_px, k.cy_px, 0, 0, 1};
}

CameraIntrinsics ToIntrinsics(const CameraIntrinsics& size_of, const cv::Mat& K, const cv::Mat& D) {
  CameraIntrinsics k = size_of;
  k.fx_px = K.at<double>(0, 0);
  k.fy_px = K.at<double>(1, 1);
  k.cx_px = K.at<double>(0, 2);
  k.cy_px = K.at<double>(1, 2);
  for (int i = 0; i < 5; ++i)
    k.distortion[i] = i < static_cast<int>(D.total()) ? D.at<double>(i) : 0.0;
  return k;
}

// Re-indexes the detected grid so that corner 0 is top-left in the image, rows run right and
// columns down: of the grid symmetries that keep its shape, the one whose row direction points
// most along +x and column direction most along +y. (findChessboardCorners may start at any
// corner; both cameras of a pair must name the same physical corner with the same index.)
std::vector<Eigen::Vector2d> Canonical(const std::vector<Eigen::Vector2d>& c, int cols, int rows) {
  std::vector<Eigen::Vector2d> best;
  double best_score = -1e9;
  for (int transpose = 0; transpose < (cols == rows ? 2 : 1); ++transpose) {
    for (int flip = 0; flip < 4; ++flip) {
      std::vector<Eigen::Vector2d> o(c.size());
      for (int j = 0; j < rows; ++j) {
        for (int i = 0; i < cols; ++i) {
          int si = (flip & 1) ? cols - 1 - i : i;
          int sj = (flip & 2) ? rows - 1 - j : j;
          if (transpose) std::swap(si, sj);
          o[j * cols + i] = c[sj * cols + si];
        }
      }
      const Eigen::Vector2d row = o[cols - 1] - o[0], col = o[(rows - 1) * cols] - o[0];
      const double score = row.normalized().x() + col.normalized().y();
      if (score > best_score) {
        best_score = score;
        best = o;
      }
    }
  }
  return best;
}

std::vector<cv::Point3f> ObjectPointsF(const ChessboardSpec& b) {
  std::vector<cv::Point3f> p;
  for (const auto& q : b.ObjectPoints()) p.emplace_back(q.x(), q.y(), q.z());
  return p;
}

std::vector<cv::Point2f> ToCv(const std::vector<Eigen::Vector2d>& v) {
  std::vector<cv::Point2f> o;
  o.reserve(v.size());
  for (const auto& p : v) o.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  return o;
}

double MaxShiftPx(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  double m = 0.0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, (a[i] - b[i]).norm());
  return m;
}

}  // namespace

std::vector<Eigen::Vector2d> DetectChessboard(int width, int height, const uint8_t* gray,
                                              const ChessboardSpec& board, int upsample,
                                              int subpix_half_window_px) {
  if (width <= 0 || height <= 0 || gray == nullptr || !board.Validate().empty() || upsample < 1) {
    return {};
  }
  const cv::Mat small(height, width, CV_8UC1, const_cast<uint8_t*>(gray));
  cv::Mat img = small;
  if (upsample > 1) {
    cv::resize(small, img, cv::Size(width * upsample, height * upsample), 0, 0, cv::INTER_CUBIC);
  }
  std::vector<cv::Point2f> corners;
  const cv::Size pattern(board.inner_cols, board.inner_rows);
  // findChessboardCorners costs ~0.2 s on a 640x480 image; on large images it runs at half
  // resolution and cornerSubPix then refines at full resolution.
  cv::Mat search = img;
  const bool halve = upsample == 1 && img.cols >= 600 && img.rows >= 400;
  if (halve) cv::resize(img, search, cv::Size(img.cols / 2, img.rows / 2), 0, 0, cv::INTER_AREA);
  // An image with fewer than 4 px per square cannot show the board; below 16 px a side
  // findChessboardCorners asserts (its adaptive-threshold block would be 1 px).
  if (search.cols < std::max(16, 4 * (board.inner_cols + 1)) ||
      search.rows < std::max(16, 4 * (board.inner_rows + 1))) {
    return {};
  }
  if (!cv::findChessboardCorners(search, pattern, corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
    return {};
  }
  if (halve) {
    for (auto& p : corners) p = cv::Point2f((p.x + 0.5f) * 2.0f - 0.5f, (p.y + 0.5f) * 2.0f - 0.5f);
  }
  const int hw = std::max(1, subpix_half_window_px);
  cv::cornerSubPix(img, corners, cv::Size(hw, hw), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
  std::vector<Eigen::Vector2d> out;
  out.reserve(corners.size());
  const double f = upsample;
  // cv::resize aligns pixel areas: x_small = (x_big + 0.5) / f - 0.5.
  for (const auto& p : corners) out.emplace_back((p.x + 0.5) / f - 0.5, (p.y + 0.5) / f - 0.5);
  return Canonical(out, board.inner_cols, board.inner_rows);
}

RgbTofCalibrationResult CalibrateRgbTofFromViews(const std::vector<ChessboardView>& views,
                                                 const CameraIntrinsics& tof_guess,
                                                 const CameraIntrinsics& rgb_guess,
                                                 const RgbTofCalibrationConfig& config) {
  RgbTofCalibrationResult r;
  const std::string err = config.Validate();
  if (!err.empty()) {
    r.reason = err;
    return r;
  }
  const size_t n_corners = static_cast<size_t>(config.board.inner_cols) * config.board.inner_rows;
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> tof_pts, rgb_pts;
  const std::vector<cv::Point3f> board = ObjectPointsF(config.board);
  for (const auto& v : views) {
    if (v.tof_px.size() != n_corners || v.rgb_px.size() != n_corners) continue;
    obj.push_back(board);
    tof_pts.push_back(ToCv(v.tof_px));
    rgb_pts.push_back(ToCv(v.rgb_px));
  }
  r.views = static_cast<int>(obj.size());
  if (r.views < config.min_views) {
    r.reason = "only " + std::to_string(r.views) +
               " views with the whole board in both images (need " +
               std::to_string(config.min_views) + ")";
    return r;
  }
  if (tof_guess.width_px <= 0 || rgb_guess.width_px <= 0 || !(tof_guess.fx_px > 0) ||
      !(rgb_guess.fx_px > 0)) {
    r.reason = "the intrinsics guesses need image sizes and focal lengths";
    return r;
  }
  const cv::TermCriteria crit(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12);
  cv::Mat K_tof(CameraMatrix(tof_guess)), K_rgb(CameraMatrix(rgb_guess));
  cv::Mat D_tof = cv::Mat::zeros(1, 5, CV_64F), D_rgb = cv::Mat::zeros(1, 5, CV_64F);
  CameraModel tof_model, rgb_model;
  try {
    r.tof_rms_px =
        CalibrateCameraSelected(obj, tof_pts, cv::Size(tof_guess.width_px, tof_guess.height_px),
                                config.tof_distortion, config, crit, &K_tof, &D_tof, &tof_model);
    r.rgb_rms_px =
        CalibrateCameraSelected(obj, rgb_pts, cv::Size(rgb_guess.width_px, rgb_guess.height_px),
                                config.rgb_distortion, config, crit, &K_rgb, &D_rgb, &rgb_model);
    r.tof_model = tof_model.ToString();
    r.rgb_model = rgb_model.ToString();
    cv::Mat R, T, E, F;
    // x_rgb = R x_tof + T (camera 1 = ToF, camera 2 = colour).
    r.stereo_rms_px = cv::stereoCalibrate(obj, tof_pts, rgb_pts, K_tof, D_tof, K_rgb, D_rgb,
                                          cv::Size(tof_guess.width_px, tof_guess.height_px), R, T,
                                          E, F, StereoFlags(tof_model, rgb_model, config), crit);
    Eigen::Matrix3d R_rgb_cam;
    Eigen::Vector3d t_rgb_cam;
    cv::cv2eigen(R, R_rgb_cam);
    cv::cv2eigen(T, t_rgb_cam);
    Eigen::Isometry3d T_rgb_cam = Eigen::Isometry3d::Identity();
    T_rgb_cam.linear() = R_rgb_cam;
    T_rgb_cam.translation() = t_rgb_cam;
    r.T_cam_rgb = T_rgb_cam.inverse();
  } catch (const cv::Exception& e) {
    r.reason = std::string("OpenCV calibration failed: ") + e.what();
    return r;
  }
  r.tof = ToIntrinsics(tof_guess, K_tof, D_tof);
  r.rgb = ToIntrinsics(rgb_guess, K_rgb, D_rgb);
  if (!std::isfinite(r.stereo_rms_px) || !r.tof.Validate().empty() || !r.rgb.Validate().empty()) {
    r.reason = "calibration diverged";
    return r;
  }
  r.ok = true;
  return r;
}

RgbTofCalibrationResult CalibrateRgbTof(const RunReader& run, const RgbTofCalibrationConfig& config,
                                        const std::function<void(double)>& progress) {
  RgbTofCalibrationResult fail;
  const std::string err = config.Validate();
  if (!err.empty()) {
    fail.reason = err;
    return fail;
  }
  const RunConfig& rc = run.config();
  if (!rc.has_rgb || run.rgb().empty()) {
    fail.reason = "the run has no colour images";
    return fail;
  }
  if (run.amplitude().empty()) {
    fail.reason = "the run has no ToF amplitude images (amplitude.txt)";
    return fail;
  }
  const double max_dt = config.max_pair_dt_s >= 0 ? config.max_pair_dt_s : 0.5 / rc.rgb.rate_hz;
  const auto& depth = run.depth();
  if (depth.empty()) {
    fail.reason = "the run has no ToF frames";
    return fail;
  }
  struct Pair {
    double stamp;
    std::vector<Eigen::Vector2d> rgb_px, tof_px;
  };
  std::vector<Pair> pairs;  // every colour image with a ToF partner, in time order
  int rgb_detected = 0, tof_detected = 0;
  const size_t n_rgb = run.rgb().size();
  for (size_t j = 0; j < n_rgb; j += config.frame_step) {
    if (progress && j % 10 == 0) progress(static_cast<double>(j) / n_rgb);
    const double t = run.rgb()[j].stamp;
    auto it = std::lower_bound(depth.begin(), depth.end(), t,
                               [](const ImageEntry& e, double s) { return e.stamp < s; });
    size_t d = static_cast<size_t>(it - depth.begin());
    if (d == depth.size() || (d > 0 && t - depth[d - 1].stamp < depth[d].stamp - t)) --d;
    if (std::abs(depth[d].stamp - t) > max_dt) continue;
    Pair p;
    p.stamp = t;
    const ColorImage c = run.LoadColor(j);
    std::vector<uint8_t> gray(static_cast<size_t>(c.image.width) * c.image.height);
    for (size_t k = 0; k < gray.size(); ++k) {
      const uint8_t* px = &c.image.data[3 * k];
      gray[k] = static_cast<uint8_t>((77 * px[0] + 150 * px[1] + 29 * px[2] + 128) >> 8);
    }
    p.rgb_px = DetectChessboard(c.image.width, c.image.height, gray.data(), config.board, 1,
                                config.rgb_subpix_half_window_px);
    if (!p.rgb_px.empty()) {
      ++rgb_detected;
      const DepthFrame f = run.LoadDepthFrame(d);
      if (!f.amplitude.empty()) {
        const std::vector<uint8_t> a = AmplitudeToGray8(f.amplitude, 1.0, 99.0);
        p.tof_px = DetectChessboard(f.amplitude.width, f.amplitude.height, a.data(), config.board,
                                    config.amplitude_upsample, 2 * config.amplitude_upsample);
        if (!p.tof_px.empty()) ++tof_detected;
      }
    }
    pairs.push_back(std::move(p));
  }
  std::vector<ChessboardView> views;
  int moving = 0;
  for (size_t i = 0; i < pairs.size(); ++i) {
    if (pairs[i].rgb_px.empty() || pairs[i].tof_px.empty()) continue;
    if (config.max_still_motion_px >= 0) {
      bool still = false;
      for (size_t nb : {i - 1, i + 1}) {  // i - 1 wraps to SIZE_MAX for i == 0
        if (nb < pairs.size() && !pairs[nb].rgb_px.empty() &&
            MaxShiftPx(pairs[i].rgb_px, pairs[nb].rgb_px) <= config.max_still_motion_px) {
          still = true;
        }
      }
      if (!still) {
        ++moving;
        continue;
      }
    }
    views.push_back({pairs[i].stamp, pairs[i].tof_px, pairs[i].rgb_px});
  }
  if (static_cast<int>(views.size()) > config.max_views) {
    std::vector<ChessboardView> thinned;
    for (int k = 0; k < config.max_views; ++k) {
      thinned.push_back(views[static_cast<size_t>(k) * views.size() / config.max_views]);
    }
    views.swap(thinned);
  }
  RgbTofCalibrationResult r =
      CalibrateRgbTofFromViews(views, rc.tof.intrinsics, rc.rgb.intrinsics, config);
  r.pairs = static_cast<int>(pairs.size());
  r.rgb_detected = rgb_detected;
  r.tof_detected = tof_detected;
  r.moving_rejected = moving;
  if (!r.ok && r.views < config.min_views) {
    r.reason = "chessboard " + std::to_string(config.board.inner_cols) + "x" +
               std::to_string(config.board.inner_rows) + " (inner corners) found in " +
               std::to_string(rgb_detected) + " colour and " + std::to_string(tof_detected) +
               " ToF images of " + std::to_string(r.pairs) + " pairs, " + std::to_string(r.views) +
               " still views with both (need " + std::to_string(config.min_views) +
               "); check the board size options";
  }
  if (progress) progress(1.0);
  return r;
}

}  // namespace tofslam::frontend
