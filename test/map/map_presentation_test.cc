// Map presentation for viewers: ReadOt gives back exactly the voxels and colours WriteOt saved;
// a measured colour is never pure white (white is "no colour" in .ot/.ply); pictures draw
// uncoloured voxels in the marker colour; the side view of a loop shows only its nearer half.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <optional>

#include "map/color_voxel_map.h"
#include "map/map_render.h"
#include "test/temp_dir.h"

namespace tofslam::map {
namespace {

namespace fs = std::filesystem;

// A wall patch `depth` ahead of a camera at `origin` looking along world `dir` (+x or +y), one
// colour (or none), as a cloud in the camera frame.
PointCloud Patch(double depth, std::optional<std::array<uint8_t, 3>> rgb) {
  PointCloud c;
  for (int v = -8; v <= 8; ++v) {
    for (int u = -12; u <= 12; ++u) {
      c.points.emplace_back(static_cast<float>(u * 0.02 * depth),
                            static_cast<float>(v * 0.02 * depth), static_cast<float>(depth));
      if (rgb) c.colors.push_back(*rgb);
    }
  }
  return c;
}

// Camera at `position` with its optical axis along world +y (x right = world +x, y down = -z).
Eigen::Isometry3d LookingAlongY(const Eigen::Vector3d& position, bool backwards = false) {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  if (backwards) R.col(2) *= -1, R.col(0) *= -1;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = position;
  return T;
}

std::string TempPath(const std::string& name) {
  static const std::string dir = testing::MakeTempDir("present");
  return dir + "/" + name;
}

TEST(MapPresentation, ReadOtGivesBackTheVoxelsAndColours) {
  ColorVoxelMap map{VoxelMapConfig{}};
  map.Insert(Patch(2.0, std::array<uint8_t, 3>{200, 40, 10}), LookingAlongY({0, 0, 1}));
  map.Insert(Patch(1.5, std::nullopt), LookingAlongY({3, 0, 1}));
  const std::string path = TempPath("a.ot");
  map.WriteOt(path);
  const ColorVoxelMap read = ColorVoxelMap::ReadOt(path);
  fs::remove(path);
  const auto a = map.OccupiedVoxelStates(), b = read.OccupiedVoxelStates();
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 100u);
  size_t colored = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].key, b[i].key);
    EXPECT_EQ(a[i].colored, b[i].colored);
    EXPECT_EQ(a[i].rgb, b[i].rgb);
    colored += a[i].colored;
  }
  EXPECT_GT(colored, 50u);
  EXPECT_LT(colored, a.size());
  EXPECT_DOUBLE_EQ(read.config().resolution_m, map.config().resolution_m);
  EXPECT_THROW(ColorVoxelMap::ReadOt(TempPath("missing.ot")), std::runtime_error);
}

TEST(MapPresentation, MeasuredWhiteIsNotNoColour) {
  ColorVoxelMap map{VoxelMapConfig{}};
  map.Insert(Patch(2.0, std::array<uint8_t, 3>{255, 255, 255}), LookingAlongY({0, 0, 1}));
  const auto voxels = map.OccupiedVoxelStates();
  ASSERT_FALSE(voxels.empty());
  for (const VoxelState& v : voxels) {
    EXPECT_TRUE(v.colored);
    EXPECT_NE(v.rgb, (std::array<uint8_t, 3>{255, 255, 255}));
  }
}

size_t Count(const ImageRgb8& img, std::array<uint8_t, 3> rgb) {
  size_t n = 0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) n += std::equal(rgb.begin(), rgb.end(), img.px(x, y));
  }
  return n;
}

TEST(MapPresentation, UncolouredVoxelsAreDrawnInTheMarkerColour) {
  ColorVoxelMap map{VoxelMapConfig{}};
  map.Insert(Patch(2.0, std::nullopt), LookingAlongY({0, 0, 1}));
  const ImageRgb8 top = RenderTopDown(map, {}, "uncoloured");
  EXPECT_GT(Count(top, {255, 0, 255}), 500u);
}

TEST(MapPresentation, SideViewShowsTheNearerHalfOnly) {
  // Two walls facing each other 4 m apart along y (red at y = 2, blue at y = 6), seen from
  // between them; the side view looks along +y (across the long x axis): only the red one.
  ColorVoxelMap map{VoxelMapConfig{}};
  for (double x = 0.0; x <= 12.0; x += 0.5) {
    map.Insert(Patch(1.0, std::array<uint8_t, 3>{220, 30, 30}), LookingAlongY({x, 1.0, 1}));
    map.Insert(Patch(1.0, std::array<uint8_t, 3>{30, 30, 220}), LookingAlongY({x, 7.0, 1}, true));
  }
  const ImageRgb8 side = RenderSide(map, {}, "two walls");
  const size_t red = Count(side, {220, 30, 30}), blue = Count(side, {30, 30, 220});
  EXPECT_GT(red + blue, 1000u);
  EXPECT_TRUE(red == 0 || blue == 0) << "red " << red << " blue " << blue;
}

}  // namespace
}  // namespace tofslam::map
