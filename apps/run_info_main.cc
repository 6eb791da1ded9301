// run_info RUN: like `rosbag info` for a run directory.
#include <CLI/CLI.hpp>
#include <iostream>

#include "apps/eval/run_summary.h"
#include "sensors/input_error.h"
#include "sensors/interrupt_cleanup.h"
#include "sensors/io/run_reader.h"

int main(int argc, char** argv) {
  tofslam::InstallInterruptCleanup();  // no orphan temporary files on SIGINT / SIGTERM
  CLI::App app{"Summarize a tofslam run directory (streams, rates, gaps, calibration)"};
  std::string run_dir;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  app.add_option("RUN", run_dir, "run directory (or TUM RGB-D sequence folder)")->required();
  app.add_option("--fx", fx, "intrinsics for folders without run.yaml (px)");
  app.add_option("--fy", fy, "");
  app.add_option("--cx", cx, "");
  app.add_option("--cy", cy, "");
  CLI11_PARSE(app, argc, argv);
  try {
    tofslam::RunOpenOptions options;
    if (fx > 0) {
      tofslam::CameraIntrinsics k = tofslam::CameraIntrinsics::KinectDefault();
      k.fx_px = fx;
      k.fy_px = fy > 0 ? fy : fx;
      if (cx > 0) k.cx_px = cx;
      if (cy > 0) k.cy_px = cy;
      options.intrinsics = k;
    }
    const tofslam::RunReader run = tofslam::RunReader::Open(run_dir, options);
    std::cout << tofslam::FormatRunSummary(run, tofslam::SummarizeRun(run));
    return 0;
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
}
