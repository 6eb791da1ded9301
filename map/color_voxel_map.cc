#include "map/color_voxel_map.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <tuple>

#include "map/color_voxel_map_impl.h"

namespace tofslam::map {

namespace {

// A voxel's mean colour, never pure white: white is OctoMap's "no colour" (ColorOcTreeNode::
// isColorSet), which every export and viewer uses to mark uncoloured voxels.
octomap::ColorOcTreeNode::Color ColorOf(const ColorSum& sum) {
  octomap::ColorOcTreeNode::Color c = sum.Mean();
  if (c.r == 255 && c.g == 255 && c.b == 255) c.b = 254;
  return c;
}

}  // namespace

std::string VoxelMapConfig::Validate() const {
  // 1 cm is the finest map a 64x48 ToF camera can fill; finer maps grow memory with the cube of
  // 1/resolution (1 mm: 4.9 GB after 8 s of corridor_loop) for no gain.
  if (!(resolution_m >= 0.01 && resolution_m <= 10.0)) return "resolution_m must be in [0.01, 10]";
  if (!(max_range_m > 0.0 && std::isfinite(max_range_m))) return "max_range_m must be > 0";
  // Each ray updates max_range / resolution voxels: bound the work and memory of one frame.
  if (max_range_m / resolution_m > 2000.0) {
    return "max_range_m / resolution_m must be <= 2000 (voxels per ray)";
  }
  if (!(prob_hit > 0.5 && prob_hit < 1.0)) return "prob_hit must be in (0.5, 1)";
  if (!(prob_miss > 0.0 && prob_miss < 0.5)) return "prob_miss must be in (0, 0.5)";
  if (!(clamp_min > 0.0 && clamp_min < 0.5)) return "clamp_min must be in (0, 0.5)";
  if (!(clamp_max > 0.5 && clamp_max < 1.0)) return "clamp_max must be in (0.5, 1)";
  return {};
}

ColorVoxelMap::ColorVoxelMap(const VoxelMapConfig& config) {
  const std::string error = config.Validate();
  if (!error.empty()) throw std::invalid_argument("VoxelMapConfig: " + error);
  impl_ = std::make_unique<Impl>(config);
}

ColorVoxelMap::~ColorVoxelMap() = default;
ColorVoxelMap::ColorVoxelMap(ColorVoxelMap&&) noexcept = default;
ColorVoxelMap& ColorVoxelMap::operator=(ColorVoxelMap&&) noexcept = default;

const VoxelMapConfig& ColorVoxelMap::config() const { return impl_->config; }

InsertResult ColorVoxelMap::Insert(const PointCloud& cloud_cam,
                                   const Eigen::Isometry3d& T_world_cam) {
  InsertResult result;
  octomap::ColorOcTree& tree = impl_->tree;
  const double max_range = impl_->config.max_range_m;
  const bool colored = cloud_cam.has_colors();
  const Eigen::Vector3d origin_world = T_world_cam.translation();

  octomap::Pointcloud scan_world;
  scan_world.reserve(cloud_cam.size());
  ColorTable cloud_colors;  // this cloud's colour sums per end voxel
  for (size_t i = 0; i < cloud_cam.size(); ++i) {
    const Eigen::Vector3d p_cam = cloud_cam.points[i].cast<double>();
    if (!p_cam.allFinite() || p_cam.squaredNorm() == 0.0) {
      ++result.points_invalid;
      continue;
    }
    const Eigen::Vector3d p_world = T_world_cam * p_cam;
    scan_world.push_back(static_cast<float>(p_world.x()), static_cast<float>(p_world.y()),
                         static_cast<float>(p_world.z()));
    ++result.points_used;
    if (p_cam.norm() > max_range) {
      ++result.points_beyond_range;
      continue;
    }
    octomap::OcTreeKey key;
    if (colored && tree.coordToKeyChecked(p_world.x(), p_world.y(), p_world.z(), key)) {
      const auto& c = cloud_cam.colors[i];
      cloud_colors[key].Add(c[0], c[1], c[2], 1);
    }
  }
  if (scan_world.size() == 0) return result;

  // Free space along every ray, the end voxel occupied; beyond max_range only free space up to
  // max_range: OctoMap's insertPointCloud (computeUpdate, then updateNode on every cell), written
  // out so that change tracking sees each cell. Not lazy: inner nodes stay consistent and prunable.
  const octomap::point3d origin(static_cast<float>(origin_world.x()),
                                static_cast<float>(origin_world.y()),
                                static_cast<float>(origin_world.z()));
  octomap::KeySet free_cells, occupied_cells;
  if (impl_->config.discretize) {
    tree.computeDiscreteUpdate(scan_world, origin, free_cells, occupied_cells, max_range);
  } else {
    tree.computeUpdate(scan_world, origin, free_cells, occupied_cells, max_range);
  }
  const float miss = tree.getProbMissLog(), threshold = tree.getOccupancyThresLog();
  for (const octomap::OcTreeKey& key : free_cells) {
    const octomap::ColorOcTreeNode* node = tree.updateNode(key, false, /*lazy_eval=*/false);
    // Occupied before this miss (value - miss above the threshold, with float slack: a false
    // positive only costs TakeChanges one lookup).
    if (impl_->track_changes && node && node->getLogOdds() - miss > threshold - 1e-3f) {
      impl_->changed.push_back(key);
    }
  }
  for (const octomap::OcTreeKey& key : occupied_cells) {
    tree.updateNode(key, true, /*lazy_eval=*/false);
    if (impl_->track_changes) impl_->changed.push_back(key);
  }

  // Colour: fold this cloud's sums into the voxel's running mean. A voxel that OctoMap did not
  // create (end point rounded beyond max_range by the discretization) keeps no colour.
  for (const auto& [key, sum] : cloud_colors) {
    octomap::ColorOcTreeNode* node = tree.search(key);
    if (node == nullptr) continue;
    ColorSum& total = impl_->colors[key];
    total.Add(sum.r, sum.g, sum.b, sum.n);
    node->setColor(ColorOf(total));
    ++result.colored_voxels;
  }
  return result;
}

ColorVoxelMap::Occupancy ColorVoxelMap::Query(const Eigen::Vector3d& p_world) const {
  const octomap::ColorOcTree& tree = impl_->tree;
  octomap::OcTreeKey key;
  if (!p_world.allFinite() || !tree.coordToKeyChecked(p_world.x(), p_world.y(), p_world.z(), key)) {
    return Occupancy::kUnknown;
  }
  const octomap::ColorOcTreeNode* node = tree.search(key);
  if (node == nullptr) return Occupancy::kUnknown;
  return tree.isNodeOccupied(node) ? Occupancy::kOccupied : Occupancy::kFree;
}

namespace {

// Calls f(leaf_key) for every leaf voxel covered by the node at `key` (its centre key) and depth.
template <typename F>
void ForEachLeafKey(const octomap::OcTreeKey& key, unsigned depth, unsigned tree_depth, F&& f) {
  if (depth >= tree_depth) {
    f(key);
    return;
  }
  const unsigned m = 1u << (tree_depth - depth);  // leaves per side; the centre key is min + m/2
  const unsigned x0 = key[0] - m / 2, y0 = key[1] - m / 2, z0 = key[2] - m / 2;
  for (unsigned dz = 0; dz < m; ++dz) {
    for (unsigned dy = 0; dy < m; ++dy) {
      for (unsigned dx = 0; dx < m; ++dx) {
        f(octomap::OcTreeKey(static_cast<octomap::key_type>(x0 + dx),
                             static_cast<octomap::key_type>(y0 + dy),
                             static_cast<octomap::key_type>(z0 + dz)));
      }
    }
  }
}

}  // namespace

std::vector<OccupiedVoxel> ColorVoxelMap::OccupiedVoxels() const {
  const octomap::ColorOcTree& tree = impl_->tree;
  const unsigned tree_depth = tree.getTreeDepth();
  const double res = tree.getResolution();
  std::vector<OccupiedVoxel> voxels;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    ForEachLeafKey(it.getKey(), it.getDepth(), tree_depth, [&](const octomap::OcTreeKey& key) {
      OccupiedVoxel v;
      // The double overload: point3d is float, which would put centres micrometres off.
      v.center_m = Eigen::Vector3d(tree.keyToCoord(key[0]), tree.keyToCoord(key[1]),
                                   tree.keyToCoord(key[2]));
      v.size_m = res;
      v.colored = impl_->LeafColor(key, *it, &v.rgb);
      voxels.push_back(v);
    });
  }
  return voxels;
}

