// slam_live end to end, as a user runs it (the real binary in a child process) on a short
// simulated corridor run:
//  - replay at sensor rate gives the same trajectory as slam_offline, with zero drops;
//  - --record writes a run that slam_offline turns into the live trajectory;
//  - an overload (replay far faster than real time, mapping slowed on purpose) drops depth
//    frames, keeps memory bounded and still ends with a valid map and trajectory;
//  - SIGINT in the middle of a run leaves complete map and trajectory files and exits 0.
// Latency is only checked for presence here: its figure lives in the measurements (note/README).
#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "apps/pipeline/offline_runner.h"
#include "sensors/io/tum_io.h"
#include "sensors/sim/simulator.h"
#include "test/apps/simulated_corridor.h"

namespace tofslam {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& tag) { return testing::MakeTempDir("live-" + tag); }

const std::string& CorridorRun() { return testing::SimulatedCorridor(4, 8.0); }

// Depth frames in the run (lines of depth.txt that are not comments).
int DepthFrameCount() {
  std::ifstream f(CorridorRun() + "/depth.txt");
  int n = 0;
  for (std::string line; std::getline(f, line);) n += !line.empty() && line[0] != '#';
  return n;
}

// Starts build/bin/slam_live with `args` (stdout and stderr to `log`); returns the child's pid.
pid_t StartLive(const std::vector<std::string>& args, const std::string& log) {
  const std::string exe = std::string(TOFSLAM_BIN_DIR) + "/slam_live";
  const pid_t pid = ::fork();
  if (pid == 0) {
    FILE* f = std::freopen(log.c_str(), "w", stdout);
    if (f) ::dup2(::fileno(stdout), STDERR_FILENO);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(exe.c_str()));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(exe.c_str(), argv.data());
    std::_Exit(127);
  }
  return pid;
}

