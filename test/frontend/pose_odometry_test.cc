// Odometry from reported poses: on the poses of a wheel arc it reproduces the wheel model's
// motion between any stamps; its covariance composes over split intervals (random walk), uses a
// reading's own covariance when given, and propagates as the wheel model does; bad samples are
// counted, not thrown.
#include "frontend/pose_odometry.h"

#include <gtest/gtest.h>

#include <cmath>

#include "frontend/wheel_odometry.h"

namespace tofslam::frontend {
namespace {

WheelParameters AckParams() {
  WheelParameters p;
  p.model = WheelModelType::kAckermann;
  p.ticks_per_revolution = 2.0 * M_PI * 1000.0;  // 1 tick = 1 mm
  p.left_wheel_radius_m = 1.0;
  p.right_wheel_radius_m = 1.0;
  p.track_width_m = 0.5;
  p.wheelbase_m = 0.8;
  p.noise_fraction = 0.02;
  return p;
}

// A turning Ackermann drive: 100 Hz ticks, the steering angle changing every 0.5 s.
std::vector<EncoderSample> TurningDrive() {
  std::vector<EncoderSample> out;
  int64_t ticks = 0;
  for (int k = 0; k <= 300; ++k) {
    EncoderSample s;
    s.stamp = 5.0 + 0.01 * k;
    s.left_ticks = s.right_ticks = ticks;
    s.has_steering = true;
    s.steering_rad = 0.3 * std::sin(0.02 * (k / 50));
    out.push_back(s);
    ticks += 5 + (k / 40);
  }
  return out;
}

// The wheel odometry's poses at every encoder stamp, as an odometry topic would report them.
PoseOdometry PosesOf(const WheelOdometry& wheels, const std::vector<EncoderSample>& samples,
                     const PoseOdometryConfig& config = {}) {
  PoseOdometry odo(config);
  for (const EncoderSample& s : samples) {
    OdometryPoseSample p;
    p.stamp = s.stamp;
    p.T_odom_base = wheels.Integrate(samples.front().stamp, s.stamp).T_a_b;
    odo.AddSample(p);
  }
  return odo;
}

void ExpectPoseNear(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tol) {
  EXPECT_NEAR((a.translation() - b.translation()).norm(), 0.0, tol);
  EXPECT_NEAR(RotationAngle(a.inverse() * b), 0.0, tol);
}

TEST(PoseOdometry, ReproducesTheWheelArcBetweenAnyStamps) {
  const std::vector<EncoderSample> samples = TurningDrive();
  WheelOdometry wheels(AckParams());
  for (const EncoderSample& s : samples) wheels.AddSample(s);
  const PoseOdometry odo = PosesOf(wheels, samples);
  // Stamps between samples: the geodesic of a constant-curvature interval is the wheel's arc.
  for (const auto& [t0, t1] : std::vector<std::pair<double, double>>{
           {5.0, 8.0}, {5.123, 7.456}, {6.0051, 6.0052}, {7.9, 6.1}}) {
    const OdometryIncrement a = odo.Integrate(t0, t1);
    const OdometryIncrement b = wheels.Integrate(t0, t1);
    ASSERT_TRUE(a.ok) << a.reason;
    ExpectPoseNear(a.T_a_b, b.T_a_b, 1e-9);
    EXPECT_NEAR(a.distance_m, b.distance_m, 1e-6);
  }
  EXPECT_FALSE(odo.Integrate(4.9, 6.0).ok);
  EXPECT_FALSE(odo.Integrate(6.0, 8.1).ok);
  EXPECT_EQ(odo.Integrate(6.0, 8.1).reason, "t1 after the last odometry pose");
}

TEST(PoseOdometry, CovarianceComposesOverSplitIntervals) {
  const std::vector<EncoderSample> samples = TurningDrive();
  WheelOdometry wheels(AckParams());
  for (const EncoderSample& s : samples) wheels.AddSample(s);
  PoseOdometryConfig c;
  c.planar = false;
  c.sigma_floor_m = c.sigma_floor_rad = 0.0;  // floors are added once per call
  const PoseOdometry odo = PosesOf(wheels, samples, c);
  const double t0 = 5.2, t1 = 6.537, t2 = 7.8;
  const OdometryIncrement a = odo.Integrate(t0, t1), b = odo.Integrate(t1, t2);
  const OdometryIncrement whole = odo.Integrate(t0, t2);
  const Matrix6d Ad = AdjointSE3(b.T_a_b.inverse());
  const Matrix6d composed = Ad * a.covariance * Ad.transpose() + b.covariance;
  // Equal up to where inside the split interval its noise enters (about its motion, 1e-6 rel.).
  EXPECT_LT((composed - whole.covariance).norm(), 1e-5 * whole.covariance.norm());
  // The documented model, var_t = k_t^2 |d|, on a straight path (no lever arm from rotation).
  const double k = c.translation_noise_m_per_sqrt_m;
  PoseOdometry straight(c);
  for (int i = 0; i <= 10; ++i) {
    OdometryPoseSample p;
    p.stamp = i * 0.1;
    p.T_odom_base = Se2ToSe3(0.05 * i, 0, 0);
    straight.AddSample(p);
  }
  const OdometryIncrement s = straight.Integrate(0.0, 1.0);
  EXPECT_NEAR(s.covariance(0, 0), k * k * 0.5, 1e-12);  // along the path: no lever arm
  EXPECT_GT(s.covariance(1, 1), k * k * 0.5);           // sideways: plus the heading noise
}

TEST(PoseOdometry, UsesAReadingsCovarianceAndHoldsPlanarAxes) {
  PoseOdometry odo;  // planar by default
  for (int i = 0; i <= 4; ++i) {
    OdometryPoseSample p;
    p.stamp = i * 0.5;
    p.T_odom_base = Se2ToSe3(0.1 * i, 0, 0);
    if (i > 0) p.increment_covariance.diagonal() << 4e-4, 9e-4, 1.0, 1.0, 1.0, 1e-4;
    odo.AddSample(p);
  }
  const OdometryIncrement r = odo.Integrate(0.25, 1.25);  // half, one, half reading intervals
  ASSERT_TRUE(r.ok);
  const double floor2 = 1e-8;
  EXPECT_NEAR(r.covariance(0, 0), 2 * 4e-4 + floor2, 1e-12);
  EXPECT_NEAR(r.covariance(5, 5), 2 * 1e-4 + floor2, 1e-12);
  EXPECT_GT(r.covariance(1, 1), 2 * 9e-4);     // plus the yaw variance times the lever arm
  EXPECT_DOUBLE_EQ(r.covariance(2, 2), 1e-6);  // z, roll, pitch held
  EXPECT_DOUBLE_EQ(r.covariance(3, 3), 1e-6);
  EXPECT_DOUBLE_EQ(r.covariance(2, 5), 0.0);
  // The inverse motion.
  const OdometryIncrement back = odo.Integrate(1.25, 0.25);
  ExpectPoseNear(back.T_a_b, r.T_a_b.inverse(), 1e-12);
}

TEST(PoseOdometry, CountsBadSamples) {
  PoseOdometry odo;
  OdometryPoseSample p;
  p.stamp = 1.0;
  odo.AddSample(p);
  odo.AddSample(p);  // same stamp
  p.stamp = 2.0;
  p.T_odom_base.translation().x() = std::nan("");
  odo.AddSample(p);
  EXPECT_EQ(odo.size(), 1u);
  EXPECT_EQ(odo.rejected_samples(), 2u);
  PoseOdometryConfig bad;
  bad.translation_noise_m_per_sqrt_m = -1;
  EXPECT_FALSE(bad.Validate().empty());
  EXPECT_TRUE(PoseOdometryConfig{}.Validate().empty());
}

}  // namespace
}  // namespace tofslam::frontend