void ColorVoxelMap::ForEachKnownNode(
    const std::function<void(const Eigen::Vector3d& center_m, double size_m, bool occupied)>& f)
    const {
  const octomap::ColorOcTree& tree = impl_->tree;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    f(Eigen::Vector3d(it.getX(), it.getY(), it.getZ()), it.getSize(), tree.isNodeOccupied(*it));
  }
}

VoxelState ColorVoxelMap::Impl::State(const octomap::OcTreeKey& key) const {
  VoxelState s;
  s.key = {key[0], key[1], key[2]};
  const octomap::ColorOcTreeNode* node = tree.search(key);
  if (node == nullptr || !tree.isNodeOccupied(node)) return s;
  s.occupied = true;
  s.colored = LeafColor(key, *node, &s.rgb);
  return s;
}

void ColorVoxelMap::SetChangeTracking(bool on) {
  impl_->track_changes = on;
  if (!on) impl_->changed = {};
}

std::vector<VoxelState> ColorVoxelMap::TakeChanges() {
  std::vector<octomap::OcTreeKey>& keys = impl_->changed;
  const auto less = [](const octomap::OcTreeKey& a, const octomap::OcTreeKey& b) {
    return std::tie(a[2], a[1], a[0]) < std::tie(b[2], b[1], b[0]);
  };
  std::sort(keys.begin(), keys.end(), less);
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::vector<VoxelState> states;
  states.reserve(keys.size());
  for (const octomap::OcTreeKey& key : keys) states.push_back(impl_->State(key));
  keys.clear();
  return states;
}

