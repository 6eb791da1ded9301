// Exports of ColorVoxelMap read back through OctoMap's own readers (.bt as an OcTree, .ot as a
// ColorOcTree), a tiny PLY parser, atomic failure on unwritable folders, and the PNG renders.
#include <gtest/gtest.h>
#include <octomap/AbstractOcTree.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "map/color_voxel_map.h"
#include "map/map_render.h"
#include "sensors/atomic_file.h"
#include "sensors/io/image_io.h"
#include "test/temp_dir.h"

namespace tofslam::map {
namespace {

namespace fs = std::filesystem;

// Wall x = 2.02 m in front of a camera at (0, 0, 1) looking along world +x; left half of the image
// red, right half blue (the camera's x axis is world -y, so red is at y > 0).
PointCloud TwoColourWall(int width, int height) {
  PointCloud cloud;
  const double fx = (width / 2.0) / std::tan(20.0 * M_PI / 180.0);
  const double fy = (height / 2.0) / std::tan(15.0 * M_PI / 180.0);
  const double depth = 2.02;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      cloud.points.emplace_back(static_cast<float>((u + 0.5 - width / 2.0) / fx * depth),
                                static_cast<float>((v + 0.5 - height / 2.0) / fy * depth),
                                static_cast<float>(depth));
      cloud.colors.push_back(u < width / 2 ? std::array<uint8_t, 3>{220, 30, 30}
                                           : std::array<uint8_t, 3>{30, 30, 220});
    }
  }
  return cloud;
}

Eigen::Isometry3d CameraLookingAlongX() {
  Eigen::Matrix3d R_world_cam;
  R_world_cam << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_world_cam;
  T.translation() = Eigen::Vector3d(0.0, 0.0, 1.0);
  return T;
}

class VoxelMapExport : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tofslam_map_export_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    map_.Insert(TwoColourWall(64, 48), CameraLookingAlongX());
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  // Occupied leaves of an OctoMap tree, counting pruned nodes as all their leaves.
  template <typename Tree>
  static size_t OccupiedLeaves(const Tree& tree) {
    size_t n = 0;
    for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
      if (tree.isNodeOccupied(*it)) n += size_t{1} << (3 * (tree.getTreeDepth() - it.getDepth()));
    }
    return n;
  }

  fs::path dir_;
  ColorVoxelMap map_{VoxelMapConfig{}};
};

TEST_F(VoxelMapExport, BtLoadsAsPlainOcTreeWithTheSameOccupancy) {
  const std::string path = Path("map.bt");
  map_.WriteBt(path);
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(path));  // the reader octovis and octomap_server use
  EXPECT_DOUBLE_EQ(tree.getResolution(), 0.05);
  EXPECT_EQ(OccupiedLeaves(tree), map_.OccupiedVoxels().size());
  EXPECT_EQ(OccupiedLeaves(tree), map_.Stats().occupied_voxels);
  // Same occupancy voxel by voxel at a few probes.
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(2.02, 0.1, 1.0), Eigen::Vector3d(1.0, 0.0, 1.0),
                                   Eigen::Vector3d(2.5, 0.0, 1.0)}) {
    const octomap::OcTreeNode* node = tree.search(p.x(), p.y(), p.z());
    switch (map_.Query(p)) {
      case ColorVoxelMap::Occupancy::kUnknown:
        EXPECT_EQ(node, nullptr);
        break;
      case ColorVoxelMap::Occupancy::kFree:
        ASSERT_NE(node, nullptr);
        EXPECT_FALSE(tree.isNodeOccupied(node));
        break;
      case ColorVoxelMap::Occupancy::kOccupied:
        ASSERT_NE(node, nullptr);
        EXPECT_TRUE(tree.isNodeOccupied(node));
        break;
    }
  }
  // OcTree writes back the same header fields and data (only the comment lines may differ).
  std::ostringstream ours, octomaps;
  ours << std::ifstream(path, std::ios::binary).rdbuf();
  tree.writeBinaryConst(octomaps);
  const std::string a = ours.str(), b = octomaps.str();
  EXPECT_EQ(a.substr(a.find("\nid ")), b.substr(b.find("\nid ")));
}

