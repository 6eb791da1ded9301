// Colour-ToF registration (paper section 4): the intrinsics and distortion of both cameras and the
// extrinsic T_cam_rgb (colour camera in the ToF frame) from a chessboard seen by both, so that
// every ToF point can be coloured through eqs. (14)-(19).
//
//   1. pairs: every colour image with the ToF frame nearest in time (within half a colour period);
//   2. detection: cv::findChessboardCorners + cornerSubPix in the colour image and in the ToF
//      amplitude image, which is stretched to 8 bits and upsampled (bicubic) first because at
//      64x48 a square is only ~6 px wide; corners are mapped back to the original pixel grid
//      (pixel centres at integers, x_small = (x_big + 0.5) / f - 0.5);
//   3. the corner order is made canonical (corner 0 top-left in the image, rows to the right,
//      columns down), so both cameras of a pair index the same physical corners;
//   4. a pair is used only while the board is still: its colour corners agree with the previous
//      or next colour image's within max_still_motion_px (a moving board is seen at two
//      different places when the two stamps differ);
//   5. cv::calibrateCamera per camera (starting from the run's intrinsics), then
//      cv::stereoCalibrate with both intrinsics fixed. OpenCV returns R, T with
//      x_rgb = R x_tof + T, i.e. T_rgb_cam; T_cam_rgb is its inverse.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <string>
#include <vector>

#include "sensors/calibration.h"
#include "sensors/image.h"
#include "sensors/io/run_reader.h"

namespace tofslam::frontend {

// A chessboard by its INNER corners (OpenCV's patternSize) and the square edge.
struct ChessboardSpec {
  int inner_cols = 5;
  int inner_rows = 4;
  double square_m = 0.08;
  std::string Validate() const;
  // Inner corner (i, j) at (i * square, j * square, 0), row-major (OpenCV order). Any origin
  // works for calibration; this one puts corner 0 at the origin.
  std::vector<Eigen::Vector3d> ObjectPoints() const;
};

// Which distortion coefficients calibrateCamera estimates (the others stay fixed at zero).
enum class DistortionModel { kNone, kK1, kK1K2, kK1K2P1P2, kFull };
bool ParseDistortionModel(const std::string& s, DistortionModel* out);
std::string ToString(DistortionModel m);

struct RgbTofCalibrationConfig {
  ChessboardSpec board;
  int amplitude_upsample = 4;         // bicubic factor before detection (1: raw 64x48)
  int rgb_subpix_half_window_px = 5;  // cornerSubPix half window in the colour image
  double max_pair_dt_s = -1.0;        // < 0: half the colour period from run.yaml
  double max_still_motion_px = 0.5;   // colour corners vs the neighbour image (< 0: off)
  int min_views = 6;                  // pairs with the board found in both images
  DistortionModel tof_distortion = DistortionModel::kK1;
  DistortionModel rgb_distortion = DistortionModel::kK1K2;
  bool fix_aspect_ratio = false;     // fx = fy
  bool fix_principal_point = false;  // keep cx, cy of the run's intrinsics
  // Model selection per camera: every distortion model from none up to the one above, with the
  // principal point free or kept (unless fix_principal_point forces it), is fitted and the one
  // with the lowest BIC (N ln(RSS/N) + k ln N over the N corner residuals, k free intrinsics)
  // kept. A parameter the views cannot determine (the principal point of a 64x48 camera from
  // boards at one distance, k1 of an ideal lens) then stays at its nominal value instead of
  // absorbing noise that biases the extrinsic. false: exactly the models above.
  bool select_models = true;
  // stereoCalibrate refines both intrinsics together with the extrinsic (the colour camera's
  // precise board poses then constrain the 64x48 camera); false: intrinsics fixed.
  bool stereo_refine_intrinsics = true;
  int frame_step = 1;  // every n-th colour image
  // More still views than this are thinned evenly: the joint stereoCalibrate is dense in the
  // 6 pose parameters per view (~0.3 s per iteration at 130 views).
  int max_views = 60;
  std::string Validate() const;
};

// The board seen in one image pair: corners in canonical order, pixels of each image.
struct ChessboardView {
  double stamp = 0.0;
  std::vector<Eigen::Vector2d> tof_px;
  std::vector<Eigen::Vector2d> rgb_px;
};

struct RgbTofCalibrationResult {
  bool ok = false;
  std::string reason;
  CameraIntrinsics tof;
  CameraIntrinsics rgb;
  Eigen::Isometry3d T_cam_rgb = Eigen::Isometry3d::Identity();
  double tof_rms_px = 0.0;     // calibrateCamera RMS reprojection error, ToF
  double rgb_rms_px = 0.0;     // the same, colour
  double stereo_rms_px = 0.0;  // stereoCalibrate RMS over both cameras
  // The intrinsic models used (after model selection), e.g. "k1, principal point free".
  std::string tof_model;
  std::string rgb_model;
  // Counts of the run pass (0 for CalibrateRgbTofFromViews).
  int pairs = 0;  // colour images with a ToF partner
  int rgb_detected = 0;
  int tof_detected = 0;
  int moving_rejected = 0;  // both found, but the board was moving
  int views = 0;            // used
};

// Inner corners of `board` in an 8-bit grey image, in canonical order, pixel centres at integers.
// `upsample` > 1: detection on the bicubic-upsampled image, corners mapped back. Empty when the
// board is not found completely.
std::vector<Eigen::Vector2d> DetectChessboard(int width, int height, const uint8_t* gray,
                                              const ChessboardSpec& board, int upsample,
                                              int subpix_half_window_px);

// Steps 5 of the header comment on given views. tof_guess / rgb_guess: image sizes and the start
// of the intrinsics (their distortion is ignored: it starts at zero).
RgbTofCalibrationResult CalibrateRgbTofFromViews(const std::vector<ChessboardView>& views,
                                                 const CameraIntrinsics& tof_guess,
                                                 const CameraIntrinsics& rgb_guess,
                                                 const RgbTofCalibrationConfig& config);

// The whole tool on a run with amplitude and colour images. Never throws for bad frames (a board
// found in too few frames is a result with a reason); RunReader's own InputErrors pass through.
// progress(fraction) is called now and then when given.
RgbTofCalibrationResult CalibrateRgbTof(const RunReader& run, const RgbTofCalibrationConfig& config,
                                        const std::function<void(double)>& progress = {});

}  // namespace tofslam::frontend
