// trajectory_eval GT.tum EST.tum: ATE and RPE with the TUM RGB-D benchmark definitions
// (apps/eval/trajectory_metrics.h), printed as "key value" lines; --steps adds each step's error
// split into bias and noise (apps/eval/step_errors.h); --plot writes the top-down and
// error-over-time pictures.
#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "apps/eval/step_errors.h"
#include "apps/eval/trajectory_metrics.h"
#include "apps/eval/trajectory_plots.h"
#include "sensors/interrupt_cleanup.h"

namespace {

struct Options {
  std::string gt_path, est_path, plot_path;
  tofslam::eval::TrajectoryErrorOptions eval;
  bool steps = false;
  tofslam::eval::StepErrorOptions step_options;
};

int Run(const Options& o) {
  std::string invalid = o.eval.Validate();
  if (invalid.empty() && o.steps) invalid = o.step_options.Validate();
  if (!invalid.empty()) {
    std::cerr << "trajectory_eval: " << invalid << "\n";
    return 2;
  }
  // TUM's reader semantics (the real TUM ground truth repeats stamps): sorted, last line wins.
  size_t gt_dup = 0, est_dup = 0;
  const auto gt = tofslam::eval::ReadTumFileForEvaluation(o.gt_path, &gt_dup);
  const auto est = tofslam::eval::ReadTumFileForEvaluation(o.est_path, &est_dup);
  if (gt_dup + est_dup > 0) {
    std::cerr << "trajectory_eval: repeated stamps (later line kept): " << gt_dup << " in "
              << o.gt_path << ", " << est_dup << " in " << o.est_path << "\n";
  }
  const tofslam::eval::TrajectoryErrors errors = tofslam::eval::EvaluateTrajectory(gt, est, o.eval);
  if (errors.pairs == 0) {
    std::cerr << "trajectory_eval: " << o.est_path << " (" << est.size() << " poses) against "
              << o.gt_path << " (" << gt.size() << " poses, --max-dt " << o.eval.max_dt_s
              << " s): " << errors.failure << "\n";
    return 1;
  }
  std::cout << errors.Summary();
  if (o.steps) {
    tofslam::eval::StepErrorOptions so = o.step_options;
    so.max_dt_s = o.eval.max_dt_s;
    const tofslam::eval::StepErrors steps = tofslam::eval::EvaluateSteps(gt, est, so);
    if (steps.steps == 0) {
      std::cerr << "trajectory_eval: --steps: " << steps.failure << "\n";
      return 1;
    }
    std::cout << steps.Summary();
  }
  if (!o.plot_path.empty()) {
    const std::string label = std::filesystem::path(o.est_path).stem().string();
    tofslam::plot::TrajectoryPlotsPng(o.plot_path, errors, label);
    std::cerr << "wrote " << o.plot_path << " and " << tofslam::plot::ErrorPlotPath(o.plot_path)
              << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  tofslam::InstallInterruptCleanup();  // no orphan temporary files on SIGINT / SIGTERM
  CLI::App app{"Absolute and relative trajectory error (TUM RGB-D benchmark definitions)"};
  Options o;
  app.add_option("GT", o.gt_path, "ground-truth trajectory (TUM: stamp tx ty tz qx qy qz qw)")
      ->required();
  app.add_option("EST", o.est_path, "estimated trajectory (TUM format)")->required();
  app.add_option("--max-dt", o.eval.max_dt_s, "association: max |t_gt - t_est| in seconds")
      ->capture_default_str();
  app.add_flag("--sim3", o.eval.sim3, "align with a scale too (Sim(3) Umeyama)");
  app.add_option("--delta", o.eval.rpe_delta_s, "RPE time offset in seconds")
      ->capture_default_str();
  app.add_option("--delta-m", o.eval.rpe_delta_m, "RPE-per-metre segment length in metres")
      ->capture_default_str();
  app.add_flag("--steps", o.steps,
               "also each step's error between consecutive poses: along-track, lateral and "
               "heading bias and spread");
  app.add_option("--steps-max-turn-deg", o.step_options.max_turn_deg,
                 "--steps: only steps whose true rotation is at most this (1: the straights)")
      ->capture_default_str();
  app.add_option("--plot", o.plot_path, "write OUT.png (top-down) and OUT_error.png");
  CLI11_PARSE(app, argc, argv);
  try {
    return Run(o);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
}
