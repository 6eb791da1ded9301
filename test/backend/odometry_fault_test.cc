// Odometry faults found by relocalization (backend/estimator.h, OdometryFault): wheels that slip
// where nothing else sees it (here: no ICP at all) carry the estimate away with their usual tight
// information. The window relocalizes on the tags that follow and says between which keyframes the
// fault lies; the global keyframe graph, told so, lets the tags at both ends place the keyframes
// between them instead of the faulty wheels. Untold, the graph keeps the wheels and bends the tags.
#include <gtest/gtest.h>

#include "backend/global_keyframe_graph.h"
#include "backend/sliding_window_smoother.h"
#include "synthetic_run.h"

namespace tofslam::backend {
namespace {

using testing::MakeCircleRun;
using testing::PositionRmse;
using testing::SyntheticConfig;
using testing::SyntheticRun;

constexpr int kSlipFirst = 15, kSlipLast = 18;  // keyframes whose wheel increments slip
constexpr int64_t kFirstId = 100;               // MakeCircleRun's first keyframe id

SyntheticConfig CircleWithTags() {
  SyntheticConfig c;
  c.num_keyframes = 60;
  c.tag_keyframes = {5, 30, 56};
  return c;
}

SyntheticRun SlippingRun() {
  SyntheticRun run = MakeCircleRun(CircleWithTags());
  for (int k = kSlipFirst; k <= kSlipLast; ++k) {
    Eigen::Isometry3d& T = run.keyframes[k].odometry->T_a_b;
    T.translation() *= 1.6;  // the wheels report 60 % more than the robot moved
  }
  run.options.window.gate_reopen_after = 1000;  // only relocalization may bring it back
  return run;
}

std::map<int64_t, Eigen::Isometry3d> GraphPoses(const SyntheticRun& run,
                                                const std::map<int64_t, Eigen::Isometry3d>& guess,
                                                const std::vector<OdometryFault>& faults,
                                                int* marked) {
  GlobalKeyframeGraph graph(run.options, GlobalGraphConfig{});
  for (const KeyframeMeasurements& m : run.keyframes) graph.AddKeyframe(m, guess.at(m.keyframe_id));
  *marked = 0;
  for (const OdometryFault& f : faults) *marked += graph.MarkOdometryFault(f);
  EXPECT_TRUE(graph.Optimize().solved);
  return graph.Poses();
}

TEST(OdometryFault, WindowLocatesTheSlipAndTheGraphFollowsTheTags) {
  const SyntheticRun run = SlippingRun();
  SlidingWindowSmoother window(run.options);
  for (const KeyframeMeasurements& m : run.keyframes) window.AddKeyframe(m);
  const std::vector<OdometryFault> faults = window.TakeOdometryFaults();
  ASSERT_GE(faults.size(), 1u);
  // The slip lies in (after, through]: after the last tag that agreed, by the first that did not.
  EXPECT_GE(faults[0].after_keyframe, kFirstId);
  EXPECT_LT(faults[0].after_keyframe, kFirstId + kSlipFirst);
  EXPECT_GE(faults[0].through_keyframe, kFirstId + kSlipLast);
  EXPECT_TRUE(window.TakeOdometryFaults().empty());  // taken once

  const std::map<int64_t, Eigen::Isometry3d> guess = window.Poses();
  int marked = 0;
  const double told = PositionRmse(GraphPoses(run, guess, faults, &marked), run.truth);
  EXPECT_GE(marked, kSlipLast - kSlipFirst + 1);
  const double untold = PositionRmse(GraphPoses(run, guess, {}, &marked), run.truth);
  EXPECT_EQ(marked, 0);
  EXPECT_LT(told, 0.5 * untold) << "told " << told << " untold " << untold;
  EXPECT_LT(told, 0.25) << "untold " << untold;
}

TEST(OdometryFault, NominalRunHasNone) {
  SyntheticRun run = MakeCircleRun(CircleWithTags());
  run.options.window.gate_reopen_after = 1000;
  SlidingWindowSmoother window(run.options);
  for (const KeyframeMeasurements& m : run.keyframes) window.AddKeyframe(m);
  EXPECT_TRUE(window.TakeOdometryFaults().empty());
}

TEST(OdometryFault, SwitchedOffChangesNothing) {
  const SyntheticRun run = SlippingRun();
  GlobalGraphConfig off;
  off.odometry_fault_variance_factor = 0;
  GlobalKeyframeGraph graph(run.options, off);
  for (const KeyframeMeasurements& m : run.keyframes)
    graph.AddKeyframe(m, run.truth.at(m.keyframe_id));
  EXPECT_EQ(graph.MarkOdometryFault({kFirstId, kFirstId + 30}), 0);
  GlobalGraphConfig bad;
  bad.odometry_fault_variance_factor = 0.5;
  EXPECT_NE(bad.Validate().find("odometry_fault_variance_factor"), std::string::npos);
}

}  // namespace
}  // namespace tofslam::backend