std::vector<VoxelState> ColorVoxelMap::OccupiedVoxelStates() const {
  const octomap::ColorOcTree& tree = impl_->tree;
  const unsigned tree_depth = tree.getTreeDepth();
  std::vector<VoxelState> states;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    ForEachLeafKey(it.getKey(), it.getDepth(), tree_depth, [&](const octomap::OcTreeKey& key) {
      VoxelState s;
      s.key = {key[0], key[1], key[2]};
      s.occupied = true;
      s.colored = impl_->LeafColor(key, *it, &s.rgb);
      states.push_back(s);
    });
  }
  std::sort(states.begin(), states.end(), [](const VoxelState& a, const VoxelState& b) {
    return std::tie(a.key[2], a.key[1], a.key[0]) < std::tie(b.key[2], b.key[1], b.key[0]);
  });
  return states;
}

Eigen::Vector3d ColorVoxelMap::KeyCenter(const VoxelKey& key) const {
  const octomap::ColorOcTree& tree = impl_->tree;
  return {tree.keyToCoord(key[0]), tree.keyToCoord(key[1]), tree.keyToCoord(key[2])};
}

ColorVoxelMap ColorVoxelMap::ReadOt(const std::string& path) {
  std::unique_ptr<octomap::AbstractOcTree> read(octomap::AbstractOcTree::read(path));
  auto* color_tree = dynamic_cast<octomap::ColorOcTree*>(read.get());
  if (color_tree == nullptr) {
    throw std::runtime_error(path + ": not a ColorOcTree .ot file (or unreadable)");
  }
  VoxelMapConfig config;
  config.resolution_m = color_tree->getResolution();
  ColorVoxelMap map(config);  // throws for a resolution outside the valid range
  map.impl_->tree.swapContent(*color_tree);
  return map;
}

MapStats ColorVoxelMap::Stats() const {
  const octomap::ColorOcTree& tree = impl_->tree;
  const unsigned tree_depth = tree.getTreeDepth();
  const double res = tree.getResolution();
  MapStats stats;
  bool any = false;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const size_t leaves = size_t{1} << (3 * (tree_depth - it.getDepth()));
    stats.known_voxels += leaves;
    (tree.isNodeOccupied(*it) ? stats.occupied_voxels : stats.free_voxels) += leaves;
    const double half = 0.5 * it.getSize();
    const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
    const Eigen::Vector3d lo = c.array() - half, hi = c.array() + half;
    stats.min_m = any ? stats.min_m.cwiseMin(lo) : lo;
    stats.max_m = any ? stats.max_m.cwiseMax(hi) : hi;
    any = true;
  }
  stats.known_volume_m3 = static_cast<double>(stats.known_voxels) * res * res * res;
  if (any) stats.volume_m3 = (stats.max_m - stats.min_m).prod();
  // Nodes, plus the colour table: one entry (key + sums) and a bucket pointer per voxel, plus
  // the hash node's next pointer and cached hash.
  const ColorTable& colors = impl_->colors;
  stats.memory_bytes = tree.memoryUsage() +
                       colors.size() * (sizeof(ColorTable::value_type) + 2 * sizeof(void*)) +
                       colors.bucket_count() * sizeof(void*);
  return stats;
}

}  // namespace tofslam::map
