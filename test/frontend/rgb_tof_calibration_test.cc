// Colour-ToF registration (frontend/rgb_tof_calibration.h): synthetic views projected with
// cv::projectPoints recover T_cam_rgb and both intrinsics; the chessboard detector finds the
// corners of a rendered 64x48 board to a fraction of a pixel in canonical order; the whole tool on
// a short simulated chessboard run recovers the true extrinsic rotation within 0.2 deg (and the
// translation to ~2 cm: see the test).
#include "frontend/rgb_tof_calibration.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>

#include "frontend/camera_projection.h"
#include "sensors/geometry.h"
#include "sensors/io/run_reader.h"
#include "sensors/sim/scenario.h"
#include "sensors/sim/simulator.h"
#include "test/temp_dir.h"

namespace tofslam::frontend {
namespace {

constexpr double kDeg = M_PI / 180.0;

CameraIntrinsics Tof() {
  CameraIntrinsics k;
  k.width_px = 64;
  k.height_px = 48;
  k.fx_px = k.fy_px = 87.9;
  k.cx_px = 31.5;
  k.cy_px = 23.5;
  return k;
}

CameraIntrinsics Rgb() {
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx_px = 554.3;
  k.fy_px = 555.1;
  k.cx_px = 321.2;
  k.cy_px = 238.4;
  k.distortion = {-0.08, 0.02, 0.0, 0.0, 0.0};
  return k;
}

Eigen::Isometry3d TrueCamRgb() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = ExpSO3(Eigen::Vector3d(0.3, -0.5, 0.2) * kDeg);
  T.translation() = Eigen::Vector3d(0.01432, 0.06397, 0.07084);
  return T;
}

// Board (frame: ChessboardSpec::ObjectPoints, centred) in the ToF frame at distance ~z.
Eigen::Isometry3d BoardPose(const ChessboardSpec& b, double x, double y, double z,
                            double tilt_x_deg, double tilt_y_deg, double roll_deg) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(roll_deg * kDeg, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(tilt_y_deg * kDeg, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(tilt_x_deg * kDeg, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  const Eigen::Vector3d centre((b.inner_cols - 1) * b.square_m / 2,
                               (b.inner_rows - 1) * b.square_m / 2, 0);
  T.translation() = Eigen::Vector3d(x, y, z) - T.linear() * centre;
  return T;
}

std::vector<Eigen::Vector2d> Project(const CameraIntrinsics& k, const Eigen::Isometry3d& T_c_board,
                                     const std::vector<Eigen::Vector3d>& pts, double noise_px,
                                     std::mt19937* rng) {
  std::vector<cv::Point3d> obj;
  for (const auto& p : pts) obj.emplace_back(p.x(), p.y(), p.z());
  cv::Mat R, rvec, tvec;
  cv::eigen2cv(Eigen::Matrix3d(T_c_board.linear()), R);
  cv::Rodrigues(R, rvec);
  cv::eigen2cv(Eigen::Vector3d(T_c_board.translation()), tvec);
  const cv::Matx33d K(k.fx_px, 0, k.cx_px, 0, k.fy_px, k.cy_px, 0, 0, 1);
  std::vector<double> D(k.distortion.begin(), k.distortion.end());
  std::vector<cv::Point2d> px;
  cv::projectPoints(obj, rvec, tvec, K, D, px);
  std::normal_distribution<double> n(0.0, noise_px);
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : px) out.emplace_back(p.x + n(*rng), p.y + n(*rng));
  return out;
}

std::vector<ChessboardView> SyntheticViews(const ChessboardSpec& b, int count, double tof_noise_px,
                                           double rgb_noise_px, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Isometry3d T_rgb_cam = TrueCamRgb().inverse();
  std::vector<ChessboardView> views;
  for (int i = 0; i < count; ++i) {
    // Strong tilts and a range of distances: focal length, principal point and distance are
    // separable only then (the bundled scenario's +-18 deg at 1.05-1.35 m are weaker).
    const Eigen::Isometry3d T_cam_board = BoardPose(
        b, 0.15 * u(rng), 0.1 * u(rng), 1.2 + 0.5 * u(rng), 50 * u(rng), 50 * u(rng), 12 * u(rng));
    ChessboardView v;
    v.tof_px = Project(Tof(), T_cam_board, b.ObjectPoints(), tof_noise_px, &rng);
    v.rgb_px = Project(Rgb(), T_rgb_cam * T_cam_board, b.ObjectPoints(), rgb_noise_px, &rng);
    views.push_back(v);
  }
  return views;
}

TEST(RgbTofCalibration, SyntheticViewsRecoverExtrinsicAndIntrinsics) {
  const ChessboardSpec b;
  const auto views = SyntheticViews(b, 30, 0.03, 0.1, 3);
  CameraIntrinsics tof_guess = Tof(), rgb_guess = Rgb();
  tof_guess.fx_px *= 1.03;
  tof_guess.fy_px *= 1.03;
  tof_guess.cx_px += 1.0;
  rgb_guess.fx_px *= 0.97;
  rgb_guess.fy_px *= 0.97;
  rgb_guess.cy_px -= 5.0;
  rgb_guess.distortion = {0, 0, 0, 0, 0};
  RgbTofCalibrationConfig cfg;
  const RgbTofCalibrationResult r = CalibrateRgbTofFromViews(views, tof_guess, rgb_guess, cfg);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.views, 30);
  const Eigen::Isometry3d E = TrueCamRgb().inverse() * r.T_cam_rgb;
  EXPECT_LT(RotationAngle(E) / kDeg, 0.2);
  EXPECT_LT((r.T_cam_rgb.translation() - TrueCamRgb().translation()).norm(), 0.0015);
  EXPECT_LT(r.tof_rms_px, 0.06);
  EXPECT_LT(r.rgb_rms_px, 0.2);
  EXPECT_NEAR(r.tof.fx_px, Tof().fx_px, 0.3);
  EXPECT_NEAR(r.tof.cx_px, Tof().cx_px, 0.3);
  EXPECT_NEAR(r.rgb.fx_px, Rgb().fx_px, 1.5);
  EXPECT_NEAR(r.rgb.distortion[0], Rgb().distortion[0], 0.01);
  EXPECT_EQ(r.tof.width_px, 64);
  EXPECT_EQ(r.rgb.height_px, 480);
}

TEST(RgbTofCalibration, TooFewViewsIsAClearResult) {
  const ChessboardSpec b;
  auto views = SyntheticViews(b, 4, 0.03, 0.1, 4);
  views.push_back(views[0]);
  views.back().tof_px.pop_back();  // incomplete board: not a view
  RgbTofCalibrationConfig cfg;
  const RgbTofCalibrationResult r = CalibrateRgbTofFromViews(views, Tof(), Rgb(), cfg);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.views, 4);
  EXPECT_NE(r.reason.find("only 4 views"), std::string::npos) << r.reason;
}

