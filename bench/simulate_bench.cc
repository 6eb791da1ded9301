// Simulator speed. BM_CorridorLoop generates the whole corridor_loop run (the target:
// <= 60 s on 2 cores); the per-frame benchmarks show where the time goes.
//   build/bin/simulate_bench --benchmark_filter=CorridorLoop
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

#include "sensors/sim/color_renderer.h"
#include "sensors/sim/scenario.h"
#include "sensors/sim/simulator.h"
#include "sensors/sim/tof_renderer.h"

namespace {

using namespace tofslam::sim;

Scenario Corridor() {
  return LoadScenario(std::string(TOFSLAM_DATASETS) + "/scenarios/corridor_loop.yaml");
}

void BM_TofFrame(benchmark::State& state) {
  const Scenario sc = Corridor();
  const Scene scene = PrepareScene(sc, {}, 1, 0, 0);
  const Trajectory tr = Trajectory::Build(sc.path);
  const TofRenderer tof(sc.tof, sc.tof_sim);
  uint64_t k = 0;
  for (auto _ : state) {
    const double t = (k % 2000) * 0.05;
    benchmark::DoNotOptimize(
        tof.Render(scene.quads, scene.materials, tr.T_world_base(t) * sc.T_base_cam, t, 1, k++));
  }
}
BENCHMARK(BM_TofFrame)->Unit(benchmark::kMillisecond);

void BM_ColorFrame(benchmark::State& state) {
  const Scenario sc = Corridor();
  const Scene scene = PrepareScene(sc, {}, 1, 0, 0);
  const Trajectory tr = Trajectory::Build(sc.path);
  const ColorRenderer rgb(sc.rgb.intrinsics, sc.rgb_sim);
  uint64_t k = 0;
  for (auto _ : state) {
    const double t = (k % 1000) * 0.1;
    benchmark::DoNotOptimize(rgb.Render(scene.quads, scene.materials,
                                        tr.T_world_base(t) * sc.T_base_cam * sc.T_cam_rgb, 1, k++));
  }
}
BENCHMARK(BM_ColorFrame)->Unit(benchmark::kMillisecond);

void BM_CorridorLoop(benchmark::State& state) {
  const Scenario sc = Corridor();
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("tofslam_simulate_bench_" + std::to_string(getpid())))
                              .string();
  SimResult r;
  for (auto _ : state) {
    std::filesystem::remove_all(dir);
    SimOptions opt;
    opt.seed = 1;
    opt.out_dir = dir;
    opt.threads = 2;
    r = Simulate(sc, opt);
  }
  uintmax_t bytes = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) bytes += e.file_size();
  }
  state.counters["depth_frames"] = r.depth_frames;
  state.counters["color_frames"] = r.color_frames;
  state.counters["run_MB"] = static_cast<double>(bytes) / 1e6;
  state.counters["path_m"] = r.path_length_m;
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_CorridorLoop)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
