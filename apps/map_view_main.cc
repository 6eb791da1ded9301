// map_view MAP.ot [--trajectory T.tum] --serve [HOST:]PORT [--token T]
// Serves a saved coloured map (slam_offline / slam_live's map.ot) in the browser view of
// slam_live --serve (same page, same protocol), with the trajectory when given. Runs until
// SIGINT / SIGTERM.
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <thread>

#include "apps/view/view_hub.h"
#include "apps/view/view_server.h"
#include "map/color_voxel_map.h"
#include "sensors/io/tum_io.h"

namespace {
std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop.store(true); }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"serve a saved coloured voxel map (.ot) to a web browser"};
  std::string map_path, trajectory_path, serve = "8080", token;
  app.add_option("map", map_path, "ColorOcTree .ot file (map.ot)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--trajectory", trajectory_path, "TUM trajectory to draw (T_world_base)")
      ->check(CLI::ExistingFile);
  app.add_option("--serve", serve, "[HOST:]PORT (HOST defaults to 127.0.0.1)")
      ->capture_default_str();
  app.add_option("--token", token, "access token (else env TOFSLAM_VIEW_TOKEN)");
  CLI11_PARSE(app, argc, argv);

  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  try {
    tofslam::view::ViewServerOptions options;
    tofslam::view::ParseServeSpec(serve, &options);
    options.token = tofslam::view::TokenFromFlagOrEnv(token);
    const tofslam::map::ColorVoxelMap map = tofslam::map::ColorVoxelMap::ReadOt(map_path);
    tofslam::view::ViewHub hub(tofslam::view::ViewHubConfig{},
                               {{"server", "map_view"}, {"run", map_path}});
    const std::vector<tofslam::map::VoxelState> voxels = map.OccupiedVoxelStates();
    hub.PublishMapRebuilt(voxels, map.config().resolution_m);
    if (!trajectory_path.empty()) {
      const std::vector<tofslam::StampedPose> trajectory = tofslam::ReadTumFile(trajectory_path);
      hub.PublishTrajectory(trajectory);
      if (!trajectory.empty()) hub.PublishPose(trajectory.back().stamp, trajectory.back().pose);
    }
    hub.PublishEnd();
    tofslam::view::ViewServer server(&hub, options);
    std::cerr << "map_view: " << voxels.size() << " occupied voxels, view at " << server.url()
              << std::endl;
    while (!g_stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "map_view: " << e.what() << "\n";
    return 1;
  }
}