// The board rendered into a grey image: s x s rays per pixel, white margin, grey background.
std::vector<uint8_t> RenderBoard(const CameraIntrinsics& k, const ChessboardSpec& b,
                                 const Eigen::Isometry3d& T_cam_board, double margin_m, int s) {
  std::vector<uint8_t> img(static_cast<size_t>(k.width_px) * k.height_px);
  const Eigen::Isometry3d T_board_cam = T_cam_board.inverse();
  for (int y = 0; y < k.height_px; ++y) {
    for (int x = 0; x < k.width_px; ++x) {
      double sum = 0;
      for (int sy = 0; sy < s; ++sy) {
        for (int sx = 0; sx < s; ++sx) {
          const Eigen::Vector2d px(x - 0.5 + (sx + 0.5) / s, y - 0.5 + (sy + 0.5) / s);
          const Eigen::Vector2d xy = UndistortPixel(k, px);
          const Eigen::Vector3d d = T_board_cam.linear() * Eigen::Vector3d(xy.x(), xy.y(), 1.0);
          const Eigen::Vector3d o = T_board_cam.translation();
          const Eigen::Vector3d p = o - o.z() / d.z() * d;  // board plane z = 0
          // Board coordinates relative to the outer corner of the checker area.
          const double u = p.x() + b.square_m, v = p.y() + b.square_m;
          const double w = (b.inner_cols + 1) * b.square_m, h = (b.inner_rows + 1) * b.square_m;
          double val = 0.35;
          if (u > -margin_m && v > -margin_m && u < w + margin_m && v < h + margin_m) val = 0.9;
          if (u > 0 && v > 0 && u < w && v < h) {
            const int iu = static_cast<int>(u / b.square_m), iv = static_cast<int>(v / b.square_m);
            val = ((iu + iv) % 2 == 0) ? 0.08 : 0.9;
          }
          sum += val;
        }
      }
      img[static_cast<size_t>(y) * k.width_px + x] =
          static_cast<uint8_t>(std::lround(255 * sum / (s * s)));
    }
  }
  return img;
}

