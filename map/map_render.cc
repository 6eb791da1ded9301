#include "map/map_render.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "sensors/io/image_io.h"

namespace tofslam::map {

namespace {

// A world -> image projection: image right = u_axis, image up = v_axis; of the voxels falling
// into one pixel the one with the smallest depth (depth_axis · p) is shown.
struct View {
  Eigen::Vector3d u_axis, v_axis, depth_axis;
  std::string description;
  bool top_down = true;
  double max_depth_m = std::numeric_limits<double>::infinity();  // slab: voxels nearer than this
};

// Page layout in pixels.
constexpr int kLeft = 70, kRight = 20, kTitleBand = 90, kBottom = 64;
constexpr int kMinCanvasWidth = 900, kMinPlotHeight = 240;
const cv::Scalar kBlack(0, 0, 0), kFree(222, 222, 222), kGrid(190, 190, 190), kWhite(255, 255, 255);

// 1, 2 or 5 times a power of ten, not above x.
double NiceStep(double x) {
  if (!(x > 0.0)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  for (double m : {5.0, 2.0, 1.0}) {
    if (m * p <= x) return m * p;
  }
  return p;
}

std::string FormatMetres(double m) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g m", m);
  return buf;
}

// Uncoloured voxels (no coloured point ever fell into them; white in map.ply / map.ot, OctoMap's
// "no colour") are drawn in one marker colour, the same as the browser view's, and named in the
// legend, so a picture never passes them off as measured colour.
const cv::Scalar kUncolored(255, 0, 255);

cv::Scalar ToScalar(const std::array<uint8_t, 3>& rgb) {
  return cv::Scalar(rgb[0], rgb[1], rgb[2]);
}

// The occupied voxels the view shows: below z_max_m and within the view's slab.
std::vector<OccupiedVoxel> VisibleVoxels(const ColorVoxelMap& map, const MapRenderOptions& options,
                                         const View& view) {
  std::vector<OccupiedVoxel> voxels = map.OccupiedVoxels();
  voxels.erase(std::remove_if(voxels.begin(), voxels.end(),
                              [&](const OccupiedVoxel& v) {
                                return v.center_m.z() - 0.5 * v.size_m > options.z_max_m ||
                                       view.depth_axis.dot(v.center_m) > view.max_depth_m;
                              }),
               voxels.end());
  return voxels;
}

// Where everything is on the page: the (u, v) extent of voxels and trajectories with a margin,
// metres per pixel, the plot's size and offset, the canvas size.
struct Layout {
  Eigen::Vector2d lo, hi;
  double mpp = 1.0;
  int top = 0, x_off = 0, plot_w = 0, plot_h = 0, width = 0, height = 0, legend_w = 0, legend_h = 0;

