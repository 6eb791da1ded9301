// Depth image -> cloud speed (issue 19: DepthToCloud at 64x48 <= 0.25 ms), and ICP's point
// selection on those clouds. The frames are the
// simulator's corridor_loop ToF frames (seed 1, 100 poses along the path), with the frontend's
// ICP cloud config (plane-fit normals, 7x7) and its map cloud config (no normals).
//   build/bin/cloud_bench [--benchmark_filter=Icp]
#include <benchmark/benchmark.h>

#include "frontend/depth_to_cloud.h"
#include "frontend/keyframe_frontend.h"
#include "frontend/point_selection.h"
#include "sensors/sim/scenario.h"
#include "sensors/sim/simulator.h"
#include "sensors/sim/tof_renderer.h"

namespace {

using namespace tofslam;

struct Frames {
  TofParameters tof;
  std::vector<DepthFrame> frames;
};

const Frames& CorridorFrames() {
  static const Frames f = [] {
    const sim::Scenario sc =
        sim::LoadScenario(std::string(TOFSLAM_DATASETS) + "/scenarios/corridor_loop.yaml");
    const sim::Scene scene = sim::PrepareScene(sc, {}, 1, 0, 0);
    const sim::Trajectory tr = sim::Trajectory::Build(sc.path);
    const sim::TofRenderer renderer(sc.tof, sc.tof_sim);
    Frames out;
    out.tof = sc.tof;
    for (int k = 0; k < 100; ++k) {
      const double t = k * 1.0;
      out.frames.push_back(renderer.Render(scene.quads, scene.materials,
                                           tr.T_world_base(t) * sc.T_base_cam, t, 1, k));
    }
    return out;
  }();
  return f;
}

void RunCloud(benchmark::State& state, const frontend::DepthToCloudConfig& config) {
  const Frames& f = CorridorFrames();
  size_t k = 0, points = 0;
  for (auto _ : state) {
    const PointCloud cloud = frontend::DepthToCloud(f.frames[k++ % f.frames.size()], f.tof, config);
    points += cloud.points.size();
    benchmark::DoNotOptimize(cloud.points.data());
  }
  state.counters["points"] = static_cast<double>(points) / static_cast<double>(k);
}

void BM_IcpCloud64x48(benchmark::State& state) {
  RunCloud(state, frontend::KeyframeFrontendConfig().icp_cloud);
}
BENCHMARK(BM_IcpCloud64x48)->Unit(benchmark::kMillisecond);

void BM_MapCloud64x48(benchmark::State& state) {
  frontend::DepthToCloudConfig config = frontend::KeyframeFrontendConfig().icp_cloud;
  config.compute_normals = false;
  config.keep_points_without_normal = true;
  RunCloud(state, config);
}
BENCHMARK(BM_MapCloud64x48)->Unit(benchmark::kMillisecond);

// ICP's point selection on the same clouds (part of every registration, icp_bench's ms).
void BM_SelectPoints64x48(benchmark::State& state) {
  const Frames& f = CorridorFrames();
  const frontend::KeyframeFrontendConfig config;
  std::vector<PointCloud> clouds;
  for (const auto& frame : f.frames)
    clouds.push_back(frontend::DepthToCloud(frame, f.tof, config.icp_cloud));
  size_t k = 0;
  for (auto _ : state) {
    const std::vector<int> selected =
        frontend::SelectPoints(clouds[k++ % clouds.size()], config.icp.selection);
    benchmark::DoNotOptimize(selected.data());
  }
}
BENCHMARK(BM_SelectPoints64x48)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
