#include "map/occupancy_grid_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "sensors/atomic_file.h"
#include "sensors/input_error.h"
#include "sensors/io/image_io.h"
#include "sensors/yaml_fields.h"

namespace tofslam::map {
namespace {

namespace fs = std::filesystem;

// map_server's trinary pixel values (negate: 0): occupancy = (255 - p) / 255.
constexpr uint8_t kPgmOccupied = 0, kPgmFree = 254, kPgmUnknown = 205;
constexpr double kOccupiedThresh = 0.65, kFreeThresh = 0.196;

uint8_t PgmValue(int8_t cell) {
  if (cell == OccupancyGrid::kOccupied) return kPgmOccupied;
  if (cell == OccupancyGrid::kFree) return kPgmFree;
  return kPgmUnknown;
}

// Binary PGM (P5), maxval 255; returns the pixels row by row from the top.
std::vector<uint8_t> ReadPgm(const std::string& path, int* width, int* height) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open the grid image");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  size_t pos = 0;
  auto next_token = [&]() {
    while (pos < bytes.size()) {
      if (bytes[pos] == '#') {
        while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
      } else if (std::isspace(static_cast<unsigned char>(bytes[pos]))) {
        ++pos;
      } else {
        break;
      }
    }
    const size_t start = pos;
    while (pos < bytes.size() && !std::isspace(static_cast<unsigned char>(bytes[pos]))) ++pos;
    return bytes.substr(start, pos - start);
  };
  if (next_token() != "P5") throw InputError(path, 0, "not a binary PGM (P5) image");
  long w = 0, h = 0, maxval = 0;
  try {
    w = std::stol(next_token()), h = std::stol(next_token()), maxval = std::stol(next_token());
  } catch (const std::exception&) {
    throw InputError(path, 0, "malformed PGM header");
  }
  if (w <= 0 || h <= 0 || w > 100000 || h > 100000 || maxval != 255) {
    throw InputError(path, 0, "PGM header: want width, height in [1, 100000] and maxval 255");
  }
  ++pos;  // the single whitespace after maxval
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h);
  if (bytes.size() < pos || bytes.size() - pos < n)
    throw InputError(path, 0, "PGM image is truncated");
  *width = static_cast<int>(w), *height = static_cast<int>(h);
  return std::vector<uint8_t>(bytes.begin() + static_cast<std::ptrdiff_t>(pos),
                              bytes.begin() + static_cast<std::ptrdiff_t>(pos + n));
}

}  // namespace

void WriteMapServerGrid(const OccupancyGrid& grid, const std::string& pgm_path,
                        const std::string& yaml_path) {
  std::string pgm = "P5\n# tofslam occupancy grid, " + std::to_string(grid.resolution_m) +
                    " m/cell\n" + std::to_string(grid.width) + " " + std::to_string(grid.height) +
                    "\n255\n";
  const size_t header = pgm.size();
  pgm.resize(header + grid.cells.size());
  for (int y = 0; y < grid.height; ++y) {  // image row 0 is the grid's top (largest y)
    for (int x = 0; x < grid.width; ++x) {
      pgm[header + static_cast<size_t>(grid.height - 1 - y) * grid.width + x] =
          static_cast<char>(PgmValue(grid.At(x, y)));
    }
  }
  WriteFileAtomic(pgm_path, pgm);
  char yaml[512];
  std::snprintf(yaml, sizeof(yaml),
                "image: %s\nmode: trinary\nresolution: %.9g\norigin: [%.9g, %.9g, 0.0]\nnegate: 0\n"
                "occupied_thresh: %.9g\nfree_thresh: %.9g\n",
                fs::path(pgm_path).filename().string().c_str(), grid.resolution_m,
                grid.origin_m.x(), grid.origin_m.y(), kOccupiedThresh, kFreeThresh);
  WriteFileAtomic(yaml_path, yaml);
}

