// slam_benchmark end to end: a suite with a run directory and an MR.CLAM folder, every cell run as
// its own process (posix_spawn), the MR.CLAM figures read from mrclam_benchmark's report.json.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "test/sensors/test_run_fixture.h"

namespace tofslam {
namespace {

namespace fs = std::filesystem;
using testing::ReadAll;
using testing::WriteAll;

const std::string kBin = TOFSLAM_BIN_DIR;

// A robot driving a 20 s straight line at 0.2 m/s past two landmarks, in MR.CLAM's files.
std::string WriteTinyMrclam(const std::string& dir) {
  fs::create_directories(dir);
  WriteAll(dir + "/Barcodes.dat", "6 63\n7 25\n");
  WriteAll(dir + "/Landmark_Groundtruth.dat", "6 2.0 1.0 0 0\n7 3.0 -1.0 0 0\n");
  std::ostringstream odo, gt, meas;
  char line[128];
  for (int k = 0; k <= 200; ++k) {
    const double t = 100.0 + 0.1 * k, x = 0.02 * k;
    std::snprintf(line, sizeof(line), "%.3f 0.2 0.0\n", t);
    odo << line;
    std::snprintf(line, sizeof(line), "%.3f %.4f 0 0\n", t, x);
    gt << line;
    if (k % 5 == 0) {
      for (const auto& [barcode, lx, ly] : {std::tuple{63, 2.0, 1.0}, std::tuple{25, 3.0, -1.0}}) {
        std::snprintf(line, sizeof(line), "%.3f %d %.4f %.4f\n", t + 0.01, barcode,
                      std::hypot(lx - x, ly), std::atan2(ly, lx - x));
        meas << line;
      }
    }
  }
  WriteAll(dir + "/Robot1_Odometry.dat", odo.str());
  WriteAll(dir + "/Robot1_Groundtruth.dat", gt.str());
  WriteAll(dir + "/Robot1_Measurement.dat", meas.str());
  return dir;
}

TEST(SlamBenchmark, MrclamBenchmarkWritesAReport) {
  if (!fs::exists(kBin + "/mrclam_benchmark")) GTEST_SKIP() << "tools not built in " << kBin;
  const std::string dir = testing::MakeTempDir("mrclam");
  const std::string data = WriteTinyMrclam(dir + "/data");
  const std::string cmd = kBin + "/mrclam_benchmark " + data + " --robot 1 --out " + dir +
                          "/out > " + dir + "/log.txt 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << ReadAll(dir + "/log.txt");
  const nlohmann::json r = nlohmann::json::parse(ReadAll(dir + "/out/report.json"));
  for (const char* mode : {"odometry", "kf", "window"}) {
    ASSERT_TRUE(r["modes"].contains(mode)) << r.dump(2);
    // Noise-free odometry along a straight line: every mode stays within centimetres.
    EXPECT_LT(r["modes"][mode]["ate_rmse_m"].get<double>(), 0.05) << mode;
    EXPECT_TRUE(fs::exists(dir + "/out/" + mode + ".tum")) << mode;
  }
  EXPECT_GT(r["modes"]["window"]["factors"].size(), 0u) << r.dump(2);
}

TEST(SlamBenchmark, SuiteOfARunAndAnMrclamFolder) {
  if (!fs::exists(kBin + "/slam_benchmark")) GTEST_SKIP() << "tools not built in " << kBin;
  const std::string dir = testing::MakeTempDir("bench");
  const std::string run = testing::WriteTinyRun("bench-run");
  WriteTinyMrclam(dir + "/mrclam");
  fs::create_directories(dir + "/datasets");
  WriteAll(dir + "/datasets/suite.yaml", "runs:\n  - {name: tiny, run: " + run +
                                             ", modes: [odometry, kf]}\n"
                                             "  - {name: mr, mrclam: mrclam, robot: 1}\n");
  const std::string cmd = kBin + "/slam_benchmark --suite " + dir + "/datasets/suite.yaml --out " +
                          dir + "/out > " + dir + "/log.txt 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << ReadAll(dir + "/log.txt");
  const std::string csv = ReadAll(dir + "/out/results.csv");
  for (const char* row : {"tiny,odometry,", "tiny,kf,", "mr,odometry,", "mr,kf,", "mr,window,"}) {
    EXPECT_NE(csv.find(row), std::string::npos) << row << " in\n" << csv;
  }
  EXPECT_EQ(csv.find(",,,,,,,,,,,,,,"), std::string::npos) << "a failed cell:\n" << csv;
  EXPECT_TRUE(fs::exists(dir + "/out/ate_per_mode.png"));
  EXPECT_TRUE(fs::exists(dir + "/out/tiny/trajectories.png"));
}

}  // namespace
}  // namespace tofslam
