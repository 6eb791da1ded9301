// Map insertion and export speed on a synthetic corridor loop like the original experiment's
// (25 m x 20 m centreline, 2 m wide, 2.5 m high, textured walls), seen by a side-looking 64x48 ToF
// camera and by a 160x120 cloud (a 640x480 depth image decimated by 4).
//   build/bin/map_bench                       per-cloud insertion times, whole-loop figures
//   TOFSLAM_MAP_BENCH_OUT=DIR build/bin/map_bench --benchmark_filter=Loop
//                                             also writes the loop's map.bt/.ot/.ply and PNGs to
//                                             DIR
#include <benchmark/benchmark.h>
#include <time.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "map/color_voxel_map.h"
#include "map/map_render.h"
#include "sensors/atomic_file.h"

namespace tofslam::map {
namespace {

constexpr double kLoopX = 25.0, kLoopY = 20.0, kHalfWidth = 1.0, kHeight = 2.5;
constexpr double kLoopLength = 2 * (kLoopX + kLoopY);

// First hit of the ray o + t d (t > 0) with the corridor's surfaces: the region between the
// outer box [-1, 26] x [-1, 21] and the inner box [1, 24] x [1, 19], floor 0, ceiling 2.5.
bool CastRay(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Eigen::Vector3d* hit,
             std::array<uint8_t, 3>* rgb) {
  const double ox0 = -kHalfWidth, ox1 = kLoopX + kHalfWidth, oy0 = -kHalfWidth,
               oy1 = kLoopY + kHalfWidth;
  const double ix0 = kHalfWidth, ix1 = kLoopX - kHalfWidth, iy0 = kHalfWidth,
               iy1 = kLoopY - kHalfWidth;
  double best = 1e9;
  int surface = -1;
  auto try_plane = [&](int axis, double value, int id, auto&& inside) {
    if (std::abs(d[axis]) < 1e-12) return;
    const double t = (value - o[axis]) / d[axis];
    if (t <= 1e-6 || t >= best) return;
    const Eigen::Vector3d p = o + t * d;
    if (inside(p)) {
      best = t;
      surface = id;
    }
  };
  auto in_z = [&](const Eigen::Vector3d& p) { return p.z() >= 0 && p.z() <= kHeight; };
  try_plane(0, ox0, 0,
            [&](const Eigen::Vector3d& p) { return in_z(p) && p.y() >= oy0 && p.y() <= oy1; });
  try_plane(0, ox1, 0,
            [&](const Eigen::Vector3d& p) { return in_z(p) && p.y() >= oy0 && p.y() <= oy1; });
  try_plane(1, oy0, 1,
            [&](const Eigen::Vector3d& p) { return in_z(p) && p.x() >= ox0 && p.x() <= ox1; });
  try_plane(1, oy1, 1,
            [&](const Eigen::Vector3d& p) { return in_z(p) && p.x() >= ox0 && p.x() <= ox1; });
  try_plane(0, ix0, 2,
            [&](const Eigen::Vector3d& p) { return in_z(p) && p.y() >= iy0 && p.y() <= iy1; });
  try_plane(0, ix1, 2,
            [&](const Eigen::Vector3d& p) { return in_z(p) && p.y() >= iy0 && p.y() <= iy1; });
  try_plane(1, iy0, 3,
            [&](const Eigen::Vector3d& p) { return in_z(p) && p.x() >= ix0 && p.x() <= ix1; });
  try_plane(1, iy1, 3,
            [&](const Eigen::Vector3d& p) { return in_z(p) && p.x() >= ix0 && p.x() <= ix1; });
  auto in_corridor = [&](const Eigen::Vector3d& p) {
    const bool in_outer = p.x() >= ox0 && p.x() <= ox1 && p.y() >= oy0 && p.y() <= oy1;
    const bool in_inner = p.x() > ix0 && p.x() < ix1 && p.y() > iy0 && p.y() < iy1;
    return in_outer && !in_inner;
  };
  try_plane(2, 0.0, 4, in_corridor);
  try_plane(2, kHeight, 5, in_corridor);
  if (surface < 0) return false;
  *hit = o + best * d;
  // Texture: 0.5 m panels along each wall, a darker band at the bottom, plain floor and ceiling.
  const double along = surface == 0 || surface == 2 ? hit->y() : hit->x();
  const bool panel = static_cast<int>(std::floor(along / 0.5)) % 2 == 0;
  static const std::array<uint8_t, 3> base[6] = {{{190, 120, 60}},  {{70, 130, 180}},
                                                 {{200, 190, 90}},  {{120, 170, 110}},
                                                 {{110, 110, 110}}, {{235, 235, 235}}};
  *rgb = base[surface];
  if (surface < 4) {
    const double f = (panel ? 1.0 : 0.8) * (hit->z() < 0.15 ? 0.5 : 1.0);
    for (auto& c : *rgb) c = static_cast<uint8_t>(c * f);
  }
  return true;
}

// Robot pose on the centreline (counter-clockwise) at arc length s; the camera 1 m up, looking
// left and 40 degrees forward, pitched 5 degrees down.
Eigen::Isometry3d CameraPoseAt(double s) {
  s = std::fmod(s, kLoopLength);
  Eigen::Vector2d p, heading;
  if (s < kLoopX) {
    p = {s, 0};
    heading = {1, 0};
  } else if (s < kLoopX + kLoopY) {
    p = {kLoopX, s - kLoopX};
    heading = {0, 1};
  } else if (s < 2 * kLoopX + kLoopY) {
    p = {kLoopX - (s - kLoopX - kLoopY), kLoopY};
    heading = {-1, 0};
  } else {
    p = {0, kLoopY - (s - 2 * kLoopX - kLoopY)};
    heading = {0, -1};
  }
  const double yaw = std::atan2(heading.y(), heading.x()) + (90.0 - 40.0) * M_PI / 180.0;
  Eigen::Matrix3d
      R_world_look;  // optical axes for a camera looking along world +x: z fwd, x right, y down
  R_world_look << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
               Eigen::AngleAxisd(5.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix() *
               R_world_look;
  T.translation() = Eigen::Vector3d(p.x(), p.y(), 1.0);
  return T;
}

PointCloud RenderCloud(const Eigen::Isometry3d& T_world_cam, int width, int height, double hfov_deg,
                       double vfov_deg) {
  PointCloud cloud;
  cloud.width = width;
  cloud.height = height;
  const double fx = (width / 2.0) / std::tan(0.5 * hfov_deg * M_PI / 180.0);
  const double fy = (height / 2.0) / std::tan(0.5 * vfov_deg * M_PI / 180.0);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const Eigen::Vector3d ray_cam((u + 0.5 - width / 2.0) / fx, (v + 0.5 - height / 2.0) / fy,
                                    1.0);
      Eigen::Vector3d hit;
      std::array<uint8_t, 3> rgb;
      if (!CastRay(T_world_cam.translation(), T_world_cam.linear() * ray_cam, &hit, &rgb)) continue;
      cloud.points.push_back((T_world_cam.inverse() * hit).cast<float>());
      cloud.colors.push_back(rgb);
      cloud.pixel_index.push_back(v * width + u);
    }
  }
  return cloud;
}

// CPU seconds of this thread: the machine is shared (2 cores, parallel builds), so wall time
// overstates single-threaded cost several times over when it is busy.
double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Insertion into a growing map as the robot drives at 0.8 m/s (4 cm per frame at 20 Hz).
void BM_InsertCloud(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0)), height = static_cast<int>(state.range(1));
  VoxelMapConfig config;
  config.discretize = state.range(2) != 0;
  ColorVoxelMap map(config);
  const double hfov = width == 64 ? 40.0 : 57.0, vfov = width == 64 ? 30.0 : 43.0;
  double s = 0.0;
  size_t points = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const Eigen::Isometry3d T_world_cam = CameraPoseAt(s);
    const PointCloud cloud = RenderCloud(T_world_cam, width, height, hfov, vfov);
    points += cloud.size();
    s += 0.04;
    state.ResumeTiming();
    map.Insert(cloud, T_world_cam);
  }
  state.counters["points_per_cloud"] = static_cast<double>(points) / state.iterations();
  state.counters["map_MB"] = map.Stats().memory_bytes / 1e6;
}
BENCHMARK(BM_InsertCloud)
    ->ArgNames({"w", "h", "discretize"})
    ->Args({64, 48, 1})
    ->Args({64, 48, 0})
    ->Args({160, 120, 1})
    ->Args({160, 120, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(400);

// The whole loop once with `frames` clouds (2300 = every ToF frame of a 115 s run; 600 =
// keyframes), then every export. Figures as counters, in CPU seconds of the mapping thread.
void BM_Loop(benchmark::State& state) {
  const int frames = static_cast<int>(state.range(0));
  const char* out = std::getenv("TOFSLAM_MAP_BENCH_OUT");
  for (auto _ : state) {
    ColorVoxelMap map(VoxelMapConfig{});
    double insert_s = 0.0;
    std::vector<TrajectoryOverlay> traj(2);
    traj[0] = {"estimate", {{220, 0, 0}}, {}};
    traj[1] = {"ground truth", {{0, 0, 0}}, {}};
    for (int i = 0; i < frames; ++i) {
      const double s = kLoopLength * i / frames;
      const Eigen::Isometry3d T = CameraPoseAt(s);
      const PointCloud cloud = RenderCloud(T, 64, 48, 40.0, 30.0);
      const double t0 = ThreadCpuSeconds();
      map.Insert(cloud, T);
      insert_s += ThreadCpuSeconds() - t0;
      traj[1].positions_m.push_back(T.translation());
      traj[0].positions_m.push_back(
          T.translation() + Eigen::Vector3d(0.05 * std::sin(s / 7), 0.05 * std::cos(s / 5), 0));
    }
    const std::string dir = out ? out : "/tmp/tofslam_map_bench";
    EnsureDirectory(dir);
    auto timed = [](auto&& f) {
      const double t0 = ThreadCpuSeconds();
      f();
      return ThreadCpuSeconds() - t0;
    };
    const MapStats stats = map.Stats();
    state.counters["insert_s"] = insert_s;
    state.counters["ms_per_cloud"] = 1000.0 * insert_s / frames;
    state.counters["occupied"] = static_cast<double>(stats.occupied_voxels);
    state.counters["known_m3"] = stats.known_volume_m3;
    state.counters["map_MB"] = stats.memory_bytes / 1e6;
    state.counters["stats_s"] = timed([&] { benchmark::DoNotOptimize(map.Stats()); });
    state.counters["bt_s"] = timed([&] { map.WriteBt(dir + "/map.bt"); });
    state.counters["ot_s"] = timed([&] { map.WriteOt(dir + "/map.ot"); });
    state.counters["ply_s"] = timed([&] { map.WritePly(dir + "/map.ply"); });
    state.counters["top_png_s"] = timed(
        [&] { RenderTopDownPng(map, traj, "corridor loop (synthetic)", dir + "/map_top.png"); });
    state.counters["side_png_s"] = timed(
        [&] { RenderSidePng(map, traj, "corridor loop (synthetic)", dir + "/map_side.png"); });
  }
}
BENCHMARK(BM_Loop)->ArgName("frames")->Arg(600)->Arg(2300)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace tofslam::map

BENCHMARK_MAIN();
