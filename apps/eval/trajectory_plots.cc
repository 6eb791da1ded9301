#include "apps/eval/trajectory_plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "apps/eval/plot_png.h"

namespace tofslam::plot {
namespace {

// Time gaps much longer than the usual spacing break the lines instead of bridging them.
double GapThreshold(const std::vector<double>& stamps) {
  if (stamps.size() < 2) return INFINITY;
  std::vector<double> dt;
  for (size_t k = 1; k < stamps.size(); ++k) dt.push_back(stamps[k] - stamps[k - 1]);
  std::nth_element(dt.begin(), dt.begin() + dt.size() / 2, dt.end());
  return std::max(0.5, 10.0 * dt[dt.size() / 2]);
}

void Append(Series& s, double x, double y, bool gap_before) {
  if (gap_before) {
    s.x.push_back(NAN);
    s.y.push_back(NAN);
  }
  s.x.push_back(x);
  s.y.push_back(y);
}

}  // namespace

std::string ErrorPlotPath(const std::string& path) {
  const std::string ext = ".png";
  if (path.size() >= ext.size() && path.compare(path.size() - ext.size(), ext.size(), ext) == 0) {
    return path.substr(0, path.size() - ext.size()) + "_error.png";
  }
  return path + "_error.png";
}

void TrajectoryPlotsPng(const std::string& path, const eval::TrajectoryErrors& errors,
                        const std::string& label) {
  const double gap_s = GapThreshold(errors.stamps);
  const double t0 = errors.stamps.empty() ? 0.0 : errors.stamps.front();
  Series gt{"ground truth", {40, 40, 40}, {}, {}, true};
  Series est{label, PaletteColor(1), {}, {}, false};
  Series err{"ATE " + label, PaletteColor(0), {}, {}, false};
  for (size_t k = 0; k < errors.stamps.size(); ++k) {
    const bool gap = k > 0 && errors.stamps[k] - errors.stamps[k - 1] > gap_s;
    const auto& g = errors.matched_gt[k].pose.translation();
    const auto& e = errors.aligned_estimate[k].pose.translation();
    Append(gt, g.x(), g.y(), gap);
    Append(est, e.x(), e.y(), gap);
    Append(err, errors.stamps[k] - t0, errors.ate_errors_m[k], gap);
  }
  char title[160];
  std::snprintf(title, sizeof(title), "%s vs ground truth (%s aligned, ATE RMSE %.4f m)",
                label.c_str(), errors.options.sim3 ? "Sim(3)" : "SE(3)", errors.ate_rmse_m);
  LinePlotPng(path, title, "x [m]", "y [m]", {gt, est}, true);

  char rmse_name[64];
  std::snprintf(rmse_name, sizeof(rmse_name), "RMSE %.4f m", errors.ate_rmse_m);
  Series rmse{rmse_name, PaletteColor(1), {}, {}, true};
  if (!errors.stamps.empty()) {
    rmse.x = {0.0, errors.stamps.back() - t0};
    rmse.y = {errors.ate_rmse_m, errors.ate_rmse_m};
  }
  LinePlotPng(ErrorPlotPath(path), "Absolute trajectory error over time: " + label, "time [s]",
              "translational error [m]", {err, rmse}, false);
}

}  // namespace tofslam::plot
