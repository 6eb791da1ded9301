// PNG plots: written atomically, decodable, 1200x900, and the series are drawn where their data is.
#include "apps/eval/plot_png.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "apps/eval/trajectory_metrics.h"
#include "apps/eval/trajectory_plots.h"
#include "test/temp_dir.h"

namespace tofslam::plot {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& name) { return testing::MakeTempDir("plot-" + name); }

bool Near(const cv::Vec3b& bgr, const std::array<uint8_t, 3>& rgb, int tol) {
  return std::abs(bgr[2] - rgb[0]) <= tol && std::abs(bgr[1] - rgb[1]) <= tol &&
         std::abs(bgr[0] - rgb[2]) <= tol;
}

// Is there a pixel of colour rgb within r pixels of (col, row)?
bool ColourNear(const cv::Mat& img, std::array<double, 2> px, const std::array<uint8_t, 3>& rgb,
                int r = 2) {
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const int c = static_cast<int>(std::lround(px[0])) + dx;
      const int w = static_cast<int>(std::lround(px[1])) + dy;
      if (c >= 0 && w >= 0 && c < img.cols && w < img.rows &&
          Near(img.at<cv::Vec3b>(w, c), rgb, 40)) {
        return true;
      }
    }
  }
  return false;
}

size_t CountColour(const cv::Mat& img, const std::array<uint8_t, 3>& rgb) {
  size_t n = 0;
  for (int r = 0; r < img.rows; ++r) {
    for (int c = 0; c < img.cols; ++c) n += Near(img.at<cv::Vec3b>(r, c), rgb, 30);
  }
  return n;
}

TEST(PlotPng, LinePlotDrawsEachSeriesAtItsData) {
  const std::string dir = TempDir("line");
  Series a{"circle", PaletteColor(0), {}, {}, false};
  Series b{"diagonal (dashed)", PaletteColor(1), {}, {}, true};
  for (int k = 0; k <= 200; ++k) {
    const double u = 2 * M_PI * k / 200.0;
    a.x.push_back(3.0 + 2.0 * std::cos(u));
    a.y.push_back(-1.0 + 2.0 * std::sin(u));
    b.x.push_back(1.0 + 4.0 * k / 200.0);
    b.y.push_back(-3.0 + 4.0 * k / 200.0);
  }
  const std::vector<Series> series = {a, b};
  const std::string path = dir + "/line.png";
  LinePlotPng(path, "Top-down trajectory", "x [m]", "y [m]", series, true);
  const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, kPlotWidthPx);
  EXPECT_EQ(img.rows, kPlotHeightPx);
  // No temporary left behind.
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);

  const PlotLayout L = ComputeLinePlotLayout(series, true);
  // Equal axes: the same data units per pixel on x and y.
  EXPECT_NEAR((L.x_max - L.x_min) / L.width_px, (L.y_max - L.y_min) / L.height_px, 1e-12);
  for (int k = 0; k < 200; k += 25) {
    EXPECT_TRUE(ColourNear(img, L.ToPixel(a.x[k], a.y[k]), a.rgb)) << "circle point " << k;
  }
  // The solid circle is continuous: every sample has its colour; the dashed line has gaps.
  size_t b_hits = 0;
  for (int k = 5; k < 195; ++k) b_hits += ColourNear(img, L.ToPixel(b.x[k], b.y[k]), b.rgb, 1);
  EXPECT_GT(b_hits, 80u);
  EXPECT_LT(b_hits, 185u);
  // Far from any series (the data-area corner opposite the data) the page is background or grid.
  const auto empty_px =
      L.ToPixel(L.x_min + 0.02 * (L.x_max - L.x_min), L.y_max - 0.3 * (L.y_max - L.y_min));
  const cv::Vec3b bg =
      img.at<cv::Vec3b>(static_cast<int>(empty_px[1]), static_cast<int>(empty_px[0]));
  EXPECT_GT(bg[0] + bg[1] + bg[2], 3 * 200);
  // Text (title, tick numbers) is drawn in dark grey above the data area and left of it.
  const cv::Mat title_strip = img(cv::Rect(0, 0, img.cols, L.top_px));
  const cv::Mat tick_strip = img(cv::Rect(0, L.top_px, L.left_px - 8, L.height_px));
  EXPECT_GT(CountColour(title_strip, {40, 40, 40}), 100u);
  EXPECT_GT(CountColour(tick_strip, {40, 40, 40}), 100u);
}

