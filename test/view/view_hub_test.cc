// ViewHub without a network: a client applying snapshot + deltas ends with exactly the map's
// occupied voxels (change tracking on a synthetic scene with voxels added, recoloured and
// freed); a client that stops reading stays within its byte bound and is resynced; a map
// rebuild resyncs every client.
#include "apps/view/view_hub.h"

#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <random>

#include "apps/view/view_protocol.h"
#include "map/color_voxel_map.h"

namespace tofslam::view {
namespace {

// A client's copy of the map, built from the binary messages only.
struct ClientMap {
  std::map<uint64_t, uint32_t> voxels;
  int snapshots = 0, deltas = 0;
  uint32_t seq = 0;

  template <typename T>
  static T Get(const std::string& m, size_t at) {
    T v;
    std::memcpy(&v, m.data() + at, sizeof(T));
    return v;
  }
  static uint64_t Key(const std::string& m, size_t at) {
    return PackKey({Get<uint16_t>(m, at), Get<uint16_t>(m, at + 2), Get<uint16_t>(m, at + 4)});
  }
  void Apply(const ViewMessage& msg) {
    if (!msg.binary) return;
    const std::string& m = *msg.data;
    ASSERT_GE(m.size(), kBinaryHeaderBytes);
    ASSERT_EQ(m[1], kViewProtocolVersion);
    const auto type = static_cast<BinaryType>(m[0]);
    const uint32_t seq_in = Get<uint32_t>(m, 4);
    if (type == BinaryType::kSnapshot) {
      voxels.clear();
      const uint32_t n = Get<uint32_t>(m, 20);
      ASSERT_EQ(m.size(), 24 + n * kVoxelRecordBytes);
      for (uint32_t i = 0; i < n; ++i)
        voxels[Key(m, 24 + i * 10)] = Get<uint32_t>(m, 24 + i * 10 + 6);
      ++snapshots;
    } else if (type == BinaryType::kDelta) {
      EXPECT_EQ(seq_in, seq + 1) << "deltas follow each other";
      const uint32_t nset = Get<uint32_t>(m, 16), nfree = Get<uint32_t>(m, 20);
      ASSERT_EQ(m.size(), 24 + nset * kVoxelRecordBytes + nfree * kFreedRecordBytes);
      size_t o = 24;
      for (uint32_t i = 0; i < nset; ++i, o += 10) voxels[Key(m, o)] = Get<uint32_t>(m, o + 6);
      for (uint32_t i = 0; i < nfree; ++i, o += 6) {
        EXPECT_EQ(voxels.erase(Key(m, o)), 1u) << "freed a voxel the client does not hold";
      }
      ++deltas;
    }
    seq = seq_in;
  }
  void Drain(ViewHub& hub, int id) {
    ViewMessage m;
    while (hub.Next(id, 0.0, &m)) Apply(m);
  }
};

std::map<uint64_t, uint32_t> MapVoxels(const map::ColorVoxelMap& map) {
  std::map<uint64_t, uint32_t> out;
  for (const map::VoxelState& s : map.OccupiedVoxelStates()) out[PackKey(s.key)] = PackColor(s);
  return out;
}

// A coloured wall 1.5-3 m ahead of a camera at the origin looking along +z (camera frame =
// world), seen from a slightly moving camera: later clouds clear parts of earlier walls.
PointCloud Wall(double depth, std::array<uint8_t, 3> rgb, bool colored, std::mt19937* rng) {
  PointCloud c;
  std::uniform_real_distribution<double> jitter(-0.01, 0.01);
  for (int v = 0; v < 24; ++v) {
    for (int u = 0; u < 32; ++u) {
      const double x = (u - 16) * 0.04 * depth, y = (v - 12) * 0.04 * depth;
      c.points.emplace_back(static_cast<float>(x + jitter(*rng)), static_cast<float>(y),
                            static_cast<float>(depth + jitter(*rng)));
      if (colored) c.colors.push_back(rgb);
    }
  }
  c.width = 32;
  c.height = 24;
  return c;
}

ViewHubConfig SmallQueue() {
  ViewHubConfig c;
  c.client_queue_bytes = 64u << 10;
  return c;
}

TEST(ViewHub, SnapshotPlusDeltasEqualTheMap) {
  map::VoxelMapConfig config;
  config.resolution_m = 0.05;
  map::ColorVoxelMap map(config);
  map.SetChangeTracking(true);
  ViewHub hub(ViewHubConfig{}, {{"server", "test"}});
  hub.PublishMapRebuilt({}, config.resolution_m);
  ClientMap early, late;
  const int early_id = hub.AddClient();
  early.Drain(hub, early_id);
  std::mt19937 rng(7);
  int late_id = 0;
  for (int i = 0; i < 12; ++i) {
    // Walls get nearer (the far ones are cleared: voxels freed) and change colour (recoloured);
    // every third is uncoloured (flag 0).
    const double depth = 3.0 - 0.12 * i;
    const std::array<uint8_t, 3> rgb{
        {static_cast<uint8_t>(20 * i), 200, static_cast<uint8_t>(255 - 20 * i)}};
    Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
    T_world_cam.translation() = Eigen::Vector3d(0.02 * i, 0.0, 0.0);
    map.Insert(Wall(depth, rgb, i % 3 != 2, &rng), T_world_cam);
    hub.PublishMapChanges(map.TakeChanges());
    if (i == 5) late_id = hub.AddClient();  // joins in the middle: snapshot, then deltas
    early.Drain(hub, early_id);
    if (late_id) late.Drain(hub, late_id);
    EXPECT_EQ(early.voxels, MapVoxels(map)) << "after insertion " << i;
  }
  EXPECT_EQ(late.voxels, MapVoxels(map));
  EXPECT_EQ(early.snapshots, 1);
  EXPECT_EQ(late.snapshots, 1);
  EXPECT_GE(early.deltas, 12);
  EXPECT_EQ(hub.OccupiedVoxels(), MapVoxels(map).size());
  EXPECT_GT(MapVoxels(map).size(), 300u);
}

TEST(ViewHub, ChangeTrackingReportsFreedVoxels) {
  map::ColorVoxelMap map(map::VoxelMapConfig{});
  map.SetChangeTracking(true);
  std::mt19937 rng(3);
  map.Insert(Wall(2.0, {{10, 20, 30}}, true, &rng), Eigen::Isometry3d::Identity());
  std::vector<map::VoxelState> first = map.TakeChanges();
  ASSERT_FALSE(first.empty());
  size_t occupied = 0;
  for (const map::VoxelState& s : first) {  // each reported state is the map's current one
    const auto q = map.Query(map.KeyCenter(s.key));
    EXPECT_EQ(s.occupied, q == map::ColorVoxelMap::Occupancy::kOccupied);
    occupied += s.occupied;
  }
  EXPECT_GT(occupied, 300u);
  EXPECT_TRUE(map.TakeChanges().empty()) << "taken changes are forgotten";
  // A farther wall seen through the first clears it, repeatedly, until its voxels are free.
  size_t freed = 0;
  for (int i = 0; i < 6; ++i) {
    map.Insert(Wall(3.0, {{10, 20, 30}}, true, &rng), Eigen::Isometry3d::Identity());
    for (const map::VoxelState& s : map.TakeChanges()) freed += !s.occupied;
  }
  EXPECT_GT(freed, occupied / 2);
}

TEST(ViewHub, SlowClientStaysBoundedAndIsResynced) {
  ViewHub hub(SmallQueue(), {});
  hub.PublishMapRebuilt({}, 0.05);
  const int slow = hub.AddClient(), fast = hub.AddClient();
  ClientMap slow_map, fast_map;
  slow_map.Drain(hub, slow);
  fast_map.Drain(hub, fast);
  std::map<uint64_t, uint32_t> truth;
  for (int i = 0; i < 400; ++i) {  // ~400 deltas of 50 voxels (~200 KB): beyond the 64 KB bound
    std::vector<map::VoxelState> changes;
    for (int j = 0; j < 50; ++j) {
      map::VoxelState s;
      s.key = {static_cast<uint16_t>(32768 + j), static_cast<uint16_t>(32768 + i), 32768};
      s.occupied = (i + j) % 7 != 0;
      s.colored = true;
      s.rgb = {static_cast<uint8_t>(i), static_cast<uint8_t>(j), 9};
      if (s.occupied)
        truth[PackKey(s.key)] = PackColor(s);
      else
        truth.erase(PackKey(s.key));
      changes.push_back(s);
    }
    hub.PublishMapChanges(changes);
    hub.PublishPose(i * 0.1, Eigen::Isometry3d::Identity());
    fast_map.Drain(hub, fast);
    EXPECT_LE(hub.QueuedBytes(slow), SmallQueue().client_queue_bytes);
  }
  EXPECT_GE(hub.Resnapshots(), 1u);
  slow_map.Drain(hub, slow);  // reads again: one fresh snapshot, not the backlog
  EXPECT_EQ(slow_map.snapshots, 2);
  EXPECT_EQ(slow_map.voxels, truth);
  EXPECT_EQ(fast_map.voxels, truth);
  EXPECT_EQ(fast_map.snapshots, 1) << "a client that keeps up never gets a resnapshot";
}

TEST(ViewHub, RebuildResyncsEveryClient) {
  ViewHub hub(ViewHubConfig{}, {});
  const int id = hub.AddClient();
  ClientMap c;
  c.Drain(hub, id);
  map::VoxelState s;
  s.key = {1, 2, 3};
  s.occupied = true;
  hub.PublishMapChanges({s});
  c.Drain(hub, id);
  EXPECT_EQ(c.voxels.size(), 1u);
  s.key = {4, 5, 6};
  hub.PublishMapRebuilt({s}, 0.1);
  c.Drain(hub, id);
  EXPECT_EQ(c.snapshots, 2);
  ASSERT_EQ(c.voxels.size(), 1u);
  EXPECT_EQ(c.voxels.begin()->first, PackKey({4, 5, 6}));
}

TEST(ViewHub, SnapshotOfAMillionVoxelsIsOneMessage) {
  std::vector<map::VoxelState> occupied(1000000);
  for (size_t i = 0; i < occupied.size(); ++i) {
    occupied[i].key = {static_cast<uint16_t>(i % 100), static_cast<uint16_t>(i / 100 % 100),
                       static_cast<uint16_t>(i / 10000)};
    occupied[i].occupied = true;
  }
  ViewHub hub(ViewHubConfig{}, {});
  hub.PublishMapRebuilt(occupied, 0.05);
  const int id = hub.AddClient();
  ViewMessage m;
  ASSERT_TRUE(hub.Next(id, 0.0, &m));  // hello
  ASSERT_TRUE(hub.Next(id, 0.0, &m));
  ASSERT_TRUE(m.binary);
  EXPECT_EQ(m.data->size(), 24 + 1000000 * kVoxelRecordBytes);
}

}  // namespace
}  // namespace tofslam::view