OccupancyGrid ReadMapServerGrid(const std::string& yaml_path) {
  YamlObject y(LoadYamlFile(yaml_path), yaml_path);
  std::string image, mode = "trinary";
  double occupied_thresh = kOccupiedThresh, free_thresh = kFreeThresh;
  int negate = 0;
  std::vector<double> origin;
  OccupancyGrid grid;
  y.Get("image", &image);
  y.Get("mode", &mode);
  y.Get("resolution", &grid.resolution_m);
  y.Get("origin", &origin);
  y.Get("negate", &negate);
  y.Get("occupied_thresh", &occupied_thresh);
  y.Get("free_thresh", &free_thresh);
  y.Finish();
  if (image.empty()) y.Fail("image", "missing (the grid's image file)");
  if (!(grid.resolution_m > 0.0 && std::isfinite(grid.resolution_m)))
    y.Fail("resolution", "must be > 0");
  if (origin.size() != 3) y.Fail("origin", "expected [x, y, yaw]");
  if (origin[2] != 0.0) y.Fail("origin", "a rotated grid (yaw != 0) is not supported");
  if (mode != "trinary") y.Fail("mode", "only trinary grids are read");
  if (!(free_thresh < occupied_thresh)) y.Fail("free_thresh", "must be below occupied_thresh");
  grid.origin_m = {origin[0], origin[1]};

  const fs::path image_path = fs::path(yaml_path).parent_path() / image;
  const std::vector<uint8_t> px = ReadPgm(image_path.string(), &grid.width, &grid.height);
  grid.cells.resize(px.size());
  for (int row = 0; row < grid.height; ++row) {
    for (int x = 0; x < grid.width; ++x) {
      const uint8_t p = px[static_cast<size_t>(row) * grid.width + x];
      const double occ = negate ? p / 255.0 : (255 - p) / 255.0;
      grid.cells[static_cast<size_t>(grid.height - 1 - row) * grid.width + x] =
          occ > occupied_thresh ? OccupancyGrid::kOccupied
          : occ < free_thresh   ? OccupancyGrid::kFree
                                : OccupancyGrid::kUnknown;
    }
  }
  return grid;
}

void RenderOccupancyGridPng(const OccupancyGrid& grid,
                            const std::vector<TrajectoryOverlay>& trajectories,
                            const std::string& title, const std::string& path) {
  constexpr int kMargin = 20, kHeader = 60, kFooter = 40;
  const int scale = std::clamp(1400 / std::max(grid.width, 1), 1, 8);  // pixels per cell
  const int plot_w = std::max(grid.width, 1) * scale, plot_h = std::max(grid.height, 1) * scale;
  const int width = std::max(plot_w + 2 * kMargin, 600), height = plot_h + kHeader + kFooter;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int y = 0; y < grid.height; ++y) {
    for (int x = 0; x < grid.width; ++x) {
      const uint8_t v = PgmValue(grid.At(x, y));
      cv::rectangle(
          img, cv::Rect(kMargin + x * scale, kHeader + (grid.height - 1 - y) * scale, scale, scale),
          cv::Scalar(v, v, v), cv::FILLED);
    }
  }
  auto to_px = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector2d c = (p.head<2>() - grid.origin_m) / grid.resolution_m * scale;
    return cv::Point(kMargin + static_cast<int>(std::lround(c.x())),
                     kHeader + plot_h - static_cast<int>(std::lround(c.y())));
  };
  for (const TrajectoryOverlay& t : trajectories) {
    std::vector<cv::Point> line;
    for (const Eigen::Vector3d& p : t.positions_m) line.push_back(to_px(p));
    const cv::Scalar colour(t.rgb[0], t.rgb[1], t.rgb[2]);
    cv::polylines(img, line, false, colour, 2, cv::LINE_AA);
  }
  const cv::Scalar black(0, 0, 0);
  cv::rectangle(img, cv::Rect(kMargin - 1, kHeader - 1, plot_w + 2, plot_h + 2), black, 1);
  const int bar_px = static_cast<int>(std::lround(scale / grid.resolution_m));  // 1 m
  cv::rectangle(img, cv::Rect(kMargin, height - 22, bar_px, 6), black, cv::FILLED);
  cv::putText(img, "1 m", {kMargin + bar_px + 8, height - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black,
              1, cv::LINE_AA);
  char stats[200];
  std::snprintf(stats, sizeof(stats),
                "%.0f mm cells: %zu occupied (black), %zu free (white), unknown grey",
                1000.0 * grid.resolution_m, grid.Count(OccupancyGrid::kOccupied),
                grid.Count(OccupancyGrid::kFree));
  cv::putText(img, title, {kMargin, 26}, cv::FONT_HERSHEY_SIMPLEX, 0.75, black, 2, cv::LINE_AA);
  cv::putText(img, stats, {kMargin, 48}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1, cv::LINE_AA);
  ImageRgb8 out(width, height);
  for (int y = 0; y < height; ++y)
    std::memcpy(out.px(0, y), img.ptr<uint8_t>(y), static_cast<size_t>(width) * 3);
  WriteColorImage(path, out);
}

}  // namespace tofslam::map