  cv::Point2d ToPx(const View& view, const Eigen::Vector3d& p) const {
    return cv::Point2d(x_off + (view.u_axis.dot(p) - lo.x()) / mpp,
                       top + (hi.y() - view.v_axis.dot(p)) / mpp);
  }
  // The pixels a voxel (or free node) of edge `size` at c covers, clipped to the plot.
  cv::Rect Footprint(const View& view, const Eigen::Vector3d& c, double size) const {
    const cv::Point2d p = ToPx(view, c);
    const double half = 0.5 * size / mpp;
    const int x0 = static_cast<int>(std::floor(p.x - half)),
              y0 = static_cast<int>(std::floor(p.y - half));
    const int x1 = std::max(x0 + 1, static_cast<int>(std::ceil(p.x + half)));
    const int y1 = std::max(y0 + 1, static_cast<int>(std::ceil(p.y + half)));
    return cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(x_off, top, plot_w, plot_h);
  }
};

using LegendEntries = std::vector<std::pair<std::string, cv::Scalar>>;

// Legend entries, drawn in the header band right of the title so they never hide the map.
LegendEntries Legend(const std::vector<TrajectoryOverlay>& trajectories,
                     const MapRenderOptions& options, const std::vector<OccupiedVoxel>& voxels) {
  LegendEntries entries;
  for (const TrajectoryOverlay& t : trajectories)
    entries.emplace_back(t.name + " (dot: start)", ToScalar(t.rgb));
  if (options.show_free_space) entries.emplace_back("free space", kFree);
  entries.emplace_back("occupied voxels: their colour", cv::Scalar(120, 60, 30));
  const size_t uncolored = static_cast<size_t>(std::count_if(
      voxels.begin(), voxels.end(), [](const OccupiedVoxel& v) { return !v.colored; }));
  if (uncolored > 0) entries.emplace_back("no colour measured (white in .ply/.ot)", kUncolored);
  return entries;
}

// The (u, v) extent of voxels and trajectories, padded; a unit square when there is nothing.
void Extent(const std::vector<OccupiedVoxel>& voxels,
            const std::vector<TrajectoryOverlay>& trajectories, const View& view,
            Eigen::Vector2d* lo, Eigen::Vector2d* hi) {
  *lo = Eigen::Vector2d(1e300, 1e300);
  *hi = Eigen::Vector2d(-1e300, -1e300);
  auto grow = [&](const Eigen::Vector3d& p, double half) {
    const Eigen::Vector2d q(view.u_axis.dot(p), view.v_axis.dot(p));
    *lo = lo->cwiseMin((q.array() - half).matrix());
    *hi = hi->cwiseMax((q.array() + half).matrix());
  };
  for (const OccupiedVoxel& v : voxels) grow(v.center_m, 0.5 * v.size_m);
  for (const TrajectoryOverlay& t : trajectories)
    for (const Eigen::Vector3d& p : t.positions_m)
      if (p.allFinite()) grow(p, 0.0);
  if (!(lo->x() <= hi->x() && lo->y() <= hi->y())) {
    *lo = Eigen::Vector2d(-1, -1);
    *hi = Eigen::Vector2d(1, 1);
  }
  const double pad = 0.03 * (*hi - *lo).maxCoeff() + 0.1;
  lo->array() -= pad;
  hi->array() += pad;
}

// Metres per pixel from the target width, coarsened when the picture would get too tall; flat
// views (the side view) get some room.
Layout PageLayout(const std::vector<OccupiedVoxel>& voxels,
                  const std::vector<TrajectoryOverlay>& trajectories, const View& view,
                  const LegendEntries& entries, const std::string& title,
                  const MapRenderOptions& options) {
  Layout L;
  Extent(voxels, trajectories, view, &L.lo, &L.hi);
  int legend_text_w = 0, base = 0;
  for (const auto& e : entries) {
    legend_text_w = std::max(
        legend_text_w, cv::getTextSize(e.first, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &base).width);
  }
  L.legend_w = legend_text_w + 52;
  L.legend_h = 22 * static_cast<int>(entries.size()) + 10;
  L.top = std::max(kTitleBand, L.legend_h + 16);
  const int title_w = cv::getTextSize(title, cv::FONT_HERSHEY_SIMPLEX, 0.85, 2, &base).width + 24;
  const int target_plot_w = std::max(200, options.target_width_px - kLeft - kRight);
  const int max_plot_h = std::max(kMinPlotHeight, options.max_height_px - L.top - kBottom);
  Eigen::Vector2d& lo = L.lo;
  Eigen::Vector2d& hi = L.hi;
  L.mpp = (hi.x() - lo.x()) / target_plot_w;
  if ((hi.y() - lo.y()) / L.mpp > max_plot_h) L.mpp = (hi.y() - lo.y()) / max_plot_h;
  if ((hi.y() - lo.y()) / L.mpp < kMinPlotHeight) {
    const double grow_v = 0.5 * (kMinPlotHeight * L.mpp - (hi.y() - lo.y()));
    lo.y() -= grow_v;
    hi.y() += grow_v;
  }
  L.plot_w = static_cast<int>(std::ceil((hi.x() - lo.x()) / L.mpp));
  L.plot_h = static_cast<int>(std::ceil((hi.y() - lo.y()) / L.mpp));
  L.width = std::max(
      {kMinCanvasWidth, L.plot_w + kLeft + kRight, std::max(title_w, 460) + L.legend_w + kRight});
  L.height = L.plot_h + L.top + kBottom;
  L.x_off = kLeft + (L.width - kLeft - kRight - L.plot_w) / 2;  // centre narrow plots
  return L;
}

// Known free space, under everything else.
void DrawFreeSpace(const ColorVoxelMap& map, const MapRenderOptions& options, const View& view,
                   const Layout& L, cv::Mat* img) {
  map.ForEachKnownNode([&](const Eigen::Vector3d& c, double size, bool occupied) {
    if (occupied || c.z() - 0.5 * size > options.z_max_m) return;
    if (view.depth_axis.dot(c) > view.max_depth_m) return;
    const cv::Rect r = L.Footprint(view, c, size);
    if (r.area() > 0) (*img)(r).setTo(kFree);
  });
}

// A grid at a round step, labelled on the margins; returns the step (metres).
double DrawGrid(const Layout& L, cv::Mat* img) {
  const double grid = NiceStep((L.hi.x() - L.lo.x()) / 6.0);
  for (double u = std::ceil(L.lo.x() / grid) * grid; u <= L.hi.x(); u += grid) {
    const int x = static_cast<int>(std::lround(L.x_off + (u - L.lo.x()) / L.mpp));
    cv::line(*img, {x, L.top}, {x, L.top + L.plot_h - 1}, kGrid, 1);
    cv::putText(*img, FormatMetres(std::abs(u) < 1e-9 ? 0.0 : u), {x - 14, L.top + L.plot_h + 16},
                cv::FONT_HERSHEY_SIMPLEX, 0.4, kBlack, 1, cv::LINE_AA);
  }
  for (double v = std::ceil(L.lo.y() / grid) * grid; v <= L.hi.y(); v += grid) {
    const int y = static_cast<int>(std::lround(L.top + (L.hi.y() - v) / L.mpp));
    cv::line(*img, {L.x_off, y}, {L.x_off + L.plot_w - 1, y}, kGrid, 1);
    cv::putText(*img, FormatMetres(std::abs(v) < 1e-9 ? 0.0 : v),
                {std::max(2, L.x_off - 64), y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, kBlack, 1,
                cv::LINE_AA);
  }
  return grid;
}

// Occupied voxels: per pixel the nearest voxel (or the average of all), then the plot's frame.
void DrawVoxels(const std::vector<OccupiedVoxel>& voxels, const MapRenderOptions& options,
                const View& view, const Layout& L, cv::Mat* img) {
  std::vector<float> best(static_cast<size_t>(L.plot_w) * L.plot_h,
                          std::numeric_limits<float>::infinity());
  std::vector<std::array<uint32_t, 4>> sums(best.size(), {0, 0, 0, 0});
  for (const OccupiedVoxel& v : voxels) {
    const cv::Scalar c = v.colored ? ToScalar(v.rgb) : kUncolored;
    const float depth = static_cast<float>(view.depth_axis.dot(v.center_m));
    const cv::Rect r = L.Footprint(view, v.center_m, v.size_m);
    for (int y = r.y; y < r.y + r.height; ++y) {
      for (int x = r.x; x < r.x + r.width; ++x) {
        const size_t i = static_cast<size_t>(y - L.top) * L.plot_w + (x - L.x_off);
        if (options.average_column_color) {
          sums[i][0] += static_cast<uint32_t>(c[0]);
          sums[i][1] += static_cast<uint32_t>(c[1]);
          sums[i][2] += static_cast<uint32_t>(c[2]);
          ++sums[i][3];
        } else if (depth < best[i]) {
          best[i] = depth;
          sums[i] = {static_cast<uint32_t>(c[0]), static_cast<uint32_t>(c[1]),
                     static_cast<uint32_t>(c[2]), 1};
        }
      }
    }
  }
  for (int y = 0; y < L.plot_h; ++y) {
    for (int x = 0; x < L.plot_w; ++x) {
      const auto& s = sums[static_cast<size_t>(y) * L.plot_w + x];
      if (s[3] == 0) continue;
      uint8_t* px = img->ptr<uint8_t>(y + L.top, x + L.x_off);
      for (int k = 0; k < 3; ++k) px[k] = static_cast<uint8_t>(s[k] / s[3]);
    }
  }
  cv::rectangle(*img, cv::Rect(L.x_off, L.top, L.plot_w, L.plot_h), kBlack, 1);
}

// Trajectories, the first given drawn last (on top); a dot marks the start.
void DrawTrajectories(const std::vector<TrajectoryOverlay>& trajectories, const View& view,
                      const Layout& L, cv::Mat* img) {
  for (auto it = trajectories.rbegin(); it != trajectories.rend(); ++it) {
    std::vector<cv::Point> line;
    for (const Eigen::Vector3d& p : it->positions_m) {
      if (!p.allFinite()) continue;
      const cv::Point2d q = L.ToPx(view, p);
      line.emplace_back(static_cast<int>(std::lround(q.x)), static_cast<int>(std::lround(q.y)));
    }
    if (line.empty()) continue;
    cv::polylines(*img, line, false, ToScalar(it->rgb), 2, cv::LINE_AA);
    cv::circle(*img, line.front(), 6, ToScalar(it->rgb), cv::FILLED, cv::LINE_AA);
    cv::circle(*img, line.front(), 6, kBlack, 1, cv::LINE_AA);
  }
}

// The legend top right in the header band (lines for the first `lines` entries, boxes after),
// and the scale bar bottom left under the plot.
void DrawLegendAndScale(const LegendEntries& entries, size_t lines, const Layout& L, cv::Mat* img) {
  const cv::Rect box(L.width - kRight - L.legend_w, 8, L.legend_w, L.legend_h);
  cv::rectangle(*img, box, kBlack, 1);
  for (size_t i = 0; i < entries.size(); ++i) {
    const int y = box.y + 18 + 22 * static_cast<int>(i);
    if (i < lines) {
      cv::line(*img, {box.x + 8, y - 5}, {box.x + 36, y - 5}, entries[i].second, 3, cv::LINE_AA);
    } else {
      cv::rectangle(*img, cv::Rect(box.x + 14, y - 12, 14, 14), entries[i].second, cv::FILLED);
      cv::rectangle(*img, cv::Rect(box.x + 14, y - 12, 14, 14), kBlack, 1);
    }
    cv::putText(*img, entries[i].first, {box.x + 44, y}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kBlack, 1,
                cv::LINE_AA);
  }
  const double bar_m = NiceStep(0.2 * (L.hi.x() - L.lo.x()));
  const int bar_px = static_cast<int>(std::lround(bar_m / L.mpp));
  const int bar_y = L.height - 18;
  cv::rectangle(*img, cv::Rect(L.x_off, bar_y - 6, bar_px, 6), kBlack, cv::FILLED);
  cv::line(*img, {L.x_off, bar_y - 12}, {L.x_off, bar_y}, kBlack, 2);
  cv::line(*img, {L.x_off + bar_px, bar_y - 12}, {L.x_off + bar_px, bar_y}, kBlack, 2);
  cv::putText(*img, FormatMetres(bar_m), {L.x_off + bar_px + 10, bar_y}, cv::FONT_HERSHEY_SIMPLEX,
              0.6, kBlack, 2, cv::LINE_AA);
}

ImageRgb8 Render(const ColorVoxelMap& map, const std::vector<TrajectoryOverlay>& trajectories,
                 const std::string& title, const MapRenderOptions& options, const View& view) {
  const std::vector<OccupiedVoxel> voxels = VisibleVoxels(map, options, view);
  const LegendEntries entries = Legend(trajectories, options, voxels);
  const Layout L = PageLayout(voxels, trajectories, view, entries, title, options);
  cv::Mat img(L.height, L.width, CV_8UC3, kWhite);  // RGB order throughout
  if (options.show_free_space) DrawFreeSpace(map, options, view, L, &img);
  const double grid = DrawGrid(L, &img);
  DrawVoxels(voxels, options, view, L, &img);
  DrawTrajectories(trajectories, view, L, &img);
  DrawLegendAndScale(entries, trajectories.size(), L, &img);
  // Title and a line saying what the picture shows.
  cv::putText(img, title, {12, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.85, kBlack, 2, cv::LINE_AA);
  char stats[160];
  std::snprintf(stats, sizeof(stats),
                "%.0f mm voxels, %zu occupied | grid %g m | %.1f mm per pixel",
                1000.0 * map.config().resolution_m, voxels.size(), grid, 1000.0 * L.mpp);
  cv::putText(img, view.description, {12, 54}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kBlack, 1,
              cv::LINE_AA);
  cv::putText(img, stats, {12, 76}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kBlack, 1, cv::LINE_AA);
  ImageRgb8 out(L.width, L.height);
  for (int y = 0; y < L.height; ++y)
    std::memcpy(out.px(0, y), img.ptr<uint8_t>(y), static_cast<size_t>(L.width) * 3);
  return out;
}

View TopDownView() {
  return {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitZ(),
          "top-down view (x right, y up; top voxel per cell)", true};
}

// Side view across the principal horizontal axis of the occupied voxels, seen from its right-hand
// side, so a long corridor fills the picture's width whatever its heading.
View SideView(const ColorVoxelMap& map, bool average, double slab_m) {
  const std::vector<OccupiedVoxel> voxels = map.OccupiedVoxels();
  Eigen::Vector2d a = Eigen::Vector2d::UnitX();
  if (voxels.size() >= 2) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const OccupiedVoxel& v : voxels) mean += v.center_m.head<2>();
    mean /= static_cast<double>(voxels.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const OccupiedVoxel& v : voxels) {
      const Eigen::Vector2d d = v.center_m.head<2>() - mean;
      cov += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    // Near-isotropic footprints (a square loop) keep x, so the view does not flip with noise.
    if (eig.eigenvalues()(1) > 1.2 * eig.eigenvalues()(0)) a = eig.eigenvectors().col(1);
    if (a.x() < -1e-9 || (std::abs(a.x()) <= 1e-9 && a.y() < 0)) a = -a;
    // Within 10 degrees of a world axis (a corridor built along x or y): use the axis itself.
    const double kSnap = std::cos(10.0 * M_PI / 180.0);
    if (std::abs(a.x()) > kSnap) a = Eigen::Vector2d::UnitX();
    if (std::abs(a.y()) > kSnap) a = Eigen::Vector2d::UnitY();
  }
  const Eigen::Vector3d u(a.x(), a.y(), 0.0);
  // With right = u and up = z the viewer looks along z x u: the nearest voxel has the smallest
  // coordinate along that axis.
  const Eigen::Vector3d away = Eigen::Vector3d::UnitZ().cross(u);
  // A slab: only voxels within slab_m of the nearest one along the viewing axis (by default the
  // nearer half of the map), so the far side of a loop does not show through the near one.
  double near = 1e300, far = -1e300;
  for (const OccupiedVoxel& v : voxels) {
    near = std::min(near, away.dot(v.center_m));
    far = std::max(far, away.dot(v.center_m));
  }
  const double slab = slab_m > 0.0 ? slab_m : 0.5 * (far - near) + 1e-6;
  char desc[200];
  std::snprintf(desc, sizeof(desc),
                "side view (right = %.2f x %+.2f y, up = z; %s per cell; the nearest %.1f m slab)",
                a.x(), a.y(), average ? "average" : "nearest voxel", voxels.empty() ? 0.0 : slab);
  View view{u, Eigen::Vector3d::UnitZ(), away, desc, false};
  if (!voxels.empty()) view.max_depth_m = near + slab;
  return view;
}

}  // namespace

ImageRgb8 RenderTopDown(const ColorVoxelMap& map,
                        const std::vector<TrajectoryOverlay>& trajectories,
                        const std::string& title, const MapRenderOptions& options) {
  View view = TopDownView();
  if (options.average_column_color)
    view.description = "top-down view (x right, y up; column average)";
  return Render(map, trajectories, title, options, view);
}

ImageRgb8 RenderSide(const ColorVoxelMap& map, const std::vector<TrajectoryOverlay>& trajectories,
                     const std::string& title, const MapRenderOptions& options) {
  return Render(map, trajectories, title, options,
                SideView(map, options.average_column_color, options.side_slab_m));
}

void RenderTopDownPng(const ColorVoxelMap& map, const std::vector<TrajectoryOverlay>& trajectories,
                      const std::string& title, const std::string& path,
                      const MapRenderOptions& options) {
  WriteColorImage(path, RenderTopDown(map, trajectories, title, options));
}

void RenderSidePng(const ColorVoxelMap& map, const std::vector<TrajectoryOverlay>& trajectories,
                   const std::string& title, const std::string& path,
                   const MapRenderOptions& options) {
  WriteColorImage(path, RenderSide(map, trajectories, title, options));
}

}  // namespace tofslam::map
