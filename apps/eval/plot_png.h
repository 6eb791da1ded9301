// Small PNG plots for reports (benchmark tables, trajectory_eval --plot): line plots (top-down
// trajectories, error over time) and grouped bar charts, drawn with OpenCV (anti-aliased lines and
// Hershey text) and written atomically. No OpenCV type appears here.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace tofslam::plot {

struct Series {
  std::string name;  // legend entry (empty: not in the legend)
  std::array<uint8_t, 3> rgb{{0, 114, 189}};
  std::vector<double> x, y;  // same length; a non-finite value breaks the line
  bool dashed = false;
};

// A colour-blind-safe palette (Okabe & Ito) for series k.
std::array<uint8_t, 3> PaletteColor(size_t k);

constexpr int kPlotWidthPx = 1200;
constexpr int kPlotHeightPx = 900;

// Where the data area of a line plot lies and which data range it shows (so tests and callers
// can map data to pixels).
struct PlotLayout {
  int left_px = 0, top_px = 0, width_px = 0, height_px = 0;  // data area inside the axes box
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  double x_tick = 0.1, y_tick = 0.1;  // tick spacing, data units
  // Pixel coordinates (column, row; sub-pixel) of a data point.
  std::array<double, 2> ToPixel(double x, double y) const;
};

// The layout LinePlotPng uses for these series: data range padded by 4 %, "nice" ticks
// (1, 2, 5 x 10^k), and with equal_axes one metre is the same number of pixels on both axes.
PlotLayout ComputeLinePlotLayout(const std::vector<Series>& series, bool equal_axes);

// Line plot of every series with axes, ticks with numbers, grid, legend and title, 1200x900 px.
// Throws std::invalid_argument when a series has x and y of different lengths and
// std::runtime_error (naming the path) when the file cannot be written.
void LinePlotPng(const std::string& path, const std::string& title, const std::string& x_label,
                 const std::string& y_label, const std::vector<Series>& series,
                 bool equal_axes /* for top-down trajectories */);

// Grouped bar chart: one cluster per group, one bar per series in each cluster; bars[k].y[g] is
// the value of series k in group g (x is ignored; a non-finite value draws no bar). Same errors.
void BarChartPng(const std::string& path, const std::string& title, const std::string& y_label,
                 const std::vector<std::string>& groups, const std::vector<Series>& bars);

}  // namespace tofslam::plot