TEST_F(VoxelMapExport, OtLoadsAsColorOcTreeWithColours) {
  const std::string path = Path("map.ot");
  map_.WriteOt(path);
  std::unique_ptr<octomap::AbstractOcTree> tree(octomap::AbstractOcTree::read(path));
  ASSERT_NE(tree, nullptr);
  EXPECT_EQ(tree->getTreeType(), "ColorOcTree");
  auto* color_tree = dynamic_cast<octomap::ColorOcTree*>(tree.get());
  ASSERT_NE(color_tree, nullptr);
  EXPECT_EQ(OccupiedLeaves(*color_tree), map_.OccupiedVoxels().size());
  const octomap::ColorOcTreeNode* red = color_tree->search(2.02, 0.3, 1.0);
  const octomap::ColorOcTreeNode* blue = color_tree->search(2.02, -0.3, 1.0);
  ASSERT_NE(red, nullptr);
  ASSERT_NE(blue, nullptr);
  EXPECT_EQ(red->getColor(), octomap::ColorOcTreeNode::Color(220, 30, 30));
  EXPECT_EQ(blue->getColor(), octomap::ColorOcTreeNode::Color(30, 30, 220));
}

// Minimal PLY reader: header lines, then `count` binary little-endian vertices of x y z float and
// r g b uchar.
struct PlyVertex {
  float x, y, z;
  uint8_t r, g, b;
};
std::vector<PlyVertex> ReadPly(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "ply");
  size_t count = 0;
  std::vector<std::string> properties;
  bool binary_le = false;
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format") binary_le = line == "format binary_little_endian 1.0";
    if (word == "element") {
      std::string name;
      ls >> name >> count;
      EXPECT_EQ(name, "vertex");
    }
    if (word == "property") properties.push_back(line);
  }
  EXPECT_TRUE(binary_le);
  EXPECT_EQ(properties, (std::vector<std::string>{"property float x", "property float y",
                                                  "property float z", "property uchar red",
                                                  "property uchar green", "property uchar blue"}));
  std::vector<PlyVertex> vertices(count);
  for (PlyVertex& v : vertices) {
    char buf[15];
    in.read(buf, sizeof(buf));
    std::memcpy(&v.x, buf, 4);
    std::memcpy(&v.y, buf + 4, 4);
    std::memcpy(&v.z, buf + 8, 4);
    v.r = static_cast<uint8_t>(buf[12]);
    v.g = static_cast<uint8_t>(buf[13]);
    v.b = static_cast<uint8_t>(buf[14]);
  }
  EXPECT_TRUE(in.good());
  EXPECT_EQ(in.peek(), std::ifstream::traits_type::eof()) << "bytes after the last vertex";
  return vertices;
}

TEST_F(VoxelMapExport, PlyHasOneColouredVertexPerOccupiedVoxel) {
  const std::string path = Path("map.ply");
  map_.WritePly(path);
  const std::vector<PlyVertex> vertices = ReadPly(path);
  const std::vector<OccupiedVoxel> voxels = map_.OccupiedVoxels();
  ASSERT_EQ(vertices.size(), voxels.size());
  ASSERT_GT(vertices.size(), 200u);
  size_t red = 0, blue = 0;
  for (size_t i = 0; i < vertices.size(); ++i) {
    EXPECT_NEAR(vertices[i].x, 2.025, 1e-5);
    EXPECT_NEAR(vertices[i].y, voxels[i].center_m.y(), 1e-5);
    (vertices[i].r == 220 && vertices[i].b == 30 ? red : blue) += 1;
    if (vertices[i].y > 0.06) {
      EXPECT_EQ(vertices[i].r, 220);
    }
    if (vertices[i].y < -0.06) {
      EXPECT_EQ(vertices[i].b, 220);
    }
  }
  EXPECT_GT(red, 100u);
  EXPECT_GT(blue, 100u);
}

TEST_F(VoxelMapExport, UnwritableFolderThrowsWithThePathAndLeavesNoFile) {
  // Tests may run as root, which ignores permission bits: use folders that cannot exist instead.
  const std::string not_a_dir = Path("a_file");
  WriteFileAtomic(not_a_dir, "x");
  const std::string missing = Path("missing/sub");
  for (const std::string& folder : {not_a_dir, missing}) {
    for (const std::string name : {"map.bt", "map.ot", "map.ply", "map_top.png", "map_side.png"}) {
      const std::string path = folder + "/" + name;
      try {
        if (name == "map.bt") map_.WriteBt(path);
        if (name == "map.ot") map_.WriteOt(path);
        if (name == "map.ply") map_.WritePly(path);
        if (name == "map_top.png") RenderTopDownPng(map_, {}, "t", path);
        if (name == "map_side.png") RenderSidePng(map_, {}, "t", path);
        ADD_FAILURE() << "no exception for " << path;
      } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      }
    }
  }
  // Nothing but the blocking file was left behind (no temporaries).
  std::vector<std::string> left;
  for (const auto& entry : fs::recursive_directory_iterator(dir_))
    left.push_back(entry.path().filename());
  EXPECT_EQ(left, std::vector<std::string>{"a_file"});
}

