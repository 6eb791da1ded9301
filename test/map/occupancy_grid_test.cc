// The 2D grid projected from a voxel map of a synthetic room corner seen from a known pose: the
// wall's cells occupied, the floor in front free (floor hits are below the band), behind the wall
// unknown; the map_server files read back to the same grid; bad files are clear errors.
#include "map/occupancy_grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "map/occupancy_grid_io.h"
#include "sensors/input_error.h"
#include "test/temp_dir.h"

namespace tofslam::map {
namespace {

namespace fs = std::filesystem;

// The camera at (0, 0, 0.5) looking along world +x, tilted down 10 degrees, so that the lower
// rows hit the floor z = 0 and the upper rows the wall x = 3.02 (up to 0.76 m high).
Eigen::Isometry3d Camera() {
  Eigen::Matrix3d R_world_optical;
  R_world_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix() *
               R_world_optical;
  T.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
  return T;
}

constexpr double kWallX = 3.02;

// Ray-casts a 64 x 48 camera (about 40 x 30 degrees) against the floor and the wall.
PointCloud SceneCloud(const Eigen::Isometry3d& T_world_cam) {
  PointCloud cloud;
  const double fx = 32.0 / std::tan(20.0 * M_PI / 180.0), fy = 24.0 / std::tan(15.0 * M_PI / 180.0);
  for (int v = 0; v < 48; ++v) {
    for (int u = 0; u < 64; ++u) {
      const Eigen::Vector3d ray_cam((u + 0.5 - 32.0) / fx, (v + 0.5 - 24.0) / fy, 1.0);
      const Eigen::Vector3d d = T_world_cam.linear() * ray_cam, o = T_world_cam.translation();
      double t = (kWallX - o.x()) / d.x();               // the wall
      if (d.z() < 0.0) t = std::min(t, -o.z() / d.z());  // the floor, if nearer
      cloud.points.push_back((ray_cam * t).cast<float>());
    }
  }
  return cloud;
}

ColorVoxelMap SceneMap() {
  ColorVoxelMap map(VoxelMapConfig{});
  map.Insert(SceneCloud(Camera()), Camera());
  return map;
}

TEST(OccupancyGrid, WallOccupiedFloorFreeBehindUnknown) {
  const ColorVoxelMap map = SceneMap();
  const OccupancyGrid grid = BuildOccupancyGrid(map, OccupancyGridConfig{});
  ASSERT_GT(grid.width, 10);
  EXPECT_DOUBLE_EQ(grid.resolution_m, 0.05);
  // The wall's cells (x in [3.00, 3.05)) along the central view line are occupied, the cells in
  // front of it free (the floor hits at z = 0 are below the 0.15 m band), behind it unknown.
  for (double y = -0.3; y <= 0.3; y += 0.05) {
    EXPECT_EQ(grid.AtWorld({kWallX, y}), OccupancyGrid::kOccupied) << y;
    EXPECT_EQ(grid.AtWorld({2.5, y}), OccupancyGrid::kFree) << y;
    EXPECT_EQ(grid.AtWorld({3.3, y}), OccupancyGrid::kUnknown) << y;
  }
  // Nothing occupied away from the wall: the floor is not an obstacle.
  for (int y = 0; y < grid.height; ++y) {
    for (int x = 0; x < grid.width; ++x) {
      if (grid.At(x, y) == OccupancyGrid::kOccupied) {
        EXPECT_NEAR(grid.CellCenter(x, y).x(), kWallX, 0.051) << x << "," << y;
      }
    }
  }
  // A band that contains the floor makes it an obstacle.
  OccupancyGridConfig low;
  low.z_min_m = -0.1;
  EXPECT_GT(BuildOccupancyGrid(map, low).Count(OccupancyGrid::kOccupied),
            grid.Count(OccupancyGrid::kOccupied) + 20);
}

TEST(OccupancyGrid, CoarserCellsAndEmptyMap) {
  const ColorVoxelMap map = SceneMap();
  OccupancyGridConfig c;
  c.resolution_m = 0.2;
  const OccupancyGrid coarse = BuildOccupancyGrid(map, c);
  EXPECT_DOUBLE_EQ(coarse.resolution_m, 0.2);
  EXPECT_EQ(coarse.AtWorld({kWallX, 0.0}), OccupancyGrid::kOccupied);
  EXPECT_EQ(coarse.AtWorld({2.0, 0.0}), OccupancyGrid::kFree);
  const OccupancyGrid empty =
      BuildOccupancyGrid(ColorVoxelMap(VoxelMapConfig{}), OccupancyGridConfig{});
  EXPECT_EQ(empty.width * empty.height, 0);
  c.z_max_m = c.z_min_m;
  EXPECT_THROW(BuildOccupancyGrid(map, c), std::invalid_argument);
  EXPECT_NE(c.Validate().find("z_max_m"), std::string::npos);
}

TEST(OccupancyGridIo, MapServerFilesReadBackToTheSameGrid) {
  const OccupancyGrid grid = BuildOccupancyGrid(SceneMap(), OccupancyGridConfig{});
  const std::string dir = testing::MakeTempDir("grid");
  WriteMapServerGrid(grid, dir + "/g.pgm", dir + "/g.yaml");
  const OccupancyGrid back = ReadMapServerGrid(dir + "/g.yaml");
  EXPECT_EQ(back.width, grid.width);
  EXPECT_EQ(back.height, grid.height);
  EXPECT_NEAR(back.resolution_m, grid.resolution_m, 1e-12);
  EXPECT_NEAR((back.origin_m - grid.origin_m).norm(), 0.0, 1e-9);
  EXPECT_EQ(back.cells, grid.cells);
  // The PGM is what map_server expects: row 0 is the top (largest y).
  std::ifstream pgm(dir + "/g.pgm", std::ios::binary);
  std::string magic;
  pgm >> magic;
  EXPECT_EQ(magic, "P5");
  RenderOccupancyGridPng(grid, {{"path", {{255, 0, 0}}, {{0, 0, 0}, {1, 0, 0}}}}, "test",
                         dir + "/g.png");
  EXPECT_GT(fs::file_size(dir + "/g.png"), 500u);
}

TEST(OccupancyGridIo, BadFilesAreClearErrors) {
  const OccupancyGrid grid = BuildOccupancyGrid(SceneMap(), OccupancyGridConfig{});
  const std::string dir = testing::MakeTempDir("grid-bad");
  WriteMapServerGrid(grid, dir + "/g.pgm", dir + "/g.yaml");
  // A truncated image names the image.
  fs::resize_file(dir + "/g.pgm", fs::file_size(dir + "/g.pgm") / 2);
  try {
    ReadMapServerGrid(dir + "/g.yaml");
    FAIL() << "truncated PGM accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), dir + "/g.pgm");
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  // A mistyped key names file, line and key.
  std::ofstream(dir + "/bad.yaml")
      << "image: g.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegat: 0\n";
  try {
    ReadMapServerGrid(dir + "/bad.yaml");
    FAIL() << "unknown key accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 4);
    EXPECT_NE(std::string(e.what()).find("negat"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadMapServerGrid(dir + "/missing.yaml"), InputError);
}

}  // namespace
}  // namespace tofslam::map
