// Loop closures in the backend: the switchable loop factor (zero at the truth, Jacobians equal to
// numeric differentiation, switched off at s = 0), the global keyframe graph (a correct closure
// lowers the ATE of a drifting circle; a false one is neutralised by its switch) and the window's
// rigid correction (the window continues from the moved poses as if it had started there).
#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "backend/global_keyframe_graph.h"
#include "backend/loop_closure_factors.h"
#include "backend/sliding_window_smoother.h"
#include "synthetic_run.h"

namespace tofslam::backend {
namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

std::vector<double> TBlock(const Eigen::Isometry3d& X) {
  return {X.translation().x(), X.translation().y(), X.translation().z()};
}
std::vector<double> QBlock(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  return {q.x(), q.y(), q.z(), q.w()};
}

Eigen::VectorXd Eval(const ceres::CostFunction& f, std::vector<std::vector<double>>& blocks) {
  std::vector<double*> p;
  for (auto& b : blocks) p.push_back(b.data());
  Eigen::VectorXd r(f.num_residuals());
  EXPECT_TRUE(f.Evaluate(p.data(), r.data(), nullptr));
  return r;
}

void ExpectNumericJacobians(const ceres::CostFunction& f, std::vector<std::vector<double>> blocks) {
  std::vector<double*> p;
  std::vector<RowMajor> J(blocks.size());
  std::vector<double*> jp;
  for (size_t i = 0; i < blocks.size(); ++i) {
    p.push_back(blocks[i].data());
    J[i].resize(f.num_residuals(), blocks[i].size());
    jp.push_back(J[i].data());
  }
  Eigen::VectorXd r(f.num_residuals());
  ASSERT_TRUE(f.Evaluate(p.data(), r.data(), jp.data()));
  const double h = 1e-6;
  for (size_t i = 0; i < blocks.size(); ++i) {
    for (size_t k = 0; k < blocks[i].size(); ++k) {
      const double x = blocks[i][k];
      blocks[i][k] = x + h;
      const Eigen::VectorXd rp = Eval(f, blocks);
      blocks[i][k] = x - h;
      const Eigen::VectorXd rm = Eval(f, blocks);
      blocks[i][k] = x;
      const Eigen::VectorXd numeric = (rp - rm) / (2 * h);
      EXPECT_LT((numeric - J[i].col(k)).norm(), 1e-6 * std::max(1.0, numeric.norm()))
          << i << " " << k;
    }
  }
}

TEST(LoopClosureFactors, ZeroAtTruthNumericJacobiansAndSwitchOff) {
  std::mt19937 rng(5);
  const Eigen::Isometry3d Ta = ExpSE3(testing::SampleTangent(rng, Vector6d::Constant(1.0)));
  const Eigen::Isometry3d Tb = ExpSE3(testing::SampleTangent(rng, Vector6d::Constant(1.0)));
  Matrix6d info = Matrix6d::Identity() * 100.0;
  info(0, 4) = info(4, 0) = 3.0;
  std::unique_ptr<ceres::CostFunction> f(SwitchableLoopFactor::Create(Ta.inverse() * Tb, info));
  std::vector<std::vector<double>> at_truth = {
      TBlock(Ta), QBlock(Ta), TBlock(Tb), QBlock(Tb), {1.0}};
  EXPECT_LT(Eval(*f, at_truth).norm(), 1e-12);
  // Off the truth: the residual is s times RelativePoseFactor's.
  const Eigen::Isometry3d Tb_off =
      Tb * ExpSE3((Vector6d() << 0.1, -0.05, 0.02, 0.01, 0.03, -0.02).finished());
  std::unique_ptr<ceres::CostFunction> rel(RelativePoseFactor::Create(Ta.inverse() * Tb, info));
  std::vector<std::vector<double>> rel_blocks = {TBlock(Ta), QBlock(Ta), TBlock(Tb_off),
                                                 QBlock(Tb_off)};
  const Eigen::VectorXd r_rel = Eval(*rel, rel_blocks);
  std::vector<std::vector<double>> off = {
      TBlock(Ta), QBlock(Ta), TBlock(Tb_off), QBlock(Tb_off), {0.3}};
  EXPECT_LT((Eval(*f, off) - 0.3 * r_rel).norm(), 1e-12);
  off.back() = {0.0};
  EXPECT_LT(Eval(*f, off).norm(), 1e-15);
  off.back() = {0.7};
  ExpectNumericJacobians(*f, off);
  std::unique_ptr<ceres::CostFunction> prior(SwitchPriorFactor::Create(0.5));
  std::vector<std::vector<double>> s = {{1.0}};
  EXPECT_NEAR(Eval(*prior, s)(0), 0.0, 1e-15);
  s = {{0.25}};
  EXPECT_NEAR(Eval(*prior, s)(0), 1.5, 1e-12);
  ExpectNumericJacobians(*prior, s);
}

double Ate(const std::map<int64_t, Eigen::Isometry3d>& est,
           const std::map<int64_t, Eigen::Isometry3d>& truth) {
  double sum = 0.0;
  for (const auto& [id, T] : truth)
    sum += (est.at(id).translation() - T.translation()).squaredNorm();
  return std::sqrt(sum / truth.size());
}

// A circle whose odometry has a heading bias: it ends far from where it started.
testing::SyntheticRun DriftingCircle() {
  testing::SyntheticConfig c;
  c.num_keyframes = 60;
  c.seed = 11;
  testing::SyntheticRun run = testing::MakeCircleRun(c);
  const Eigen::Isometry3d bias = Se2ToSe3(0.0, 0.0, 0.01);  // 0.6 deg per keyframe
  for (KeyframeMeasurements& m : run.keyframes)
    if (m.odometry.has_value()) m.odometry->T_a_b = m.odometry->T_a_b * bias;
  return run;
}

std::unique_ptr<GlobalKeyframeGraph> GraphOf(const testing::SyntheticRun& run) {
  auto g = std::make_unique<GlobalKeyframeGraph>(run.options, GlobalGraphConfig{});
  Eigen::Isometry3d T = run.options.T_world_base_initial;
  for (const KeyframeMeasurements& m : run.keyframes) {
    if (m.odometry.has_value()) T = T * m.odometry->T_a_b;
    g->AddKeyframe(m, T);
  }
  return g;
}

LoopConstraint TrueLoop(const testing::SyntheticRun& run, int64_t a, int64_t b) {
  LoopConstraint l;
  l.keyframe_a = a;
  l.keyframe_b = b;
  l.T_a_b = run.truth.at(a).inverse() * run.truth.at(b);
  l.information =
      testing::InformationOf((Vector6d() << 0.01, 0.01, 0.01, 0.005, 0.005, 0.005).finished());
  return l;
}

TEST(GlobalKeyframeGraph, CorrectClosureLowersTheAte) {
  const testing::SyntheticRun run = DriftingCircle();
  auto graph = GraphOf(run);
  graph->Optimize();
  const double ate_open = Ate(graph->Poses(), run.truth);
  const int64_t first = run.keyframes.front().keyframe_id, last = run.keyframes.back().keyframe_id;
  graph->AddLoop(TrueLoop(run, first + 2, last));
  graph->AddLoop(TrueLoop(run, first + 5, last - 3));
  const GlobalSolveSummary s = graph->Optimize();
  ASSERT_TRUE(s.solved);
  const double ate_closed = Ate(graph->Poses(), run.truth);
  EXPECT_GT(ate_open, 0.5);
  EXPECT_LT(ate_closed, 0.25 * ate_open);
  for (double sw : s.switches) EXPECT_GT(sw, 0.8);
}

TEST(GlobalKeyframeGraph, FalseClosureIsSwitchedOff) {
  const testing::SyntheticRun run = DriftingCircle();
  const int64_t first = run.keyframes.front().keyframe_id, last = run.keyframes.back().keyframe_id;
  auto good = GraphOf(run);
  good->AddLoop(TrueLoop(run, first + 2, last));
  good->Optimize();
  const double ate_good = Ate(good->Poses(), run.truth);
  auto bad = GraphOf(run);
  bad->AddLoop(TrueLoop(run, first + 2, last));
  LoopConstraint wrong = TrueLoop(run, first + 15, first + 45);  // opposite sides of the circle ...
  wrong.T_a_b = Eigen::Isometry3d::Identity();                   // ... claimed to be one place
  bad->AddLoop(wrong);
  const GlobalSolveSummary s = bad->Optimize();
  ASSERT_EQ(s.switches.size(), 2u);
  EXPECT_GT(s.switches[0], 0.8);
  EXPECT_LT(s.switches[1], 0.1);
  EXPECT_LT(std::abs(Ate(bad->Poses(), run.truth) - ate_good), 0.01);
}

TEST(SlidingWindowSmoother, RigidCorrectionMovesTheWindowAndItsPrior) {
  testing::SyntheticConfig c;
  c.num_keyframes = 40;
  c.with_icp = true;
  const testing::SyntheticRun run = testing::MakeCircleRun(c);
  EstimatorOptions o = run.options;
  o.window.window_size = 6;
  SlidingWindowSmoother plain(o), moved(o);
  const Eigen::Isometry3d C = Se2ToSe3(0.7, -0.4, 0.3);  // planar: the planar prior stays satisfied
  for (size_t i = 0; i < run.keyframes.size(); ++i) {
    plain.AddKeyframe(run.keyframes[i]);
    moved.AddKeyframe(run.keyframes[i]);
    if (i == 20) {
      ASSERT_TRUE(moved.ApplyCorrection(C));
      EXPECT_LT(TranslationNorm((C * plain.LatestPose()).inverse() * moved.LatestPose()), 1e-9);
    }
  }
  // After 19 more keyframes (the marginalization prior carried the correction), the moved window
  // is the plain one moved by C.
  const Eigen::Isometry3d d = (C * plain.LatestPose()).inverse() * moved.LatestPose();
  EXPECT_LT(TranslationNorm(d), 1e-4);
  EXPECT_LT(RotationAngle(d), 1e-5);
}

TEST(GlobalGraphConfig, ValidateNamesTheField) {
  GlobalGraphConfig c;
  EXPECT_EQ(c.Validate(), "");
  c.switch_prior_sigma = 0.0;
  EXPECT_NE(c.Validate().find("switch_prior_sigma"), std::string::npos);
  c = GlobalGraphConfig{};
  c.switch_off_below = 2.0;
  EXPECT_NE(c.Validate().find("switch_off_below"), std::string::npos);
}

}  // namespace
}  // namespace tofslam::backend
