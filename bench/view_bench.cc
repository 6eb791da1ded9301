// Browser view costs (apps/view): snapshot encode of 1 M occupied voxels (target <= 1 s), a
// delta for one keyframe insertion, and TakeChanges after an insertion (the mapping thread's
// extra cost). The end-to-end figures (latencies, bandwidth, SLAM latency with 8 clients) are
// printed by bench/view_live_bench.py on a real replay.
#include <benchmark/benchmark.h>

#include <chrono>
#include <random>
#include <thread>

#include "apps/view/view_hub.h"
#include "apps/view/view_protocol.h"
#include "map/color_voxel_map.h"

namespace tofslam::view {
namespace {

std::vector<map::VoxelState> Voxels(size_t n) {
  std::vector<map::VoxelState> v(n);
  std::mt19937 rng(1);
  for (size_t i = 0; i < n; ++i) {
    v[i].key = {static_cast<uint16_t>(32768 + i % 400),
                static_cast<uint16_t>(32768 + i / 400 % 400),
                static_cast<uint16_t>(32768 + i / 160000)};
    v[i].occupied = true;
    v[i].colored = rng() % 8 != 0;
    v[i].rgb = {static_cast<uint8_t>(rng()), static_cast<uint8_t>(rng()),
                static_cast<uint8_t>(rng())};
  }
  return v;
}

// What a connecting client costs the server: the hello, then the snapshot encoded from the
// hub's voxel table (under its lock), for 1 M voxels.
void BM_SnapshotEncode1M(benchmark::State& state) {
  ViewHub hub(ViewHubConfig{}, {});
  hub.PublishMapRebuilt(Voxels(1000000), 0.05);
  size_t bytes = 0;
  for (auto _ : state) {
    const int id = hub.AddClient();
    ViewMessage m;
    hub.Next(id, 0.0, &m);  // hello
    hub.Next(id, 0.0, &m);  // snapshot
    bytes = m.data->size();
    hub.RemoveClient(id);
  }
  state.counters["MB"] = static_cast<double>(bytes) / 1e6;
}
BENCHMARK(BM_SnapshotEncode1M)->Unit(benchmark::kMillisecond)->Iterations(5);

// How long a publisher (the pipeline thread's PublishPose) can wait while a client's 1 M voxel
// snapshot is being made: only the table copy holds the lock, the encoding does not.
void BM_PoseWhileSnapshot1M(benchmark::State& state) {
  ViewHub hub(ViewHubConfig{}, {});
  hub.PublishMapRebuilt(Voxels(1000000), 0.05);
  double worst_ms = 0.0;
  for (auto _ : state) {
    const int id = hub.AddClient();
    std::thread client([&] {
      ViewMessage m;
      hub.Next(id, 0.0, &m);
    });
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(300);
    while (std::chrono::steady_clock::now() < end) {
      const auto t0 = std::chrono::steady_clock::now();
      hub.PublishPose(0.0, Eigen::Isometry3d::Identity());
      worst_ms = std::max(
          worst_ms,
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    client.join();
    hub.RemoveClient(id);
  }
  state.counters["worst_publish_ms"] = worst_ms;
}
BENCHMARK(BM_PoseWhileSnapshot1M)->Unit(benchmark::kMillisecond)->Iterations(3);

// A keyframe's worth of changes (3000 voxels, a third new) diffed and encoded for 8 clients.
void BM_DeltaPublish(benchmark::State& state) {
  ViewHub hub(ViewHubConfig{}, {});
  hub.PublishMapRebuilt(Voxels(200000), 0.05);
  std::vector<int> ids;
  for (int i = 0; i < 8; ++i) ids.push_back(hub.AddClient());
  std::vector<map::VoxelState> changes = Voxels(3000);
  uint8_t shade = 0;
  for (auto _ : state) {
    for (auto& c : changes) c.rgb[0] = ++shade;
    hub.PublishMapChanges(changes);
    state.PauseTiming();
    ViewMessage m;
    for (int id : ids)
      while (hub.Next(id, 0.0, &m)) {
      }
    state.ResumeTiming();
  }
}
BENCHMARK(BM_DeltaPublish)->Unit(benchmark::kMicrosecond);

// A 160x120 cloud at 2-4 m: the insertion alone, and with change tracking + TakeChanges.
PointCloud Cloud(std::mt19937* rng) {
  PointCloud c;
  std::uniform_real_distribution<float> d(2.0f, 4.0f);
  for (int v = 0; v < 120; ++v) {
    for (int u = 0; u < 160; ++u) {
      const float z = d(*rng);
      c.points.emplace_back((u - 80) * 0.005f * z, (v - 60) * 0.005f * z, z);
      c.colors.push_back({100, 150, 200});
    }
  }
  return c;
}
void BM_InsertWithTracking(benchmark::State& state) {
  map::ColorVoxelMap map(map::VoxelMapConfig{});
  map.SetChangeTracking(state.range(0) != 0);
  std::mt19937 rng(2);
  const PointCloud cloud = Cloud(&rng);
  size_t changes = 0;
  for (auto _ : state) {
    map.Insert(cloud, Eigen::Isometry3d::Identity());
    if (state.range(0)) changes = map.TakeChanges().size();
  }
  state.counters["changes"] = static_cast<double>(changes);
}
BENCHMARK(BM_InsertWithTracking)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace tofslam::view

BENCHMARK_MAIN();