TEST_F(VoxelMapExport, OverwritingLeavesOnlyTheFinalFiles) {
  map_.WriteBt(Path("map.bt"));
  map_.WriteBt(Path("map.bt"));
  map_.WritePly(Path("map.ply"));
  size_t files = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    ++files;
    EXPECT_NE(entry.path().filename().string()[0], '.') << "temporary left: " << entry.path();
  }
  EXPECT_EQ(files, 2u);
}

TEST_F(VoxelMapExport, TopDownPngShowsTheWallInItsColoursAndTheTrajectory) {
  const std::string path = Path("map_top.png");
  TrajectoryOverlay estimate{"estimate", {0, 160, 0}, {{0, 0, 1}, {0.5, 0.1, 1}, {1.0, 0.0, 1}}};
  RenderTopDownPng(map_, {estimate}, "wall test", path);
  const ImageRgb8 img = ReadColorImage(path);
  EXPECT_GE(img.width, 1000);
  EXPECT_LE(img.width, 1600);
  EXPECT_LE(img.height, 1600);
  // The rendered image equals the in-memory one.
  const ImageRgb8 direct = RenderTopDown(map_, {estimate}, "wall test");
  EXPECT_EQ(img.width, direct.width);
  EXPECT_EQ(img.height, direct.height);
  EXPECT_EQ(img.data, direct.data);
  // Seen from above the wall is a line at x = 2.02, red for y > 0 (upper half of the picture),
  // blue for y < 0: count pixels of each colour per image half.
  size_t red_up = 0, red_down = 0, blue_up = 0, blue_down = 0, green = 0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const uint8_t* p = img.px(x, y);
      const bool up = y < img.height / 2;
      if (p[0] == 220 && p[1] == 30 && p[2] == 30) ++(up ? red_up : red_down);
      if (p[0] == 30 && p[1] == 30 && p[2] == 220) ++(up ? blue_up : blue_down);
      if (p[0] == 0 && p[1] == 160 && p[2] == 0) ++green;
    }
  }
  EXPECT_GT(red_up, 1000u);
  EXPECT_GT(blue_down, 1000u);
  EXPECT_LT(red_down, red_up / 10);
  EXPECT_LT(blue_up, blue_down / 10);
  EXPECT_GT(green, 200u);
}

TEST_F(VoxelMapExport, SidePngShowsTheWall) {
  const std::string path = Path("map_side.png");
  RenderSidePng(map_, {}, "wall side", path);
  const ImageRgb8 img = ReadColorImage(path);
  EXPECT_GE(img.width, 900);
  EXPECT_LE(img.width, 1600);
  // The wall's footprint is elongated along y, so the side view looks at it face on: both
  // colours cover an area (the wall is about 1.45 m x 1.08 m).
  size_t red = 0, blue = 0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const uint8_t* p = img.px(x, y);
      if (p[0] == 220 && p[1] == 30 && p[2] == 30) ++red;
      if (p[0] == 30 && p[1] == 30 && p[2] == 220) ++blue;
    }
  }
  EXPECT_GT(red, 50000u);
  EXPECT_GT(blue, 50000u);
}

TEST(VoxelMapExportEmpty, EmptyMapExportsAndRenders) {
  const fs::path dir = testing::MakeTempDir("map-empty");
  ColorVoxelMap map{VoxelMapConfig{}};
  map.WriteBt((dir / "e.bt").string());
  map.WriteOt((dir / "e.ot").string());
  map.WritePly((dir / "e.ply").string());
  RenderTopDownPng(map, {}, "empty", (dir / "e.png").string());
  octomap::OcTree tree(0.1);
  EXPECT_TRUE(tree.readBinary((dir / "e.bt").string()));
  EXPECT_EQ(tree.size(), 0u);
  EXPECT_TRUE(ReadPly((dir / "e.ply").string()).empty());
  EXPECT_FALSE(ReadColorImage((dir / "e.png").string()).empty());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tofslam::map
