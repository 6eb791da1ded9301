// The browser view's wire format (docs/view_protocol.md, version kViewProtocolVersion): binary
// WebSocket messages for voxels and images, JSON text messages for everything else. Pure
// encoding, no transport, so the hub, the tests and the bench share one definition.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "map/color_voxel_map.h"
#include "sensors/io/tum_io.h"
#include "sensors/measurements.h"

namespace tofslam::view {

constexpr int kViewProtocolVersion = 1;
enum class BinaryType : uint8_t { kSnapshot = 1, kDelta = 2, kImage = 3 };
constexpr size_t kBinaryHeaderBytes = 16;  // type, version, 2 reserved, u32 map_seq, f64 wall_s
constexpr size_t kVoxelRecordBytes = 10;   // u16 key x, y, z; u8 r, g, b; u8 flags
constexpr size_t kFreedRecordBytes = 6;    // u16 key x, y, z
constexpr uint8_t kVoxelColored = 1;       // flags bit 0: the voxel has a measured colour

// Wall clock (Unix seconds) stamped into messages so a client on the same clock can measure
// its delay.
double WallNowS();

// Occupied voxels packed as key -> rgb + flags (the hub's mirror of what clients hold).
uint64_t PackKey(const map::VoxelKey& key);
map::VoxelKey UnpackKey(uint64_t packed);
uint32_t PackColor(const map::VoxelState& s);  // r | g << 8 | b << 16 | flags << 24

// Snapshot: header; f32 resolution_m; u32 count; count voxel records.
std::string EncodeSnapshot(uint32_t map_seq, double resolution_m,
                           const std::vector<std::pair<uint64_t, uint32_t>>& voxels);
// Delta: header; u32 n_set; u32 n_freed; n_set voxel records (added or recoloured); n_freed keys.
std::string EncodeDelta(uint32_t map_seq, double wall_s,
                        const std::vector<std::pair<uint64_t, uint32_t>>& set,
                        const std::vector<uint64_t>& freed);
// Image: header; f64 stamp_s; u16 width; u16 height; JPEG bytes.
std::string EncodeImage(double stamp_s, int width, int height, const std::vector<uint8_t>& jpeg);

// JSON messages (text frames).
nlohmann::json PoseMessage(double stamp_s, const Eigen::Isometry3d& T_world_base,
                           const std::optional<Eigen::Matrix<double, 6, 6>>& covariance);
// Keyframe positions from index `from` on (the client replaces its list from there).
nlohmann::json TrajectoryMessage(size_t from, const std::vector<StampedPose>& keyframes);

}  // namespace tofslam::view
