// A coloured 3D voxel map for the remote operator (the paper's "3D map building", section 5), kept
// in an OctoMap ColorOcTree behind a pimpl so that no OctoMap type leaks out of map/. Clouds arrive
// in the camera frame with the pose T_world_cam of their (finalized) keyframe; each ray clears free
// space up to the measured point (or up to max_range for points beyond it) and marks the end voxel
// occupied, with OctoMap's clamped log-odds update. Voxel colours are the running mean of every
// point that fell into the voxel.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sensors/point_cloud.h"

namespace tofslam::map {

struct VoxelMapConfig {
  double resolution_m = 0.05;  // leaf voxel edge
  double max_range_m = 5.0;    // rays are cut here; points beyond it only clear free space up to it
  double prob_hit = 0.7;       // occupancy probability of a hit (OctoMap sensor model)
  double prob_miss = 0.4;      // occupancy probability of a ray passing through
  double clamp_min = 0.12;     // log-odds clamping, keeps the map updatable and prunable
  double clamp_max = 0.97;
  // Discretized insertion (OctoMap insertPointCloud with discretize = true): end points falling
  // into the same voxel cast one ray, which is much faster for dense clouds and changes little at 5
  // cm.
  bool discretize = true;

  // Empty when valid, else a message naming the first bad field.
  std::string Validate() const;
};

struct MapStats {
  double volume_m3 = 0.0;        // axis-aligned bounding box of the known space
  double known_volume_m3 = 0.0;  // volume of known (free or occupied) voxels
  size_t known_voxels = 0;       // counted in leaf voxels (a pruned node counts as all its leaves)
  size_t occupied_voxels = 0;
  size_t free_voxels = 0;
  size_t memory_bytes = 0;                          // octree nodes plus the colour table
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero();  // bounding box of the known space
  Eigen::Vector3d max_m = Eigen::Vector3d::Zero();
};

struct OccupiedVoxel {
  Eigen::Vector3d center_m;
  std::array<uint8_t, 3> rgb{{255, 255, 255}};
  double size_m = 0.0;
  bool colored = false;  // false: no coloured point ever fell into this voxel (rgb is white)
};

// A leaf voxel's OctoMap key (x, y, z; centre = (key - 32768 + 0.5) * resolution) and its state,
// for streaming the map to viewers (apps/view) without OctoMap types.
using VoxelKey = std::array<uint16_t, 3>;
struct VoxelState {
  VoxelKey key{{0, 0, 0}};
  bool occupied = false;
  bool colored = false;  // false: no coloured point ever fell into it
  std::array<uint8_t, 3> rgb{{255, 255, 255}};
};

// What one Insert did (the map never throws on bad points: it skips them and counts them).
struct InsertResult {
  size_t points_used = 0;          // finite, non-zero points that cast a ray
  size_t points_beyond_range = 0;  // of those, beyond max_range (free space only)
  size_t points_invalid = 0;       // NaN/inf or exactly zero (invalid pixel), skipped
  size_t colored_voxels = 0;       // voxels whose colour this cloud updated
};

// Not thread-safe: one thread inserts and exports (WriteOt refreshes inner-node colours, so even
// the const methods must not run concurrently with it).
class ColorVoxelMap {
 public:
  // Throws std::invalid_argument with config.Validate()'s message when the config is invalid.
  explicit ColorVoxelMap(const VoxelMapConfig& config);
  ~ColorVoxelMap();
  ColorVoxelMap(ColorVoxelMap&&) noexcept;
  ColorVoxelMap& operator=(ColorVoxelMap&&) noexcept;
  ColorVoxelMap(const ColorVoxelMap&) = delete;
  ColorVoxelMap& operator=(const ColorVoxelMap&) = delete;

  const VoxelMapConfig& config() const;

  // Inserts a cloud given in the camera frame (colours optional) seen from T_world_cam.
  InsertResult Insert(const PointCloud& cloud_cam, const Eigen::Isometry3d& T_world_cam);

  enum class Occupancy { kUnknown, kFree, kOccupied };
  Occupancy Query(const Eigen::Vector3d& p_world) const;

  // Occupied leaf voxels; pruned nodes are expanded to leaf size. Deterministic order.
  std::vector<OccupiedVoxel> OccupiedVoxels() const;
  MapStats Stats() const;
  // Visits every known tree leaf without expanding pruned nodes (a pruned node is one call with its
  // larger size): centre, edge length, occupied or free. For renderers that shade free space.
  void ForEachKnownNode(const std::function<void(const Eigen::Vector3d& center_m, double size_m,
                                                 bool occupied)>& f) const;

  // Change tracking for live viewers. When on, Insert records the leaf keys whose state may have
  // changed (every hit voxel, and each ray-cleared voxel that was occupied before); TakeChanges
  // returns their current state (deduplicated, sorted) and forgets them. It may report a voxel
  // that did not change; it never misses one that did. Off by default (then nothing is kept).
  void SetChangeTracking(bool on);
  std::vector<VoxelState> TakeChanges();
  // Every occupied leaf voxel with its key (a snapshot for viewers), in key order.
  std::vector<VoxelState> OccupiedVoxelStates() const;
  Eigen::Vector3d KeyCenter(const VoxelKey& key) const;

  // Reads a ColorOcTree .ot (as WriteOt writes it; colours white = uncoloured, OctoMap's
  // convention). Throws std::runtime_error naming the path when it cannot be read.
  static ColorVoxelMap ReadOt(const std::string& path);

  // Exports, each written atomically (temporary name, then rename). Throw std::runtime_error naming
  // the path on failure, leaving no partial file.
  void WriteBt(
      const std::string& path) const;  // OcTree (occupancy) binary: octovis, octomap_server
  void WriteOt(const std::string& path) const;   // ColorOcTree with colours (AbstractOcTree::read)
  void WritePly(const std::string& path) const;  // occupied voxel centres + colour, binary PLY

  struct Impl;  // defined in map/color_voxel_map_impl.h (OctoMap types, map/ only)

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace tofslam::map