TEST(PlotPng, FlatEmptyAndBrokenSeriesDoNotCrash) {
  const std::string dir = TempDir("edge");
  Series flat{"flat", PaletteColor(2), {0, 1, 2, 3}, {5, 5, 5, 5}, false};
  Series gap{"with gap", PaletteColor(3), {0, 1, NAN, 2, 3}, {1, 2, NAN, 3, 4}, false};
  Series single{"one point", PaletteColor(4), {1.5}, {4.5}, false};
  LinePlotPng(dir + "/edge.png", "edge cases", "t", "v", {flat, gap, single}, false);
  LinePlotPng(dir + "/empty.png", "no data", "t", "v", {}, false);
  for (const char* f : {"/edge.png", "/empty.png"}) {
    const cv::Mat img = cv::imread(dir + f);
    ASSERT_FALSE(img.empty()) << f;
    EXPECT_EQ(img.cols, kPlotWidthPx);
  }
  const cv::Mat img = cv::imread(dir + "/edge.png");
  const PlotLayout L = ComputeLinePlotLayout({flat, gap, single}, false);
  EXPECT_TRUE(ColourNear(img, L.ToPixel(1.5, 4.5), single.rgb));  // marker for the lone point
  EXPECT_TRUE(ColourNear(img, L.ToPixel(2.0, 5.0), flat.rgb));
  // The NaN breaks the line: halfway between (1, 2) and (2, 3) nothing of that colour.
  EXPECT_FALSE(ColourNear(img, L.ToPixel(1.5, 2.5), gap.rgb, 1));
  Series bad{"bad", PaletteColor(0), {0, 1}, {0}, false};
  EXPECT_THROW(LinePlotPng(dir + "/bad.png", "", "", "", {bad}, false), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir + "/bad.png"));
  EXPECT_THROW(LinePlotPng("/nonexistent_dir/x.png", "", "", "", {flat}, false),
               std::runtime_error);
}

TEST(PlotPng, BarChartHasOneBarPerSeriesAndGroup) {
  const std::string dir = TempDir("bar");
  const std::vector<std::string> groups = {"corridor_loop_1", "corridor_loop_2", "room"};
  std::vector<Series> bars = {{"odometry", PaletteColor(0), {}, {0.40, 0.55, 0.30}, false},
                              {"kf", PaletteColor(1), {}, {0.20, 0.25, 0.15}, false},
                              {"window", PaletteColor(2), {}, {0.10, 0.12, NAN}, false}};
  const std::string path = dir + "/bars.png";
  BarChartPng(path, "ATE per mode", "ATE RMSE [m]", groups, bars);
  const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, kPlotWidthPx);
  EXPECT_EQ(img.rows, kPlotHeightPx);
  // Bar areas are proportional to the values (same width for all bars).
  const double a0 = static_cast<double>(CountColour(img, bars[0].rgb));
  const double a1 = static_cast<double>(CountColour(img, bars[1].rgb));
  const double a2 = static_cast<double>(CountColour(img, bars[2].rgb));
  EXPECT_NEAR(a1 / a0, (0.20 + 0.25 + 0.15) / (0.40 + 0.55 + 0.30), 0.05);
  EXPECT_NEAR(a2 / a0, (0.10 + 0.12) / (0.40 + 0.55 + 0.30), 0.05);
  bars[0].y.pop_back();
  EXPECT_THROW(BarChartPng(path, "", "", groups, bars), std::invalid_argument);
}

TEST(PlotPng, ManyGroupsWithLongNamesStillRender) {
  const std::string dir = TempDir("many");
  std::vector<std::string> groups;
  std::vector<Series> bars;
  for (int m = 0; m < 4; ++m)
    bars.push_back({"mode " + std::to_string(m), PaletteColor(m), {}, {}, false});
  for (int g = 0; g < 12; ++g) {
    groups.push_back("corridor_loop_wheel_slip_seed" + std::to_string(g));
    for (int m = 0; m < 4; ++m)
      bars[m].y.push_back(m == 3 && g == 4 ? NAN : 0.05 * (g + 1) / (m + 1));
  }
  BarChartPng(dir + "/many.png", "ATE per mode and run", "ATE RMSE [m]", groups, bars);
  const cv::Mat img = cv::imread(dir + "/many.png");
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, kPlotWidthPx);
  for (int m = 0; m < 4; ++m) EXPECT_GT(CountColour(img, bars[m].rgb), 200u) << m;
}

TEST(PlotPng, TrajectoryPlotsWriteBothFiles) {
  const std::string dir = TempDir("traj");
  std::vector<StampedPose> gt, est;
  for (int k = 0; k < 300; ++k) {
    StampedPose p;
    p.stamp = 5.0 + 0.05 * k;
    p.pose.translation() = Eigen::Vector3d(std::cos(0.02 * k) * 3, std::sin(0.02 * k) * 2, 0);
    gt.push_back(p);
    p.pose.translation() += Eigen::Vector3d(0.001 * k, 0.0, 0.0);
    est.push_back(p);
  }
  const eval::TrajectoryErrors e = eval::EvaluateTrajectory(gt, est, {});
  TrajectoryPlotsPng(dir + "/run.png", e, "window");
  EXPECT_EQ(ErrorPlotPath(dir + "/run.png"), dir + "/run_error.png");
  for (const char* f : {"/run.png", "/run_error.png"}) {
    const cv::Mat img = cv::imread(dir + f);
    ASSERT_FALSE(img.empty()) << f;
    EXPECT_EQ(img.rows, kPlotHeightPx);
    EXPECT_GT(CountColour(img, PaletteColor(1)), 500u) << f;
  }
}

}  // namespace
}  // namespace tofslam::plot
