// The simulator's kidnap fault (sensors/sim/kidnap.h): while carried the robot moves along its
// path with continuous ground truth, no encoder samples are written and the tick counts resume
// unchanged; afterwards it drives on from the put-down point. Bad kidnaps are clear errors.
#include <gtest/gtest.h>

#include <stdexcept>

#include "sensors/geometry.h"
#include "sensors/sim/kidnap.h"
#include "sensors/sim/scenario.h"
#include "sensors/sim/trajectory.h"
#include "sensors/sim/wheel_sim.h"

namespace tofslam::sim {
namespace {

Scenario Corridor() {
  return LoadScenario(std::string(TOFSLAM_DATASETS) + "/scenarios/corridor_loop.yaml");
}

TEST(SimKidnap, CarriedAlongThePathWithContinuousTruth) {
  const Scenario sc = Corridor();
  const Trajectory path = Trajectory::Build(sc.path);
  const KidnappedPath motion(path, {{20.0, 4.0, 2.0}});
  EXPECT_FALSE(motion.Carried(19.99));
  EXPECT_TRUE(motion.Carried(20.0));
  EXPECT_TRUE(motion.Carried(23.99));
  EXPECT_FALSE(motion.Carried(24.0));
  EXPECT_DOUBLE_EQ(motion.CarryEnd(21.0), 24.0);
  // Put down 2 m further along the path, and driving on from there at the path's pace.
  const double s_lifted = path.ArcLengthAt(20.0);
  EXPECT_NEAR(motion.At(24.0).arc_length_m, s_lifted + 2.0, 1e-6);
  EXPECT_NEAR(motion.At(30.0).arc_length_m - motion.At(24.0).arc_length_m, 6.0 * 0.8,
              1e-6);  // cruising
  // Continuous: no 10 ms step longer than the path's top speed allows.
  Eigen::Isometry3d prev = motion.T_world_base(0.0);
  for (double t = 0.01; t < 40.0; t += 0.01) {
    const Eigen::Isometry3d T = motion.T_world_base(t);
    EXPECT_LE((T.translation() - prev.translation()).norm(), 0.8 * 0.01 + 1e-6) << t;
    prev = T;
  }
  // Without kidnaps it is the path itself.
  const KidnappedPath plain(path, {});
  EXPECT_TRUE(plain.T_world_base(33.3).isApprox(path.T_world_base(33.3)));
}

TEST(SimKidnap, EncodersStopAndResumeUnchanged) {
  const Scenario sc = Corridor();
  const Trajectory path = Trajectory::Build(sc.path);
  WheelSimConfig cfg = sc.wheels;
  cfg.noise = false;
  cfg.kidnaps = {{20.0, 4.0, 2.0}};
  const std::vector<EncoderSample> enc = SimulateEncoders(path, cfg, 30.0, 1);
  const EncoderSample* before = nullptr;
  const EncoderSample* after = nullptr;
  for (const EncoderSample& e : enc) {
    EXPECT_FALSE(e.stamp >= 20.0 && e.stamp < 24.0) << e.stamp;
    if (e.stamp < 20.0) before = &e;
    if (!after && e.stamp >= 24.0) after = &e;
  }
  ASSERT_TRUE(before && after);
  EXPECT_NEAR(after->stamp, 24.0, 1e-9);
  // The wheels did not turn while carried (the last 10 ms before the lift are not counted).
  EXPECT_EQ(after->left_ticks, before->left_ticks);
  EXPECT_EQ(after->right_ticks, before->right_ticks);
  // 0.8 m/s after the put-down: about 0.8 m of travel in the next second.
  const EncoderSample& later = enc[static_cast<size_t>(after - enc.data()) + 100];
  EXPECT_NEAR((later.left_ticks - after->left_ticks) * cfg.truth.MetresPerTickLeft(), 0.8, 0.05);
}

TEST(SimKidnap, InvalidKidnapsAreErrors) {
  const Scenario sc = Corridor();
  const Trajectory path = Trajectory::Build(sc.path);
  EXPECT_THROW(KidnappedPath(path, {{10.0, 0.0, 2.0}}), std::invalid_argument);
  EXPECT_THROW(KidnappedPath(path, {{-1.0, 1.0, 2.0}}), std::invalid_argument);
  EXPECT_THROW(KidnappedPath(path, {{10.0, 4.0, 2.0}, {12.0, 4.0, 2.0}}), std::invalid_argument);
  EXPECT_EQ(Kidnap{}.Validate().rfind("duration_s", 0), 0u);
}

}  // namespace
}  // namespace tofslam::sim
