// Appearance search speed (issue 20, item 1: the fallback when the pose is lost) against the
// number of keyframes in the index, brute force (shortlist 0) against the hashed shortlist
// (frontend/descriptor_hash.h). Keyframes: the simulator's corridor_loop (seed 1, true poses)
// every 0.5 s, cycled to fill larger indexes; queries: 20 frames 0.25 s after a stored one.
// Counters: found = queries whose best match was stored within 1 m of the query's pose;
// ms_per_query; index_mb.
//   build/bin/appearance_bench
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>

#include "frontend/appearance_index.h"
#include "frontend/depth_to_cloud.h"
#include "sensors/sim/color_renderer.h"
#include "sensors/sim/scenario.h"
#include "sensors/sim/simulator.h"
#include "sensors/sim/tof_renderer.h"

namespace {

using namespace tofslam;

struct View {
  ColorImage rgb;
  PointCloud cloud;
  Eigen::Vector3d position;
};

struct Views {
  sim::Scenario sc;
  std::vector<View> stored, queries;
};

const Views& CorridorViews() {
  static const Views v = [] {
    Views out;
    out.sc = sim::LoadScenario(std::string(TOFSLAM_DATASETS) + "/scenarios/corridor_loop.yaml");
    const sim::Scene scene = sim::PrepareScene(out.sc, {}, 1, 0, 0);
    const sim::Trajectory tr = sim::Trajectory::Build(out.sc.path);
    const sim::TofRenderer tof(out.sc.tof, out.sc.tof_sim);
    const sim::ColorRenderer rgb(out.sc.rgb.intrinsics, out.sc.rgb_sim);
    auto view_at = [&](double t, uint64_t k) {
      const Eigen::Isometry3d T_world_cam = tr.T_world_base(t) * out.sc.T_base_cam;
      View w;
      w.rgb.image = rgb.Render(scene.quads, scene.materials, T_world_cam * out.sc.T_cam_rgb, 1, k);
      w.cloud = frontend::DepthToCloud(
          tof.Render(scene.quads, scene.materials, T_world_cam, t, 1, k), out.sc.tof, {});
      w.position = tr.T_world_base(t).translation();
      return w;
    };
    uint64_t k = 0;
    for (double t = 0; t < tr.duration_s(); t += 0.5) out.stored.push_back(view_at(t, k++));
    for (int i = 0; i < 20; ++i)
      out.queries.push_back(view_at(tr.duration_s() * (i + 0.5) / 20 + 0.25, k++));
    return out;
  }();
  return v;
}

// Args: keyframes in the index, shortlist_size.
void BM_AppearanceQuery(benchmark::State& state) {
  const Views& v = CorridorViews();
  frontend::AppearanceConfig config;
  config.shortlist_size = static_cast<int>(state.range(1));
  frontend::AppearanceIndex index(config, v.sc.rgb, v.sc.T_cam_rgb);
  const int64_t n = state.range(0);
  for (int64_t id = 0; id < n; ++id) {
    const View& w = v.stored[static_cast<size_t>(id) % v.stored.size()];
    index.AddKeyframe(id, w.rgb, w.cloud);
  }
  int found = 0, queries = 0;
  const auto start = std::chrono::steady_clock::now();
  for (auto _ : state) {
    for (const View& q : v.queries) {
      const std::vector<frontend::AppearanceMatch> m = index.Query(q.rgb, n);
      ++queries;
      if (!m.empty()) {
        const View& best = v.stored[static_cast<size_t>(m[0].keyframe_id) % v.stored.size()];
        found += (best.position - q.position).norm() < 1.0;
      }
    }
  }
  state.counters["found"] = static_cast<double>(found) / std::max(queries, 1);
  state.counters["ms_per_query"] =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() /
      std::max(queries, 1);
  state.counters["index_mb"] = static_cast<double>(index.MemoryBytes()) / 1e6;
}
BENCHMARK(BM_AppearanceQuery)
    ->ArgsProduct({{200, 1000, 4000}, {0, 10}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
