// slam_live --source SPEC [--source SPEC ...] [--rate R] [--out DIR] ...
// The slam_offline pipeline in real time on sensors that arrive when they arrive.
//   replay:RUN            a logged run at --rate R times sensor time (1 = real time)
//   rosbag:BAG            a ROS 1 bag (imported first, then replayed like a run)
//   sim:SCENARIO          the simulator (run generated first, then replayed at sensor rate)
//   openni2[:URI]         an OpenNI2 depth camera (Kinect, Xtion, Orbbec)
//   v4l2:/dev/videoN      a colour camera through OpenCV's V4L2 capture
//   udp:[HOST:]PORT       wheel encoders, lines "stamp left_ticks right_ticks [steering_rad]"
//   serial:/dev/ttyX[@B]  the same line protocol over a serial port
//   --serve [HOST:]PORT   the live map in a browser (apps/view; token needed off loopback)
// SIGINT / SIGTERM drain the queues, finalize the window, write map and trajectory, exit 0.
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <thread>

#include "apps/pipeline/allocator_policy.h"
#include "apps/pipeline/bag_replay.h"
#include "apps/pipeline/live_runner.h"
#include "apps/pipeline/sim_live.h"
#include "apps/pipeline/view_feed.h"
#include "apps/view/view_server.h"
#include "sensors/io/run_config_io.h"
#include "sensors/io/run_reader.h"
#include "sensors/live/replay_source.h"
#include "sensors/live/source_factory.h"

namespace {
std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop.store(true); }

// The command line: the pipeline's LiveOptions and what main resolves into them.
struct Args {
  std::vector<std::string> specs;
  double rate = 1.0;
  std::string calibration, landmarks_path;
  int seed = 1;
  std::string serve, token;
  double serve_linger_s = 0.0;
  tofslam::pipeline::LiveOptions o;
};

void AddOptions(CLI::App& app, Args* a) {
  tofslam::pipeline::LiveOptions& o = a->o;
  app.add_option("--source", a->specs, "source spec (repeatable), see --help header")->required();
  app.add_option("--rate", a->rate, "replay speed (1 = sensor time, 0 = as fast as possible)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--out", o.out_dir, "output directory")->capture_default_str();
  app.add_option("--mode", o.mode, "window, kf, odometry or icp")
      ->check(CLI::IsMember({"window", "kf", "odometry", "icp"}));
  app.add_option("--config", o.config_path, "pipeline configuration YAML")
      ->check(CLI::ExistingFile);
  app.add_option("--set", o.overrides,
                 "KEY.PATH=VALUE: one config field, as in the YAML (e.g. icp.max_iterations=20)");
  app.add_option("--calibration", a->calibration, "run.yaml with the device calibration")
      ->check(CLI::ExistingFile);
  app.add_option("--landmarks", a->landmarks_path, "landmarks.yaml for device sources")
      ->check(CLI::ExistingFile);
  app.add_option("--seed", a->seed, "simulator seed for sim:SCENARIO")->capture_default_str();
  app.add_option("--snapshot-every", o.snapshot_every_s, "map snapshot period (s), 0 = end only")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--pose-stdout", o.poses_to_stdout, "print the current pose as TUM lines");
  app.add_option("--pose-udp", o.pose_udp, "send TUM pose lines to HOST:PORT");
  app.add_option("--record", o.record_dir, "write everything received as a run directory");
  app.add_option("--depth-queue", o.depth_queue_capacity, "depth frames that may wait")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_flag("!--no-status", o.status_line, "no status line on stderr");
  app.add_option("--serve", a->serve, "browser view on [HOST:]PORT (HOST defaults to 127.0.0.1)");
  app.add_option("--token", a->token, "view access token (else env TOFSLAM_VIEW_TOKEN)");
  app.add_option("--serve-linger", a->serve_linger_s, "keep serving the final map this long (s)")
      ->check(CLI::Range(0.0, 1e6));
}

