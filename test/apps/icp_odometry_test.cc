// build/bin/icp_odometry end to end: on a short simulated corridor run one camera pose per depth
// frame in TUM format, the first one the run's ground-truth camera pose; on the 700 real 7-Scenes
// frames (imported by run_import; skipped without ../shared/data; the first 120 under the
// sanitizers) ATE within the 5 cm; a missing run ends with a clear error and no output.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "apps/eval/trajectory_metrics.h"
#include "sensors/io/run_reader.h"
#include "sensors/io/tum_io.h"
#include "test/apps/simulated_corridor.h"

namespace tofslam {
namespace {

// Runs the binary with `args`, stdout and stderr to `log`; returns the exit status.
int RunIcpOdometry(const std::string& args, const std::string& log) {
  const std::string cmd =
      std::string(TOFSLAM_BIN_DIR) + "/icp_odometry " + args + " > " + log + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(IcpOdometryApp, CorridorRunGivesOnePosePerDepthFrameFromTheGroundTruthStart) {
  const std::string run_dir = testing::SimulatedCorridor(3, 12.0);
  const std::string out_dir = testing::MakeTempDir("icp-odometry");
  const std::string traj_path = out_dir + "/traj.tum";
  ASSERT_EQ(RunIcpOdometry(run_dir + " --out " + traj_path, out_dir + "/log.txt"), 0)
      << ReadAll(out_dir + "/log.txt");

  const RunReader run = RunReader::Open(run_dir);
  const std::vector<StampedPose> traj = ReadTumFile(traj_path);
  ASSERT_EQ(traj.size(), run.depth().size());
  std::vector<StampedPose> gt;
  for (size_t i = 0; i < traj.size(); ++i) {
    EXPECT_NEAR(traj[i].stamp, run.depth()[i].stamp, 1e-6);
    gt.push_back({run.depth()[i].stamp, *GroundTruthCameraAt(run, run.depth()[i].stamp)});
  }
  // The first pose is the ground-truth camera pose (the TUM file keeps 4 decimals of metres).
  EXPECT_LT((traj.front().pose.translation() - gt.front().pose.translation()).norm(), 1e-3);
  EXPECT_LT(RotationAngle(traj.front().pose.inverse() * gt.front().pose), 1e-3);
  // No accuracy bound here: the simulated camera faces the corridor wall, so the motion along it
  // is unobservable to ICP and rests on the constant-velocity guess (ATE 2.2 m over these 12 s;
  // the pipeline takes that motion from the wheels). Accuracy is checked on real frames below.
  const eval::TrajectoryErrors e = eval::EvaluateTrajectory(gt, traj, {});
  std::printf("icp_odometry, 12 s simulated corridor: ATE %.3f m over %zu poses\n", e.ate_rmse_m,
              e.pairs);
  EXPECT_EQ(e.pairs, traj.size());
}

// Frames registered in the 7-Scenes test: all 700 in the normal build; under ASan + UBSan (about
// 30x slower here, 244 s for the 700 frames on the idle machine) the first 120, which still cover
// some 40 keyframes, so the sanitizers see every code path within the test time limit.
#ifdef TOFSLAM_SANITIZED
constexpr size_t kSevenScenesFrames = 120;
#else
constexpr size_t kSevenScenesFrames = 700;
#endif

TEST(IcpOdometryApp, RealSevenScenesFramesWithinFiveCentimetres) {
  const std::string src = std::string(TOFSLAM_SHARED_DATA) + "/7scenes_redkitchen_seq01";
  if (!std::filesystem::exists(src + "/frame-000000.depth.png"))
    GTEST_SKIP() << "no 7-Scenes frames in " << src;
  const std::string dir = testing::MakeTempDir("icp-odometry-7scenes");
  const std::string import = std::string(TOFSLAM_BIN_DIR) + "/run_import --format 7scenes " + src +
                             " " + dir + "/run > " + dir + "/import.txt 2>&1";
  ASSERT_EQ(std::system(import.c_str()), 0) << ReadAll(dir + "/import.txt");
  const std::string args =
      dir + "/run --out " + dir + "/traj.tum --max-frames " + std::to_string(kSevenScenesFrames);
  ASSERT_EQ(RunIcpOdometry(args, dir + "/log.txt"), 0) << ReadAll(dir + "/log.txt");
  const std::vector<StampedPose> traj = ReadTumFile(dir + "/traj.tum");
  ASSERT_EQ(traj.size(), kSevenScenesFrames);
  const eval::TrajectoryErrors e =
      eval::EvaluateTrajectory(ReadTumFile(dir + "/run/groundtruth.txt"), traj, {});
  std::printf("icp_odometry, 7-Scenes redkitchen %zu frames: ATE %.4f m\n", kSevenScenesFrames,
              e.ate_rmse_m);
  EXPECT_EQ(e.pairs, kSevenScenesFrames);
  EXPECT_LT(e.ate_rmse_m, 0.05);
}

TEST(IcpOdometryApp, MissingRunIsAClearErrorAndWritesNothing) {
  const std::string out_dir = testing::MakeTempDir("icp-odometry-bad");
  const std::string missing = out_dir + "/no_such_run";
  EXPECT_NE(RunIcpOdometry(missing + " --out " + out_dir + "/traj.tum", out_dir + "/log.txt"), 0);
  EXPECT_NE(ReadAll(out_dir + "/log.txt").find("no_such_run"), std::string::npos)
      << ReadAll(out_dir + "/log.txt");
  EXPECT_FALSE(std::filesystem::exists(out_dir + "/traj.tum"));
}

}  // namespace
}  // namespace tofslam
