// Robot-camera calibration (frontend/robot_camera_calibration.h, paper section 2) on a short
// simulated calibration_floor run: the floor plane and the tracked landmark recover the true
// mount rotation within 0.3 deg although run.yaml's guess is several degrees off; a run without a
// landmark is a clear failure, not a crash.
#include "frontend/robot_camera_calibration.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "sensors/geometry.h"
#include "sensors/io/run_reader.h"
#include "sensors/sim/scenario.h"
#include "sensors/sim/simulator.h"
#include "test/temp_dir.h"

namespace tofslam::frontend {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::string TempRunDir(const std::string& tag) {
  return testing::MakeTempDir("robot-cam-calib-" + tag) + "/run";
}

sim::Scenario CalibrationFloor() {
  const std::string path = sim::ResolveScenarioPath("calibration_floor");
  EXPECT_FALSE(path.empty());
  return sim::LoadScenario(path);
}

TEST(RobotCameraCalibration, ShortCalibrationFloorRunRecoversTrueRotation) {
  const sim::Scenario sc = CalibrationFloor();
  const std::string dir = TempRunDir("floor");
  sim::SimOptions opt;
  opt.seed = 1;
  opt.out_dir = dir;
  opt.duration_s = 6.0;
  sim::Simulate(sc, opt);
  const RunReader run = RunReader::Open(dir);
  const sim::SimTruth truth = sim::LoadSimTruth(dir + "/truth.yaml");
  const RobotCameraCalibrationResult r = CalibrateRobotCamera(run, RobotCameraCalibrationConfig{});
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(r.ok) << r.reason;
  const double nominal_deg =
      RotationAngle(truth.T_base_cam.inverse() * run.config().T_base_cam) / kDeg;
  const double err_deg = RotationAngle(truth.T_base_cam.inverse() * r.T_base_cam) / kDeg;
  std::printf(
      "calibration_floor (%.1f s): nominal %.2f deg off, calibrated %.4f deg off; %d floor frames, "
      "track %d points over %.2f m\n",
      opt.duration_s, nominal_deg, err_deg, r.floor_frames, r.track_points, r.track_length_m);
  EXPECT_GT(nominal_deg, 2.0);  // the test is meaningful: the guess is far off
  EXPECT_LT(err_deg, 0.3);
  // The translation is the mechanical one of run.yaml, untouched.
  EXPECT_LT((r.T_base_cam.translation() - run.config().T_base_cam.translation()).norm(), 1e-12);
  EXPECT_NEAR(r.x_z_angle_deg, 90.0, 2.0);
  EXPECT_GE(r.track_length_m, RobotCameraCalibrationConfig{}.min_track_length_m);
}

TEST(RobotCameraCalibration, NoLandmarkIsAClearFailure) {
  sim::Scenario sc = CalibrationFloor();
  sc.scene.tags.clear();
  const std::string dir = TempRunDir("notag");
  sim::SimOptions opt;
  opt.seed = 2;
  opt.out_dir = dir;
  opt.duration_s = 2.0;
  opt.write_rgb = false;
  sim::Simulate(sc, opt);
  const RunReader run = RunReader::Open(dir);
  const RobotCameraCalibrationResult r = CalibrateRobotCamera(run, RobotCameraCalibrationConfig{});
  std::filesystem::remove_all(dir);
  EXPECT_FALSE(r.ok);
  EXPECT_GT(r.floor_frames, 0);  // the floor is still found
  EXPECT_FALSE(r.reason.empty());
}

}  // namespace
}  // namespace tofslam::frontend
