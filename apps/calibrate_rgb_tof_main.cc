// calibrate_rgb_tof RUN [--out FILE]: colour-ToF registration from a chessboard run (paper
// section 4; frontend/rgb_tof_calibration.h). Writes a YAML with the `tof: intrinsics:`,
// `rgb: intrinsics:` and `T_cam_rgb:` blocks in run.yaml's keys, prints the RMS reprojection
// errors and, when the run has truth.yaml, `rotation_error_deg VALUE`, `translation_error_m VALUE`
// and the intrinsics errors (the simulator's run.yaml intrinsics are the true ones).
// The board: --board COLSxROWS / --square-m, else truth.yaml's chessboard, else the bundled
// chessboard scenario's 5x4 inner corners of 8 cm.
#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "frontend/camera_projection.h"
#include "frontend/rgb_tof_calibration.h"
#include "sensors/atomic_file.h"
#include "sensors/geometry.h"
#include "sensors/interrupt_cleanup.h"
#include "sensors/io/run_config_io.h"
#include "sensors/io/run_reader.h"
#include "sensors/sim/sim_truth.h"
#include "sensors/yaml_fields.h"

namespace {

using namespace tofslam;

struct Options {
  std::string run_dir;
  std::string out_path;
  std::string run_yaml_path;
  std::string board;  // "COLSxROWS"
  double square_m = 0.0;
  // Defaults: those of RgbTofCalibrationConfig.
  int upsample = frontend::RgbTofCalibrationConfig{}.amplitude_upsample;
  std::string tof_distortion =
      frontend::ToString(frontend::RgbTofCalibrationConfig{}.tof_distortion);
  std::string rgb_distortion =
      frontend::ToString(frontend::RgbTofCalibrationConfig{}.rgb_distortion);
  int min_views = frontend::RgbTofCalibrationConfig{}.min_views;
  double max_still_motion_px = frontend::RgbTofCalibrationConfig{}.max_still_motion_px;
  bool stereo_fix_intrinsics = false;
  bool fix_principal_point = false;
  bool select_models = true;
};

// Largest pixel displacement over a grid of the image between two camera models (distortion
// included): how wrong a pixel's ray is under `est` when `truth` is right.
double MaxPixelError(const CameraIntrinsics& truth, const CameraIntrinsics& est) {
  double m = 0.0;
  for (int gy = 0; gy <= 8; ++gy) {
    for (int gx = 0; gx <= 8; ++gx) {
      const Eigen::Vector2d px((truth.width_px - 1) * gx / 8.0, (truth.height_px - 1) * gy / 8.0);
      const Eigen::Vector2d ray = frontend::UndistortPixel(truth, px);
      m = std::max(m, (frontend::DistortNormalized(est, ray) - px).norm());
    }
  }
  return m;
}

void PrintIntrinsicsErrors(const char* name, const CameraIntrinsics& truth,
                           const CameraIntrinsics& est) {
  std::printf(
      "%s_fx_error_px %.4f\n%s_fy_error_px %.4f\n%s_cx_error_px %.4f\n%s_cy_error_px %.4f\n", name,
      est.fx_px - truth.fx_px, name, est.fy_px - truth.fy_px, name, est.cx_px - truth.cx_px, name,
      est.cy_px - truth.cy_px);
  std::printf("%s_max_pixel_error_px %.4f\n", name, MaxPixelError(truth, est));
}

// The calibration's settings from the options and, when the run has one, truth.yaml's board;
// an empty string, or what is wrong with the options.
std::string MakeConfig(const Options& o, const sim::SimTruth* truth,
                       frontend::RgbTofCalibrationConfig* cfg) {
  if (truth && truth->has_chessboard) {
    cfg->board.inner_cols = truth->chessboard_inner_cols;
    cfg->board.inner_rows = truth->chessboard_inner_rows;
    cfg->board.square_m = truth->chessboard_square_m;
  }
  if (!o.board.empty()) {
    int c = 0, r = 0;
    char x = 0, extra = 0;
    if (std::sscanf(o.board.c_str(), "%d%c%d%c", &c, &x, &r, &extra) != 3 ||
        (x != 'x' && x != 'X')) {
      return "--board: expected COLSxROWS (inner corners), got '" + o.board + "'";
    }
    cfg->board.inner_cols = c;
    cfg->board.inner_rows = r;
  }
  if (o.square_m > 0) cfg->board.square_m = o.square_m;
  cfg->amplitude_upsample = o.upsample;
  cfg->min_views = o.min_views;
  cfg->max_still_motion_px = o.max_still_motion_px;
  cfg->stereo_refine_intrinsics = !o.stereo_fix_intrinsics;
  cfg->fix_principal_point = o.fix_principal_point;
  cfg->select_models = o.select_models;
  if (!frontend::ParseDistortionModel(o.tof_distortion, &cfg->tof_distortion) ||
      !frontend::ParseDistortionModel(o.rgb_distortion, &cfg->rgb_distortion)) {
    return "distortion models: none, k1, k1k2, k1k2p1p2, full";
  }
  return cfg->Validate();
}

void PrintResult(const RunReader& run, const frontend::RgbTofCalibrationResult& r) {
  std::printf("tof_rms_px %.4f\nrgb_rms_px %.4f\nstereo_rms_px %.4f\n", r.tof_rms_px, r.rgb_rms_px,
              r.stereo_rms_px);
  std::printf("tof_model %s\nrgb_model %s\n", r.tof_model.c_str(), r.rgb_model.c_str());
  std::printf("change_from_nominal_deg %.4f\nchange_from_nominal_m %.5f\n",
              RotationAngle(run.config().T_cam_rgb.inverse() * r.T_cam_rgb) * 180.0 / M_PI,
              (run.config().T_cam_rgb.translation() - r.T_cam_rgb.translation()).norm());
}

// The `tof: intrinsics:`, `rgb: intrinsics:` and `T_cam_rgb:` blocks in run.yaml's keys.
std::string CalibrationYaml(const Options& o, const frontend::RgbTofCalibrationResult& r) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap;
  out << YAML::Key << "tof" << YAML::Value << YAML::BeginMap << YAML::Key << "intrinsics"
      << YAML::Value;
  EmitIntrinsics(out, r.tof);
  out << YAML::EndMap;
  out << YAML::Key << "rgb" << YAML::Value << YAML::BeginMap << YAML::Key << "intrinsics"
      << YAML::Value;
  EmitIntrinsics(out, r.rgb);
  out << YAML::EndMap;
  out << YAML::Key << "T_cam_rgb" << YAML::Value;
  EmitPose(out, r.T_cam_rgb);
  out << YAML::EndMap;
  char header[256];
  std::snprintf(
      header, sizeof(header),
      "# calibrate_rgb_tof: %d views; RMS reprojection tof %.3f px, rgb %.3f px, stereo %.3f px\n",
      r.views, r.tof_rms_px, r.rgb_rms_px, r.stereo_rms_px);
  return std::string(header) + "# run: " + o.run_dir + "\n" + out.c_str() + "\n";
}

