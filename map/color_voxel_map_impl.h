// Private to map/: the OctoMap state behind ColorVoxelMap's pimpl. Do not include outside map/.
#pragma once

#include <octomap/ColorOcTree.h>

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "map/color_voxel_map.h"

namespace tofslam::map {

// Running colour sum of one voxel. OctoMap's own averageNodeColor halves the old colour at every
// update (an exponential average biased to the last point) and treats pure white as "no colour";
// a sum and a count give the true mean of every point that fell into the voxel.
struct ColorSum {
  uint32_t r = 0, g = 0, b = 0, n = 0;
  void Add(uint32_t rr, uint32_t gg, uint32_t bb, uint32_t count) {
    r += rr;
    g += gg;
    b += bb;
    n += count;
    // Keep the sums far from overflow on voxels seen for hours: halving keeps the mean.
    if (n > (1u << 22)) {
      r /= 2;
      g /= 2;
      b /= 2;
      n /= 2;
    }
  }
  octomap::ColorOcTreeNode::Color Mean() const {
    if (n == 0) return {};
    return {static_cast<uint8_t>((r + n / 2) / n), static_cast<uint8_t>((g + n / 2) / n),
            static_cast<uint8_t>((b + n / 2) / n)};
  }
};

using ColorTable = std::unordered_map<octomap::OcTreeKey, ColorSum, octomap::OcTreeKey::KeyHash>;

struct ColorVoxelMap::Impl {
  explicit Impl(const VoxelMapConfig& c) : config(c), tree(c.resolution_m) {
    tree.setProbHit(c.prob_hit);
    tree.setProbMiss(c.prob_miss);
    tree.setClampingThresMin(c.clamp_min);
    tree.setClampingThresMax(c.clamp_max);
  }

  // Colour of the leaf voxel at `key`, whose (possibly pruned) tree node is `node`.
  bool LeafColor(const octomap::OcTreeKey& key, const octomap::ColorOcTreeNode& node,
                 std::array<uint8_t, 3>* rgb) const {
    const auto it = colors.find(key);
    if (it != colors.end() && it->second.n > 0) {
      auto c = it->second.Mean();
      if (c.r == 255 && c.g == 255 && c.b == 255) c.b = 254;  // white is "no colour" (ColorOf)
      *rgb = {c.r, c.g, c.b};
      return true;
    }
    const auto c = node.getColor();
    *rgb = {c.r, c.g, c.b};
    return node.isColorSet();
  }

  // The state of the leaf voxel at `key` (unknown and free are both "not occupied").
  VoxelState State(const octomap::OcTreeKey& key) const;

  VoxelMapConfig config;
  bool track_changes = false;
  std::vector<octomap::OcTreeKey> changed;  // keys touched since the last TakeChanges
  mutable octomap::ColorOcTree tree;        // mutable: exports refresh inner-node colours (a cache)
  ColorTable colors;
};

}  // namespace tofslam::map
