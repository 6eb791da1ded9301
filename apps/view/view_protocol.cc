#include "apps/view/view_protocol.h"

#include <chrono>
#include <cmath>
#include <cstring>

namespace tofslam::view {

namespace {

// Little-endian appends (x86 and ARM Linux are little-endian, as the protocol says).
template <typename T>
void Put(std::string* out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out->append(bytes, sizeof(T));
}

void PutHeader(std::string* out, BinaryType type, uint32_t map_seq, double wall_s) {
  Put<uint8_t>(out, static_cast<uint8_t>(type));
  Put<uint8_t>(out, kViewProtocolVersion);
  Put<uint16_t>(out, 0);
  Put<uint32_t>(out, map_seq);
  Put<double>(out, wall_s);
}

void PutVoxel(std::string* out, uint64_t key, uint32_t color) {
  const map::VoxelKey k = UnpackKey(key);
  Put<uint16_t>(out, k[0]);
  Put<uint16_t>(out, k[1]);
  Put<uint16_t>(out, k[2]);
  Put<uint32_t>(out, color);  // r, g, b, flags in memory order
}

}  // namespace

double WallNowS() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

uint64_t PackKey(const map::VoxelKey& key) {
  return uint64_t{key[0]} | uint64_t{key[1]} << 16 | uint64_t{key[2]} << 32;
}

map::VoxelKey UnpackKey(uint64_t packed) {
  return {static_cast<uint16_t>(packed), static_cast<uint16_t>(packed >> 16),
          static_cast<uint16_t>(packed >> 32)};
}

uint32_t PackColor(const map::VoxelState& s) {
  return uint32_t{s.rgb[0]} | uint32_t{s.rgb[1]} << 8 | uint32_t{s.rgb[2]} << 16 |
         uint32_t{s.colored ? kVoxelColored : uint8_t{0}} << 24;
}

std::string EncodeSnapshot(uint32_t map_seq, double resolution_m,
                           const std::vector<std::pair<uint64_t, uint32_t>>& voxels) {
  std::string out;
  out.reserve(kBinaryHeaderBytes + 8 + voxels.size() * kVoxelRecordBytes);
  PutHeader(&out, BinaryType::kSnapshot, map_seq, WallNowS());
  Put<float>(&out, static_cast<float>(resolution_m));
  Put<uint32_t>(&out, static_cast<uint32_t>(voxels.size()));
  for (const auto& [key, color] : voxels) PutVoxel(&out, key, color);
  return out;
}

std::string EncodeDelta(uint32_t map_seq, double wall_s,
                        const std::vector<std::pair<uint64_t, uint32_t>>& set,
                        const std::vector<uint64_t>& freed) {
  std::string out;
  out.reserve(kBinaryHeaderBytes + 8 + set.size() * kVoxelRecordBytes +
              freed.size() * kFreedRecordBytes);
  PutHeader(&out, BinaryType::kDelta, map_seq, wall_s);
  Put<uint32_t>(&out, static_cast<uint32_t>(set.size()));
  Put<uint32_t>(&out, static_cast<uint32_t>(freed.size()));
  for (const auto& [key, color] : set) PutVoxel(&out, key, color);
  for (uint64_t key : freed) {
    const map::VoxelKey k = UnpackKey(key);
    for (uint16_t c : k) Put<uint16_t>(&out, c);
  }
  return out;
}

std::string EncodeImage(double stamp_s, int width, int height, const std::vector<uint8_t>& jpeg) {
  std::string out;
  out.reserve(kBinaryHeaderBytes + 12 + jpeg.size());
  PutHeader(&out, BinaryType::kImage, 0, WallNowS());
  Put<double>(&out, stamp_s);
  Put<uint16_t>(&out, static_cast<uint16_t>(width));
  Put<uint16_t>(&out, static_cast<uint16_t>(height));
  out.append(reinterpret_cast<const char*>(jpeg.data()), jpeg.size());
  return out;
}

nlohmann::json PoseMessage(double stamp_s, const Eigen::Isometry3d& T_world_base,
                           const std::optional<Eigen::Matrix<double, 6, 6>>& covariance) {
  const Eigen::Vector3d p = T_world_base.translation();
  const Eigen::Quaterniond q(T_world_base.rotation());
  nlohmann::json m = {{"type", "pose"},
                      {"stamp", stamp_s},
                      {"wall_s", WallNowS()},
                      {"p", {p.x(), p.y(), p.z()}},
                      {"q", {q.x(), q.y(), q.z(), q.w()}},
                      {"cov", nullptr}};
  if (covariance) {
    std::vector<double> cov(covariance->data(), covariance->data() + 36);  // symmetric: any order
    m["cov"] = cov;
  }
  return m;
}

nlohmann::json TrajectoryMessage(size_t from, const std::vector<StampedPose>& keyframes) {
  nlohmann::json list = nlohmann::json::array();
  for (size_t i = from; i < keyframes.size(); ++i) {
    const Eigen::Vector3d p = keyframes[i].pose.translation();
    // Millimetres are enough for a picture and keep the message small.
    list.push_back({keyframes[i].stamp, std::round(p.x() * 1e3) / 1e3,
                    std::round(p.y() * 1e3) / 1e3, std::round(p.z() * 1e3) / 1e3});
  }
  return {{"type", "trajectory"}, {"from", from}, {"keyframes", list}};
}

}  // namespace tofslam::view