TEST(RgbTofCalibration, DetectsRendered64x48BoardInCanonicalOrder) {
  const ChessboardSpec b;
  double sum_err = 0;
  int n = 0, found = 0;
  for (int i = 0; i < 4; ++i) {
    // The last pose is rolled by 180 deg: the canonical order must still start top-left.
    const double roll = i == 3 ? 180.0 : 8.0 * i - 8.0;
    const Eigen::Isometry3d T =
        BoardPose(b, 0.02 * i, -0.01, 1.15 + 0.05 * i, 10.0 - 6 * i, 5.0 * i - 8, roll);
    const std::vector<uint8_t> img = RenderBoard(Tof(), b, T, 0.04, 4);
    const int up = RgbTofCalibrationConfig{}.amplitude_upsample;  // as CalibrateRgbTof does
    const auto c = DetectChessboard(64, 48, img.data(), b, up, 2 * up);
    if (c.empty()) continue;
    ++found;
    ASSERT_EQ(c.size(), 20u);
    EXPECT_GT(c[4].x(), c[0].x());   // rows run right
    EXPECT_GT(c[15].y(), c[0].y());  // columns run down
    // Ground truth in the same canonical order: the 180-deg roll reverses the object order.
    std::vector<Eigen::Vector2d> truth;
    for (const auto& p : b.ObjectPoints()) {
      Eigen::Vector2d px;
      ASSERT_TRUE(ProjectPoint(Tof(), T * p, &px));
      truth.push_back(px);
    }
    if (i == 3) std::reverse(truth.begin(), truth.end());
    for (size_t k = 0; k < c.size(); ++k) {
      sum_err += (c[k] - truth[k]).norm();
      ++n;
    }
  }
  ASSERT_GE(found, 3);
  std::printf("rendered 64x48 board: %d/4 found, mean corner error %.3f px\n", found, sum_err / n);
  // Without the pixel-centre mapping back from the upsampled grid the error is ~0.4 px.
  EXPECT_LT(sum_err / n, 0.2) << "mean corner error, 64x48 px";
}

// Images too small to show the board give no corners (OpenCV's detector asserted on them).
TEST(RgbTofCalibration, TinyImagesGiveNoCornersInsteadOfAnAssertion) {
  const ChessboardSpec b;
  for (const auto& [w, h] : {std::pair{8, 6}, std::pair{15, 15}, std::pair{23, 19}}) {
    std::vector<uint8_t> img(static_cast<size_t>(w) * h);
    for (size_t i = 0; i < img.size(); ++i) img[i] = static_cast<uint8_t>((i * 37) % 256);
    EXPECT_TRUE(DetectChessboard(w, h, img.data(), b, 1, 2).empty()) << w << "x" << h;
  }
}

// The whole tool on the simulator's chessboard scenario, shortened to 9 board poses and every
// second colour image so that the test stays fast under ASan.
TEST(RgbTofCalibration, SimulatedChessboardRunRecoversTrueExtrinsic) {
  const std::string path = sim::ResolveScenarioPath("chessboard");
  ASSERT_FALSE(path.empty());
  sim::Scenario sc = sim::LoadScenario(path);
  const std::string dir = testing::MakeTempDir("rgb-tof-calib") + "/run";
  sim::SimOptions opt;
  opt.seed = 1;
  opt.out_dir = dir;
  opt.duration_s = 18.9;  // all 18 board poses
  sim::Simulate(sc, opt);
  const RunReader run = RunReader::Open(dir);
  const sim::SimTruth truth = sim::LoadSimTruth(dir + "/truth.yaml");
  RgbTofCalibrationConfig cfg;
  cfg.board.inner_cols = truth.chessboard_inner_cols;
  cfg.board.inner_rows = truth.chessboard_inner_rows;
  cfg.board.square_m = truth.chessboard_square_m;
  // Default models (selected by BIC per camera); every second colour image.
  cfg.frame_step = 2;
  const RgbTofCalibrationResult r = CalibrateRgbTof(run, cfg);
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(r.ok) << r.reason;
  const double rot_deg = RotationAngle(truth.T_cam_rgb.inverse() * r.T_cam_rgb) / kDeg;
  const double trans_m = (r.T_cam_rgb.translation() - truth.T_cam_rgb.translation()).norm();
  std::printf(
      "simulated chessboard (18 poses, %d views): rotation error %.3f deg, translation %.2f mm, "
      "rms tof %.3f rgb %.3f stereo %.3f px\n",
      r.views, rot_deg, 1e3 * trans_m, r.tof_rms_px, r.rgb_rms_px, r.stereo_rms_px);
  EXPECT_GT(r.moving_rejected, 0);  // the board moves between its poses
  EXPECT_LT(rot_deg, 0.2);
  EXPECT_LT(trans_m, 0.005);
  const double nominal_m =
      (run.config().T_cam_rgb.translation() - truth.T_cam_rgb.translation()).norm();
  EXPECT_LT(trans_m, 0.7 * nominal_m);
}

}  // namespace
}  // namespace tofslam::frontend
