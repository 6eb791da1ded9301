// Behaviour of the estimators on seeded synthetic runs: the window beats dead reckoning, matches a
// full batch solve on the newest poses (marginalization keeps the information it drops), rejects
// an outlier tag without moving, is pulled back by an unknown tag seen again after a loop, and no
// gate locks an estimator out.
#include <gtest/gtest.h>

#include <stdexcept>

#include "backend/kalman_filter.h"
#include "backend/keyframe_graph_batch.h"
#include "backend/sliding_window_smoother.h"
#include "synthetic_run.h"

namespace tofslam::backend {
namespace {

using testing::MakeCircleRun;
using testing::PositionRmse;
using testing::RunEstimator;
using testing::SyntheticConfig;

TEST(Estimators, FactoryModesAndUnknownMode) {
  EstimatorOptions o;
  for (const std::string& mode : EstimatorModes())
    EXPECT_EQ(CreateEstimator(mode, o)->Name(), mode);
  EXPECT_THROW(CreateEstimator("ukf", o), std::invalid_argument);
  o.window.window_size = 1;
  EXPECT_THROW(CreateEstimator("window", o), std::invalid_argument);
}

TEST(Estimators, DeadReckoningChainsAndFallsBack) {
  SyntheticConfig c;
  c.num_keyframes = 10;
  c.with_icp = true;
  auto run = MakeCircleRun(c);
  run.keyframes[4].odometry.reset();  // odometry mode falls back to ICP here
  auto est = CreateEstimator("odometry", run.options);
  Eigen::Isometry3d T = run.options.T_world_base_initial;
  for (size_t i = 0; i < run.keyframes.size(); ++i) {
    const auto& m = run.keyframes[i];
    est->AddKeyframe(m);
    if (i > 0) T = T * (m.odometry.has_value() ? m.odometry->T_a_b : m.icp->T_a_b);
    EXPECT_LT((est->LatestPose().matrix() - T.matrix()).norm(), 1e-9);
  }
  EXPECT_EQ(est->TakeFinalized().size(), run.keyframes.size());
  EXPECT_EQ(est->Stats().factors.at("icp"), 1);
}

TEST(Estimators, WindowAndKalmanBeatOdometryWithTags) {
  SyntheticConfig c;
  c.num_keyframes = 60;
  c.with_icp = true;
  c.tag_keyframes = {5, 20, 35, 50};
  const auto run = MakeCircleRun(c);
  const double odo = PositionRmse(RunEstimator("odometry", run), run.truth);
  const double kf = PositionRmse(RunEstimator("kf", run), run.truth);
  const double win = PositionRmse(RunEstimator("window", run), run.truth);
  EXPECT_LT(win, 0.5 * odo) << "odometry " << odo;
  EXPECT_LT(kf, odo);
  EXPECT_LT(win, kf);
}

// Window of 5 vs a batch solve of the same 30 keyframes (no robust losses, converged): the
// newest pose agrees, so the marginalization prior kept what the dropped keyframes knew.
TEST(Estimators, WindowNewestPoseMatchesFullBatch) {
  SyntheticConfig c;
  c.num_keyframes = 30;
  c.tag_keyframes = {3, 12};
  c.odometry_sigma << 0.02, 0.02, 0.002, 0.002, 0.002, 0.02;
  auto run = MakeCircleRun(c);
  run.options.window.window_size = 5;
  run.options.window.max_iterations = 50;
  run.options.window.max_solve_time_s = 10.0;
  run.options.window.icp_loss.type = RobustLoss::kNone;
  run.options.window.landmark_loss.type = RobustLoss::kNone;
  SlidingWindowSmoother window(run.options);
  for (const auto& m : run.keyframes) window.AddKeyframe(m);
  const BatchResult batch = OptimizeKeyframeGraph(run.keyframes, {}, run.options);
  const Eigen::Isometry3d Tw = window.LatestPose();
  const Eigen::Isometry3d Tb = batch.T_world_base.at(run.keyframes.back().keyframe_id);
  EXPECT_LT((Tw.translation() - Tb.translation()).norm(), 5e-3);
  EXPECT_LT(RotationAngle(Tw.inverse() * Tb), 2e-3);
  // And marginalization did happen: keyframes were finalized on the way.
  EXPECT_EQ(window.TakeFinalized().size(), run.keyframes.size() - 5);
  // Dropping the prior's information instead (window = only the last 5 keyframes' factors) gives
  // a visibly different answer, so the comparison above is not trivially satisfied.
  const std::vector<KeyframeMeasurements> tail(run.keyframes.end() - 5, run.keyframes.end());
  const BatchResult short_batch = OptimizeKeyframeGraph(
      tail,
      {{tail.front().keyframe_id,
        window.Poses().at(tail.front().keyframe_id) * ExpSE3(Vector6d::Constant(0.05))}},
      run.options);
  EXPECT_GT((short_batch.T_world_base.at(tail.back().keyframe_id).translation() - Tb.translation())
                .norm(),
            0.02);
}

// A tag observation labelled with the wrong id (1 m off the prediction) is rejected by the gates
// of both filters and does not move the estimate.
TEST(Estimators, OutlierTagIsRejectedAndDoesNotMove) {
  SyntheticConfig c;
  c.num_keyframes = 30;
  c.tag_keyframes = {4, 14, 24};
  const auto clean = MakeCircleRun(c);
  auto dirty = clean;
  LandmarkObservation bad = dirty.keyframes[17].landmarks.empty()
                                ? LandmarkObservation{}
                                : dirty.keyframes[17].landmarks[0];
  const Eigen::Isometry3d T_wb = clean.truth.at(dirty.keyframes[17].keyframe_id);
  bad.tag_id = 1;  // wrong id: the view of tag 1 as it would be from 1 m to the side
  bad.T_cam_tag =
      (T_wb * Se2ToSe3(0.0, 1.0, 0.0) * clean.options.T_base_cam).inverse() * clean.tags.at(1);
  bad.information = testing::InformationOf(c.tag_sigma);
  dirty.keyframes[17].landmarks.push_back(bad);
  for (const std::string mode : {"window", "kf"}) {
    auto a = CreateEstimator(mode, clean.options), b = CreateEstimator(mode, dirty.options);
    for (size_t i = 0; i < clean.keyframes.size(); ++i) {
      a->AddKeyframe(clean.keyframes[i]);
      b->AddKeyframe(dirty.keyframes[i]);
    }
    a->Finish();
    b->Finish();
    const auto stats = b->Stats();
    ASSERT_TRUE(stats.rejections.count("landmark_chi2")) << mode;
    EXPECT_GE(stats.rejections.at("landmark_chi2"), 1) << mode;
    const auto pa = a->Poses(), pb = b->Poses();
    double max_diff = 0.0;
    for (const auto& [id, T] : pa)
      max_diff = std::max(max_diff, (T.translation() - pb.at(id).translation()).norm());
    EXPECT_LT(max_diff, 1e-3) << mode;
  }
}

// An unknown tag seen at the start and again after a full loop: the window keeps it as a landmark
// variable (through the marginalization prior) and the re-observation pulls the end back.
TEST(Estimators, UnknownTagSeenAfterLoopPullsEndBack) {
  SyntheticConfig c;
  c.num_keyframes = 48;
  c.loops = 1.0;
  c.tag_keyframes = {0};
  c.tags_known = false;
  c.odometry_sigma << 0.02, 0.02, 0.002, 0.002, 0.002, 0.02;
  c.seed = 11;
  auto run = MakeCircleRun(c);
  // The end of the loop comes back to the start, so the tag is visible again in the last keyframes.
  auto last_sightings = 0;
  for (int i = 40; i < 48; ++i) last_sightings += !run.keyframes[i].landmarks.empty();
  ASSERT_GE(last_sightings, 1);
  auto without = run;
  for (int i = 40; i < 48; ++i) without.keyframes[i].landmarks.clear();
  without.options.window.window_size = run.options.window.window_size = 6;
  const int64_t end_id = run.keyframes.back().keyframe_id;
  auto w = CreateEstimator("window", run.options), wo = CreateEstimator("window", without.options);
  for (size_t i = 0; i < run.keyframes.size(); ++i) {
    w->AddKeyframe(run.keyframes[i]);
    wo->AddKeyframe(without.keyframes[i]);
  }
  const double err_with =
      (w->LatestPose().translation() - run.truth.at(end_id).translation()).norm();
  const double err_without =
      (wo->LatestPose().translation() - run.truth.at(end_id).translation()).norm();
  EXPECT_GT(err_without, 0.1);
  EXPECT_LT(err_with, 0.5 * err_without) << "with " << err_with << " without " << err_without;
  EXPECT_GE(w->Stats().factors.at("landmark_new"), 1);
}

// A start pose 0.6 m off with a tight prior: every tag fix disagrees at first. The gates must not
// lock the estimators out: they re-accept and converge to the tags.
TEST(Estimators, GatesDoNotLockOut) {
  SyntheticConfig c;
  c.num_keyframes = 40;
  c.tag_keyframes = {2, 8, 14, 20, 26, 32};
  auto run = MakeCircleRun(c);
  run.options.T_world_base_initial = run.options.T_world_base_initial * Se2ToSe3(0.6, -0.4, 0.1);
  // The reopening on its own (relocalization_test.cc covers re-anchoring on a rejection streak).
  run.options.window.relocalization.enabled = false;
  run.options.kf.relocalization.enabled = false;
  for (const std::string mode : {"window", "kf"}) {
    auto est = CreateEstimator(mode, run.options);
    for (const auto& m : run.keyframes) est->AddKeyframe(m);
    const int64_t end_id = run.keyframes.back().keyframe_id;
    EXPECT_LT((est->LatestPose().translation() - run.truth.at(end_id).translation()).norm(), 0.1)
        << mode;
    EXPECT_GE(est->Stats().rejections.count("landmark_gate_reopened"), 1u) << mode;
  }
}

}  // namespace
}  // namespace tofslam::backend
