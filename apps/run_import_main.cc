// run_import --format 7scenes SRC DST: converts other layouts into a tofslam run directory.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "sensors/import_7scenes.h"

int main(int argc, char** argv) {
  CLI::App app{"Convert a dataset into a tofslam run directory"};
  std::string format = "7scenes", src, dst;
  double rate_hz = 30.0;
  app.add_option("--format", format, "source layout")->check(CLI::IsMember({"7scenes"}));
  bool default_intrinsics = false;
  app.add_option("--rate", rate_hz, "frame rate for stamps (Hz)")->check(CLI::PositiveNumber);
  app.add_flag("--default-intrinsics", default_intrinsics,
               "without camera-intrinsics.txt, use 7-Scenes' nominal 585 px calibration");
  app.add_option("SRC", src, "source folder")->required();
  app.add_option("DST", dst, "run directory to write")->required();
  CLI11_PARSE(app, argc, argv);
  try {
    tofslam::Import7ScenesOptions options;
    options.rate_hz = rate_hz;
    options.default_intrinsics = default_intrinsics;
    options.progress = [](size_t done, size_t total) {
      if (done % 50 == 0 || done == total) {
        std::fprintf(stderr, "\rrun_import: %zu/%zu frames", done, total);
        if (done == total) std::fprintf(stderr, "\n");
      }
    };
    const size_t n = tofslam::Import7Scenes(src, dst, options);
    std::cout << "imported " << n << " frames into " << dst << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
}
