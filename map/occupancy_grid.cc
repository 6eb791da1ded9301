#include "map/occupancy_grid.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tofslam::map {
namespace {

// A known map node in the height band, reduced to its footprint on the floor.
struct Footprint {
  Eigen::Vector2d min_m, max_m;
  bool occupied = false;
};

std::vector<Footprint> FootprintsInBand(const ColorVoxelMap& map, const OccupancyGridConfig& c) {
  std::vector<Footprint> footprints;
  map.ForEachKnownNode([&](const Eigen::Vector3d& center, double size, bool occupied) {
    const double half = 0.5 * size;
    if (center.z() + half <= c.z_min_m || center.z() - half >= c.z_max_m) return;
    footprints.push_back(
        {center.head<2>().array() - half, center.head<2>().array() + half, occupied});
  });
  return footprints;
}

// Cells [first, last] along one axis that a footprint [lo, hi] overlaps (a tolerance keeps
// voxel-aligned edges from touching the neighbouring cell).
void CellRange(double lo, double hi, double origin, double cell, int* first, int* last) {
  constexpr double kEps = 1e-6;
  *first = static_cast<int>(std::floor((lo - origin) / cell + kEps));
  *last = static_cast<int>(std::ceil((hi - origin) / cell - kEps)) - 1;
}

}  // namespace

std::string OccupancyGridConfig::Validate() const {
  if (!std::isfinite(z_min_m) || !std::isfinite(z_max_m) || !(z_max_m > z_min_m)) {
    return "z_max_m must be finite and greater than z_min_m";
  }
  if (!(resolution_m == 0.0 || (resolution_m >= 0.01 && resolution_m <= 10.0))) {
    return "resolution_m must be 0 (the map's) or in [0.01, 10]";
  }
  return {};
}

int8_t OccupancyGrid::AtWorld(const Eigen::Vector2d& p_m) const {
  const Eigen::Vector2d cell = (p_m - origin_m) / resolution_m;
  const int x = static_cast<int>(std::floor(cell.x()));
  const int y = static_cast<int>(std::floor(cell.y()));
  if (x < 0 || y < 0 || x >= width || y >= height) return kUnknown;
  return At(x, y);
}

Eigen::Vector2d OccupancyGrid::CellCenter(int x, int y) const {
  return origin_m + resolution_m * Eigen::Vector2d(x + 0.5, y + 0.5);
}

size_t OccupancyGrid::Count(int8_t value) const {
  return static_cast<size_t>(std::count(cells.begin(), cells.end(), value));
}

OccupancyGrid BuildOccupancyGrid(const ColorVoxelMap& map, const OccupancyGridConfig& config) {
  const std::string error = config.Validate();
  if (!error.empty()) throw std::invalid_argument("OccupancyGridConfig: " + error);
  OccupancyGrid grid;
  grid.resolution_m = config.resolution_m > 0.0 ? config.resolution_m : map.config().resolution_m;
  const std::vector<Footprint> footprints = FootprintsInBand(map, config);
  if (footprints.empty()) return grid;

  // Bounds, with the origin on a multiple of the cell size (voxel columns map onto cells).
  Eigen::Vector2d lo = footprints.front().min_m, hi = footprints.front().max_m;
  for (const Footprint& f : footprints) {
    lo = lo.cwiseMin(f.min_m);
    hi = hi.cwiseMax(f.max_m);
  }
  const double cell = grid.resolution_m;
  grid.origin_m = (lo / cell).array().floor().matrix() * cell;
  grid.width = static_cast<int>(std::ceil((hi.x() - grid.origin_m.x()) / cell - 1e-6));
  grid.height = static_cast<int>(std::ceil((hi.y() - grid.origin_m.y()) / cell - 1e-6));
  grid.cells.assign(static_cast<size_t>(grid.width) * grid.height, OccupancyGrid::kUnknown);

  // Occupied wins over free: anything in the band blocks the robot.
  for (const Footprint& f : footprints) {
    int x0, x1, y0, y1;
    CellRange(f.min_m.x(), f.max_m.x(), grid.origin_m.x(), cell, &x0, &x1);
    CellRange(f.min_m.y(), f.max_m.y(), grid.origin_m.y(), cell, &y0, &y1);
    x0 = std::max(x0, 0), y0 = std::max(y0, 0);
    x1 = std::min(x1, grid.width - 1), y1 = std::min(y1, grid.height - 1);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        int8_t& c = grid.cells[static_cast<size_t>(y) * grid.width + x];
        if (f.occupied) {
          c = OccupancyGrid::kOccupied;
        } else if (c == OccupancyGrid::kUnknown) {
          c = OccupancyGrid::kFree;
        }
      }
    }
  }
  return grid;
}

}  // namespace tofslam::map
