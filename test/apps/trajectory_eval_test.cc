// trajectory_eval as a program: the "key value" lines, --plot files, and file:line errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "apps/eval/trajectory_metrics.h"
#include "sensors/io/tum_io.h"
#include "test/temp_dir.h"

namespace tofslam {
namespace {

namespace fs = std::filesystem;

struct Output {
  int status = -1;
  std::string out;  // stdout and stderr
};

Output RunEval(const std::string& args) {
  const std::string bin = std::string(TOFSLAM_BIN_DIR) + "/trajectory_eval";
  Output o;
  FILE* p = ::popen((bin + " " + args + " 2>&1").c_str(), "r");
  if (!p) return o;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) o.out.append(buf.data(), n);
  o.status = ::pclose(p);
  return o;
}

std::map<std::string, std::string> Values(const std::string& text) {
  std::map<std::string, std::string> v;
  std::istringstream in(text);
  std::string key, value;
  while (in >> key && std::getline(in >> std::ws, value)) v[key] = value;
  return v;
}

class TrajectoryEvalApp : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(std::string(TOFSLAM_BIN_DIR) + "/trajectory_eval")) {
      GTEST_SKIP() << "trajectory_eval is not built in " << TOFSLAM_BIN_DIR;
    }
    // One folder per test process: ctest runs the tests of this fixture in parallel.
    dir_ = testing::MakeTempDir("trajectory-eval");
    std::vector<StampedPose> gt, est;
    for (int k = 0; k < 400; ++k) {
      StampedPose p;
      p.stamp = 100.0 + 0.05 * k;
      p.pose.translation() = Eigen::Vector3d(0.02 * k, std::sin(0.03 * k), 0.1);
      gt.push_back(p);
      p.stamp += 0.003;
      p.pose.translation().x() *= 1.01;  // 1 % scale drift along x
      est.push_back(p);
    }
    WriteTumFile(dir_ + "/gt.tum", gt);
    WriteTumFile(dir_ + "/est.tum", est);
    expected_ = eval::EvaluateTrajectory(gt, est, {});
  }
  std::string dir_;
  eval::TrajectoryErrors expected_;
};

TEST_F(TrajectoryEvalApp, PrintsTheMetricsAndWritesPlots) {
  const Output o = RunEval(dir_ + "/gt.tum " + dir_ + "/est.tum --plot " + dir_ + "/p.png");
  ASSERT_EQ(o.status, 0) << o.out;
  const auto v = Values(o.out);
  EXPECT_EQ(v.at("pairs"), std::to_string(expected_.pairs));
  EXPECT_NEAR(std::stod(v.at("ate_rmse_m")), expected_.ate_rmse_m, 1e-8);
  EXPECT_NEAR(std::stod(v.at("rpe_trans_m_per_m")), expected_.rpe_trans_m_per_m, 1e-8);
  for (const char* key : {"ate_mean_m", "ate_median_m", "ate_max_m", "rpe_trans_rmse_m",
                          "rpe_rot_rmse_deg", "rpe_rot_deg_per_m"}) {
    EXPECT_TRUE(v.count(key)) << key;
  }
  EXPECT_TRUE(fs::exists(dir_ + "/p.png"));
  EXPECT_TRUE(fs::exists(dir_ + "/p_error.png"));
}

TEST_F(TrajectoryEvalApp, StepsPrintTheAlongTrackBias) {
  // The estimate's x is 1 % long: the steps' along-track bias is +1 % of their x component.
  Output o = RunEval(dir_ + "/gt.tum " + dir_ + "/est.tum --steps");
  ASSERT_EQ(o.status, 0) << o.out;
  const auto v = Values(o.out);
  EXPECT_EQ(v.at("steps"), "399");
  EXPECT_GT(std::stod(v.at("step_along_bias_m")), 0.0);
  for (const char* key : {"step_length_mean_m", "step_along_bias_fraction", "step_heading_bias_deg",
                          "step_heading_std_deg", "step_heading_lag1_autocorrelation"}) {
    EXPECT_TRUE(v.count(key)) << key;
  }
  o = RunEval(dir_ + "/gt.tum " + dir_ + "/est.tum --steps --steps-max-turn-deg 200");
  EXPECT_NE(o.status, 0);
  EXPECT_NE(o.out.find("max_turn_deg must be in [0, 180]"), std::string::npos) << o.out;
}

TEST_F(TrajectoryEvalApp, BadFilesGiveFileLineErrors) {
  {
    std::ofstream bad(dir_ + "/bad.tum");
    bad << "# header\n1.0 0 0 0 0 0 0 1\n2.0 0 0 zero 0 0 0 1\n";
  }
  Output o = RunEval(dir_ + "/gt.tum " + dir_ + "/bad.tum");
  EXPECT_NE(o.status, 0);
  EXPECT_NE(o.out.find(dir_ + "/bad.tum:3: "), std::string::npos) << o.out;
  o = RunEval(dir_ + "/missing.tum " + dir_ + "/est.tum");
  EXPECT_NE(o.status, 0);
  EXPECT_NE(o.out.find("missing.tum"), std::string::npos) << o.out;
  // No overlap in time: the metrics are nan and the exit status says so.
  {
    std::ofstream late(dir_ + "/late.tum");
    for (int k = 0; k < 10; ++k) late << 5000.0 + k << " 0 0 0 0 0 0 1\n";
  }
  o = RunEval(dir_ + "/gt.tum " + dir_ + "/late.tum");
  EXPECT_NE(o.status, 0);
  // No metrics table full of nan (issue 18 item 13): the reason instead.
  EXPECT_EQ(o.out.find("ate_rmse_m nan"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("only 0 estimated poses have a ground-truth stamp"), std::string::npos)
      << o.out;
  EXPECT_NE(RunEval(dir_ + "/gt.tum " + dir_ + "/est.tum --max-dt -1").status, 0);
}

}  // namespace
}  // namespace tofslam