// The YAML to --out (or stdout), and the calibrated run.yaml to --run-yaml; both atomic.
void WriteOutputs(const Options& o, const RunReader& run,
                  const frontend::RgbTofCalibrationResult& r) {
  const std::string text = CalibrationYaml(o, r);
  if (!o.out_path.empty()) {
    WriteFileAtomic(o.out_path, text);
  } else {
    std::printf("%s", text.c_str());
  }
  if (!o.run_yaml_path.empty()) {
    RunConfig updated = run.config();
    updated.tof.intrinsics = r.tof;
    updated.rgb.intrinsics = r.rgb;
    updated.T_cam_rgb = r.T_cam_rgb;
    SaveRunConfig(o.run_yaml_path, updated);
  }
}

// Against the simulator's truth (its run.yaml intrinsics are the true ones).
void PrintTruthErrors(const RunReader& run, const sim::SimTruth& truth,
                      const frontend::RgbTofCalibrationResult& r) {
  const Eigen::Isometry3d E = truth.T_cam_rgb.inverse() * r.T_cam_rgb;
  std::printf("rotation_error_deg %.4f\n", RotationAngle(E) * 180.0 / M_PI);
  std::printf("translation_error_m %.5f\n",
              (r.T_cam_rgb.translation() - truth.T_cam_rgb.translation()).norm());
  PrintIntrinsicsErrors("tof", run.config().tof.intrinsics, r.tof);
  PrintIntrinsicsErrors("rgb", run.config().rgb.intrinsics, r.rgb);
}

