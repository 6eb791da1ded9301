// calibrate_robot_camera RUN [--out FILE]: the robot-camera rotation from a calibration_floor run
// (paper section 2; frontend/robot_camera_calibration.h). Writes a YAML with a T_base_cam block
// that run.yaml accepts, prints the residuals and, when the run has truth.yaml,
// "rotation_error_deg VALUE".
#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "frontend/robot_camera_calibration.h"
#include "sensors/atomic_file.h"
#include "sensors/geometry.h"
#include "sensors/input_error.h"
#include "sensors/interrupt_cleanup.h"
#include "sensors/io/run_reader.h"
#include "sensors/sim/sim_truth.h"
#include "sensors/yaml_fields.h"

namespace {

int Run(const std::string& run_dir, const std::string& out_path) {
  using namespace tofslam;
  const RunReader run = RunReader::Open(run_dir);
  std::fprintf(stderr, "calibrate_robot_camera: %zu depth frames\n", run.depth().size());
  const frontend::RobotCameraCalibrationResult r =
      frontend::CalibrateRobotCamera(run, frontend::RobotCameraCalibrationConfig{});
  if (!r.ok) {
    std::fprintf(stderr, "calibrate_robot_camera: %s\n", r.reason.c_str());
    return 1;
  }
  std::printf("floor_frames %d\nfloor_rms_m %.4f\nfloor_normal_spread_deg %.3f\n", r.floor_frames,
              r.floor_rms_m, r.floor_normal_spread_deg);
  std::printf("track_points %d\ntrack_length_m %.3f\ntrack_line_rms_m %.4f\nx_z_angle_deg %.3f\n",
              r.track_points, r.track_length_m, r.track_line_rms_m, r.x_z_angle_deg);
  const double nominal_change =
      RotationAngle(run.config().T_base_cam.inverse() * r.T_base_cam) * 180.0 / M_PI;
  std::printf("change_from_nominal_deg %.3f\n", nominal_change);
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap << YAML::Key << "T_base_cam" << YAML::Value;
  EmitPose(out, r.T_base_cam);
  out << YAML::EndMap;
  const std::string text = std::string("# calibrate_robot_camera ") + run_dir +
                           " (rotation: floor normal + straight drive; translation: run.yaml)\n" +
                           out.c_str() + "\n";
  if (!out_path.empty()) {
    WriteFileAtomic(out_path, text);
  } else {
    std::printf("%s", text.c_str());
  }
  const std::string truth_path = run_dir + "/truth.yaml";
  if (std::filesystem::exists(truth_path)) {
    const sim::SimTruth truth = sim::LoadSimTruth(truth_path);
    const double e = RotationAngle(truth.T_base_cam.inverse() * r.T_base_cam) * 180.0 / M_PI;
    std::printf("rotation_error_deg %.4f\n", e);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  tofslam::InstallInterruptCleanup();  // no orphan temporary files on SIGINT / SIGTERM
  CLI::App app{"Robot-camera rotation from a calibration_floor run (floor plane + straight drive)"};
  std::string run_dir, out_path;
  app.add_option("RUN", run_dir, "run directory")->required();
  app.add_option("--out", out_path, "output YAML (default: stdout)");
  CLI11_PARSE(app, argc, argv);
  try {
    return Run(run_dir, out_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "calibrate_robot_camera: %s\n", e.what());
    return 2;
  }
}