// Every --source opened: replay:, rosbag: and sim: become a replayed run (whose calibration,
// landmarks and ground truth the pipeline takes), the rest are devices (--calibration needed).
// The runs and the bags' imports must outlive the sources.
void OpenSources(Args* a, std::vector<std::shared_ptr<tofslam::RunReader>>* runs,
                 std::vector<std::unique_ptr<tofslam::pipeline::BagReplayDir>>* bags) {
  tofslam::pipeline::LiveOptions& o = a->o;
  bool have_config = false;
  if (!a->calibration.empty()) {
    o.run_config = tofslam::LoadRunConfig(a->calibration);
    have_config = true;
  }
  if (!a->landmarks_path.empty()) o.landmarks = tofslam::LoadLandmarkMap(a->landmarks_path);
  tofslam::SourceOptions so;
  so.rate = a->rate;
  for (const std::string& spec : a->specs) {
    std::string run_dir;
    if (spec.rfind("replay:", 0) == 0) {
      run_dir = spec.substr(7);
    } else if (spec.rfind("rosbag:", 0) == 0) {
      bags->push_back(std::make_unique<tofslam::pipeline::BagReplayDir>(
          spec.substr(7), a->calibration, a->landmarks_path));
      run_dir = bags->back()->run_dir();
    } else if (spec.rfind("sim:", 0) == 0) {
      run_dir = tofslam::pipeline::SimulateForLive(spec.substr(4), a->seed, o.out_dir);
    }
    if (run_dir.empty()) {
      o.sources.push_back(tofslam::OpenSource(spec, so));
      continue;
    }
    auto run = std::make_shared<tofslam::RunReader>(tofslam::RunReader::Open(run_dir));
    if (!have_config || !bags->empty()) {  // a bag's import holds its intrinsics and mounts
      o.run_config = run->config();
      have_config = true;
    }
    if (!o.landmarks) o.landmarks = run->landmarks();
    o.groundtruth = run->groundtruth();
    if (!run->depth().empty()) o.first_depth_stamp = run->depth().front().stamp;
    o.run_name = run->config().name;
    runs->push_back(run);  // the replay source reads from it until the end
    o.sources.push_back(std::make_unique<tofslam::ReplaySource>(*run, a->rate));
  }
  if (!have_config) throw std::invalid_argument("device sources need --calibration run.yaml");
}

// The browser view (--serve): its hub is the pipeline's view.
void StartView(Args* a, std::unique_ptr<tofslam::view::ViewHub>* hub,
               std::unique_ptr<tofslam::view::ViewServer>* server) {
  tofslam::view::ViewServerOptions so_view;
  tofslam::view::ParseServeSpec(a->serve, &so_view);
  so_view.token = tofslam::view::TokenFromFlagOrEnv(a->token);
  *hub = std::make_unique<tofslam::view::ViewHub>(
      tofslam::view::ViewHubConfig{}, tofslam::pipeline::ViewInfo(a->o.run_config, "slam_live"));
  *server = std::make_unique<tofslam::view::ViewServer>(hub->get(), so_view);
  std::cerr << "slam_live: view at " << (*server)->url() << std::endl;
  a->o.view = hub->get();
}

}  // namespace

int main(int argc, char** argv) {
  tofslam::pipeline::KeepFreedMemoryForReuse();
  CLI::App app{"tofslam in real time: replay, simulator or devices"};
  Args a;
  AddOptions(app, &a);
  CLI11_PARSE(app, argc, argv);

  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  try {
    std::vector<std::shared_ptr<tofslam::RunReader>> runs;
    std::vector<std::unique_ptr<tofslam::pipeline::BagReplayDir>> bags;
    OpenSources(&a, &runs, &bags);
    std::unique_ptr<tofslam::view::ViewHub> hub;
    std::unique_ptr<tofslam::view::ViewServer> server;
    if (!a.serve.empty()) StartView(&a, &hub, &server);
    const int status = tofslam::pipeline::RunLive(std::move(a.o), &g_stop);
    for (double t = 0.0; server && t < a.serve_linger_s && !g_stop.load(); t += 0.05) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return status;
  } catch (const std::exception& e) {
    std::cerr << "slam_live: " << e.what() << "\n";
    return 1;
  }
}