// Waits for the child at most `timeout_s` (then kills it); returns its exit status, or -1 when
// it did not exit normally.
int WaitLive(pid_t pid, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      ADD_FAILURE() << "slam_live did not finish within " << timeout_s << " s";
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string ReadAll(const std::string& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream f(path);
  return nlohmann::json::parse(f, nullptr, false);
}

// Largest position difference between two trajectories at the same stamps (1 ms apart at most);
// `matched` receives how many stamps matched.
double MaxPositionDifference(const std::vector<StampedPose>& a, const std::vector<StampedPose>& b,
                             size_t* matched) {
  double worst = 0.0;
  *matched = 0;
  size_t j = 0;
  for (const StampedPose& p : a) {
    while (j < b.size() && b[j].stamp < p.stamp - 1e-3) ++j;
    if (j == b.size() || std::abs(b[j].stamp - p.stamp) > 1e-3) continue;
    ++*matched;
    worst = std::max(worst, (p.pose.translation() - b[j].pose.translation()).norm());
  }
  return worst;
}

// The outputs every run must leave complete: a loadable .bt and .ot, a parsable trajectory with
// one pose per processed depth frame, report.json and live_stats.json, and no temporary file.
void ExpectCompleteOutputs(const std::string& out) {
  octomap::OcTree bt(0.1);
  EXPECT_TRUE(bt.readBinary(out + "/map.bt")) << out;
  EXPECT_GT(bt.size(), 100u);
  std::unique_ptr<octomap::AbstractOcTree> ot(octomap::AbstractOcTree::read(out + "/map.ot"));
  EXPECT_TRUE(ot && dynamic_cast<octomap::ColorOcTree*>(ot.get()));
  const nlohmann::json stats = ReadJson(out + "/live_stats.json");
  ASSERT_FALSE(stats.is_discarded());
  // How many frames are processed depends on the machine's speed (the sanitizer build is slow
  // enough to drop most of them at 20x); every processed one has its pose.
  const size_t processed = stats["depth_frames_processed"].get<size_t>();
  EXPECT_GE(processed, 2u);
  EXPECT_EQ(ReadTumFile(out + "/trajectory.tum").size(), processed);
  EXPECT_FALSE(ReadJson(out + "/report.json").is_discarded());
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
}

pipeline::OfflineResult Offline(const std::string& run, const std::string& out) {
  pipeline::OfflineOptions o;
  o.run_dir = run;
  o.out_dir = out;
  o.mode = "window";
  o.progress = false;
  return pipeline::RunOffline(o);
}

TEST(SlamLive, ReplayAtSensorRateMatchesOfflineAndRecordingReplaysToTheSameTrajectory) {
  const std::string out = TempDir("replay");
  const std::string rec = out + "/recorded";
  // A depth queue longer than the run: a loaded machine or the sanitizer build (several times
  // slower than real time) must not turn this correctness test into a timing one. Zero drops at
  // the default queue depth on the Release build is a measured figure (README / issue note);
  // the overload test checks that drops happen and are counted.
  const pid_t pid =
      StartLive({"--source", "replay:" + CorridorRun(), "--rate", "1", "--out", out + "/live",
                 "--record", rec, "--no-status", "--depth-queue", "100000"},
                out + "/log.txt");
  ASSERT_EQ(WaitLive(pid, 240.0), 0) << ReadAll(out + "/log.txt");
  ExpectCompleteOutputs(out + "/live");

  const nlohmann::json stats = ReadJson(out + "/live/live_stats.json");
  ASSERT_FALSE(stats.is_discarded());
  for (const char* key : {"latency_median_ms", "dropped_frames", "peak_rss_mb"}) {
    EXPECT_TRUE(stats.contains(key)) << key;
  }
  EXPECT_EQ(stats["dropped_frames"].get<int>(), 0);
  EXPECT_GE(stats["latency_median_ms"].get<double>(), 0.0);
  // The global graph's last solution moved the poses: the live map was rebuilt from the stored
  // keyframe clouds (test/apps/mapping_thread_test.cc checks what a rebuild gives).
  EXPECT_GE(stats["map_rebuilds"].get<int>(), 1);
  // CPU time of the process against wall time: positive, and at most both cores.
  EXPECT_GT(stats["cpu_s"].get<double>(), 0.0);
  EXPECT_LE(stats["cpu_s"].get<double>(), 2.0 * stats["wall_s"].get<double>() + 0.5);
  EXPECT_NE(ReadAll(out + "/log.txt").find("% of one core"), std::string::npos);

  const std::vector<StampedPose> live = ReadTumFile(out + "/live/trajectory.tum");
  const pipeline::OfflineResult off = Offline(CorridorRun(), out + "/offline");
  const std::vector<StampedPose> offline = ReadTumFile(out + "/offline/trajectory.tum");
  size_t matched = 0;
  EXPECT_LT(MaxPositionDifference(live, offline, &matched), 0.005);
  EXPECT_EQ(matched, offline.size());
  EXPECT_EQ(live.size(), offline.size());

  // The recording is a run directory: slam_offline on it gives the live trajectory.
  const pipeline::OfflineResult from_rec = Offline(rec, out + "/from_recording");
  const std::vector<StampedPose> replayed = ReadTumFile(out + "/from_recording/trajectory.tum");
  EXPECT_LT(MaxPositionDifference(replayed, live, &matched), 0.005);
  EXPECT_EQ(matched, live.size());
  ASSERT_TRUE(from_rec.report["ate_rmse_m"].is_number());  // the recording kept the ground truth
  EXPECT_NEAR(from_rec.report["ate_rmse_m"].get<double>(), off.report["ate_rmse_m"].get<double>(),
              0.002);
}

// Overloaded for real: replayed at 1000x with a 1 cm map, whose insertions (about 100 times the
// voxels of the default 5 cm) keep the mapping queue full, so the pipeline waits on it. (At 20x
// the pipeline kept up once tag detection got faster; at 1000x here 48 of 161 frames drop.)
TEST(SlamLive, OverloadDropsDepthFramesKeepsMemoryBoundedAndEndsWithValidOutputs) {
  const std::string out = TempDir("overload");
  const pid_t pid = StartLive({"--source", "replay:" + CorridorRun(), "--rate", "1000", "--out",
                               out + "/live", "--set", "map.resolution_m=0.01", "--no-status"},
                              out + "/log.txt");
  ASSERT_EQ(WaitLive(pid, 240.0), 0) << ReadAll(out + "/log.txt");
  ExpectCompleteOutputs(out + "/live");
  const nlohmann::json stats = ReadJson(out + "/live/live_stats.json");
  ASSERT_FALSE(stats.is_discarded());
  EXPECT_GT(stats["dropped_frames"].get<int>(), 0);
  EXPECT_EQ(stats["depth_frames_received"].get<int>(), DepthFrameCount());
  // Bounded queues: far below what holding every frame and cloud would take (the sanitizer
  // build's shadow memory is allowed for).
  EXPECT_LT(stats["peak_rss_mb"].get<double>(), 1500.0);
}

TEST(SlamLive, SigintMidRunLeavesCompleteMapAndTrajectory) {
  const std::string out = TempDir("sigint");
  const pid_t pid = StartLive(
      {"--source", "replay:" + CorridorRun(), "--rate", "1", "--out", out + "/live", "--no-status"},
      out + "/log.txt");
  // Interrupt half way through the 8 s run.
  std::this_thread::sleep_for(std::chrono::seconds(4));
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  ASSERT_EQ(WaitLive(pid, 240.0), 0) << ReadAll(out + "/log.txt");
  ExpectCompleteOutputs(out + "/live");
  // Interrupted: fewer poses than the run has frames.
  EXPECT_LT(static_cast<int>(ReadTumFile(out + "/live/trajectory.tum").size()), DepthFrameCount());
}

}  // namespace
}  // namespace tofslam