int Run(const Options& o) {
  const RunReader run = RunReader::Open(o.run_dir);
  const std::string truth_path = o.run_dir + "/truth.yaml";
  const bool has_truth = std::filesystem::exists(truth_path);
  sim::SimTruth truth;
  if (has_truth) truth = sim::LoadSimTruth(truth_path);
  frontend::RgbTofCalibrationConfig cfg;
  if (const std::string err = MakeConfig(o, has_truth ? &truth : nullptr, &cfg); !err.empty()) {
    std::fprintf(stderr, "calibrate_rgb_tof: %s\n", err.c_str());
    return 2;
  }
  std::fprintf(stderr,
               "calibrate_rgb_tof: board %dx%d inner corners, %.4f m squares; %zu colour images\n",
               cfg.board.inner_cols, cfg.board.inner_rows, cfg.board.square_m, run.rgb().size());
  const frontend::RgbTofCalibrationResult r = frontend::CalibrateRgbTof(run, cfg, [](double f) {
    std::fprintf(stderr, "\rcalibrate_rgb_tof: detecting %3.0f%%", 100.0 * f);
    if (f >= 1.0) std::fprintf(stderr, "\n");
  });
  std::printf("pairs %d\nrgb_detected %d\ntof_detected %d\nmoving_rejected %d\nviews %d\n", r.pairs,
              r.rgb_detected, r.tof_detected, r.moving_rejected, r.views);
  if (!r.ok) {
    std::fprintf(stderr, "calibrate_rgb_tof: %s\n", r.reason.c_str());
    return 1;
  }
  PrintResult(run, r);
  WriteOutputs(o, run, r);
  if (has_truth) PrintTruthErrors(run, truth, r);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  tofslam::InstallInterruptCleanup();  // no orphan temporary files on SIGINT / SIGTERM
  CLI::App app{
      "Colour-ToF registration (intrinsics of both cameras and T_cam_rgb) from a chessboard run"};
  Options o;
  app.add_option("RUN", o.run_dir, "run directory")->required();
  app.add_option("--out", o.out_path, "output YAML (default: stdout)");
  app.add_option("--run-yaml", o.run_yaml_path,
                 "also write a complete run.yaml with the new calibration");
  app.add_option("--board", o.board, "inner corners COLSxROWS (default: truth.yaml, else 5x4)");
  app.add_option("--square-m", o.square_m, "square edge, metres (default: truth.yaml, else 0.08)");
  app.add_option("--upsample", o.upsample, "amplitude upsampling before detection")
      ->capture_default_str();
  app.add_option("--tof-distortion", o.tof_distortion, "none|k1|k1k2|k1k2p1p2|full")
      ->capture_default_str();
  app.add_option("--rgb-distortion", o.rgb_distortion, "none|k1|k1k2|k1k2p1p2|full")
      ->capture_default_str();
  app.add_option("--min-views", o.min_views, "fewer still views with the board in both: error")
      ->capture_default_str();
  app.add_option("--max-still-motion-px", o.max_still_motion_px,
                 "colour corners moving more than this between images: board moving (< 0: off)")
      ->capture_default_str();
  app.add_flag("--stereo-fix-intrinsics", o.stereo_fix_intrinsics,
               "stereoCalibrate keeps the per-camera intrinsics (default: joint refinement)");
  app.add_flag(
      "!--no-model-selection", o.select_models,
      "fit exactly the given distortion models (default: the lowest-BIC model up to them)");
  app.add_flag("--fix-principal-point", o.fix_principal_point,
               "keep run.yaml's principal points (weak view sets)");
  CLI11_PARSE(app, argc, argv);
  try {
    return Run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "calibrate_rgb_tof: %s\n", e.what());
    return 2;
  }
}
