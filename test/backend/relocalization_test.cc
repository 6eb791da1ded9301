// Relocalization after a rejection streak (backend/relocalization.h): a kidnapped estimate (one
// keyframe's odometry 1.3 m and 9 deg wrong, with its usual tight information) rejects every tag
// that follows; agreeing rejected fixes re-anchor the window and the Kalman filter, where without
// relocalization (and with the gates' reopening switched off) they stay lost. Also the streak's
// agreement rules on their own.
#include "backend/relocalization.h"

#include <gtest/gtest.h>

#include "synthetic_run.h"

namespace tofslam::backend {
namespace {

using testing::MakeCircleRun;
using testing::SyntheticConfig;
using testing::SyntheticRun;

constexpr int kKidnapKeyframe = 20;

SyntheticRun KidnappedRun(const std::vector<int>& tag_keyframes) {
  SyntheticConfig c;
  c.num_keyframes = 60;
  c.tag_keyframes = tag_keyframes;
  SyntheticRun run = MakeCircleRun(c);
  KeyframeMeasurements& m = run.keyframes[kKidnapKeyframe];
  m.odometry->T_a_b = m.odometry->T_a_b * Se2ToSe3(1.2, 0.6, 0.15);
  run.options.window.gate_reopen_after = 1000;  // only relocalization may bring it back
  run.options.kf.gate_reopen_after = 1000;
  return run;
}

double NewestError(const std::string& mode, const SyntheticRun& run, int64_t* relocalizations) {
  auto est = CreateEstimator(mode, run.options);
  for (const auto& m : run.keyframes) est->AddKeyframe(m);
  const auto& factors = est->Stats().factors;
  *relocalizations = factors.count("relocalization") ? factors.at("relocalization") : 0;
  const int64_t end_id = run.keyframes.back().keyframe_id;
  return (est->LatestPose().translation() - run.truth.at(end_id).translation()).norm();
}

TEST(Relocalization, OneTagOverSeveralKeyframesReanchors) {
  SyntheticRun run = KidnappedRun({5, 30, 56});  // the last tag near the end: no drift after it
  for (const std::string mode : {"window", "kf"}) {
    int64_t relocalizations = 0;
    const double err = NewestError(mode, run, &relocalizations);
    EXPECT_LT(err, 0.1) << mode;
    EXPECT_GE(relocalizations, 1) << mode;
    SyntheticRun off = run;
    off.options.window.relocalization.enabled = false;
    off.options.kf.relocalization.enabled = false;
    const double err_off = NewestError(mode, off, &relocalizations);
    EXPECT_GT(err_off, 0.3) << mode;  // still lost (0.5 m here)
    EXPECT_EQ(relocalizations, 0) << mode;
  }
}

TEST(Relocalization, TwoTagsReanchorAtOnce) {
  SyntheticRun run = KidnappedRun({5, 55, 56});
  // One keyframe seeing both tags suffices: with the single-tag rule out of reach, two agreeing
  // tags still re-anchor.
  run.options.window.relocalization.min_keyframes_single_tag = 1000;
  run.options.kf.relocalization.min_keyframes_single_tag = 1000;
  for (const std::string mode : {"window", "kf"}) {
    int64_t relocalizations = 0;
    EXPECT_LT(NewestError(mode, run, &relocalizations), 0.1) << mode;
    EXPECT_GE(relocalizations, 1) << mode;
  }
}

RejectedFix Fix(int64_t kf, int tag, const Eigen::Isometry3d& T) {
  RejectedFix f;
  f.keyframe_id = kf;
  f.stamp = 0.5 * kf;
  f.observation.tag_id = tag;
  f.T_world_base_fix = T;
  return f;
}

TEST(Relocalization, StreakNeedsAgreement) {
  RelocalizationConfig c;
  std::map<int64_t, Eigen::Isometry3d> est;
  for (int k = 0; k < 10; ++k) est[k] = Se2ToSe3(0.2 * k, 0.0, 0.0);  // estimate: straight along x
  const Eigen::Isometry3d offset = Se2ToSe3(2.0, 1.0, 0.2);           // truth = offset * estimate
  RejectionStreak streak(c);
  streak.Add(Fix(1, 7, offset * est[1]));
  EXPECT_FALSE(streak.Check(est, 9));                        // one fix is not a streak
  streak.Add(Fix(3, 8, Se2ToSe3(-4.0, 3.0, 1.0) * est[3]));  // a second tag, disagreeing
  EXPECT_FALSE(streak.Check(est, 9));
  streak.Add(Fix(4, 9, offset * est[4]));  // a third one agreeing with the first
  const auto fix = streak.Check(est, 9);
  ASSERT_TRUE(fix);
  EXPECT_EQ(fix->distinct_tags, 2);
  EXPECT_EQ(fix->agreeing.size(), 2u);
  EXPECT_LT((fix->T_world_base_newest.translation() - (offset * est[9]).translation()).norm(),
            1e-9);
  streak.Clear();
  EXPECT_FALSE(streak.Check(est, 9));
  // One tag: only from min_keyframes_single_tag keyframes on.
  c.min_keyframes_single_tag = 4;
  streak = RejectionStreak(c);
  for (int k = 1; k <= c.min_keyframes_single_tag; ++k) {
    EXPECT_FALSE(streak.Check(est, 9)) << k;
    streak.Add(Fix(k, 7, offset * est[k]));
  }
  EXPECT_TRUE(streak.Check(est, 9));
  // ... and only near the estimate: one tag saying "10 m away" is not trusted (a mis-identified
  // tag), two agreeing tags are.
  streak.Clear();
  const Eigen::Isometry3d far = Se2ToSe3(10.0, 0.0, 0.0);
  for (int k = 1; k <= 5; ++k) streak.Add(Fix(k, 7, far * est[k]));
  EXPECT_FALSE(streak.Check(est, 9));
  streak.Add(Fix(6, 8, far * est[6]));
  EXPECT_TRUE(streak.Check(est, 9));
  // Old fixes are forgotten.
  streak.Add(Fix(9, 7, offset * est[9]));
  RejectedFix late = Fix(9, 7, offset * est[9]);
  late.stamp = 100.0;
  streak.Add(late);
  EXPECT_FALSE(streak.Check(est, 9));
}

}  // namespace
}  // namespace tofslam::backend
