// Wheel odometry against analytic arcs, split/whole consistency, and a Monte-Carlo check that the
// propagated covariance matches the documented per-wheel noise model.
#include "frontend/wheel_odometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

namespace tofslam::frontend {
namespace {

WheelParameters DiffParams() {
  WheelParameters p;
  p.model = WheelModelType::kDifferential;
  p.ticks_per_revolution = 2.0 * M_PI * 1000.0;
  p.left_wheel_radius_m = 1.0;  // 1 tick = 1 mm exactly
  p.right_wheel_radius_m = 1.0;
  p.track_width_m = 0.5;
  p.noise_fraction = 0.02;
  return p;
}

WheelParameters AckParams() {
  WheelParameters p = DiffParams();
  p.model = WheelModelType::kAckermann;
  p.wheelbase_m = 0.8;
  p.steering_noise_rad = 0.01;
  return p;
}

// Constant-rate samples: left/right ticks per sample, n samples at dt.
WheelOdometry MakeConstant(const WheelParameters& p, int64_t dl, int64_t dr, int n, double dt,
                           double steering = 0.0) {
  WheelOdometry odo(p);
  for (int k = 0; k <= n; ++k) {
    EncoderSample s;
    s.stamp = 10.0 + k * dt;
    s.left_ticks = 1000 + k * dl;
    s.right_ticks = -500 + k * dr;
    s.has_steering = p.model == WheelModelType::kAckermann;
    s.steering_rad = steering;
    odo.AddSample(s);
  }
  return odo;
}

// Analytic arc of the base origin: distance D, heading change PHI.
Eigen::Isometry3d Arc(double D, double PHI) {
  if (std::abs(PHI) < 1e-12) return Se2ToSe3(D, 0, 0);
  const double R = D / PHI;
  return Se2ToSe3(R * std::sin(PHI), R * (1 - std::cos(PHI)), PHI);
}

void ExpectPoseNear(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tol) {
  EXPECT_NEAR((a.translation() - b.translation()).norm(), 0.0, tol);
  EXPECT_NEAR(RotationAngle(a.inverse() * b), 0.0, tol);
}

// Encoder samples of a robot whose steering reads `b` rad off and whose wheels are (1 + sc) times
// the nominal radius (right/left apart by e), driving n samples of (dl, dr) metres at steering
// delta, 0.1 s apart, fed to the nominal odometry.
WheelOdometry OffsetRobot(const WheelParameters& p, const WheelOdometryConfig& cfg, int n,
                          double dl, double dr, double delta, double b, double sc, double e) {
  WheelOdometry odo(p, cfg);
  for (int k = 0; k <= n; ++k) {
    EncoderSample s;
    s.stamp = k * 0.1;
    s.left_ticks = std::llround(k * dl * (1 + sc - 0.5 * e) / p.MetresPerTickLeft());
    s.right_ticks = std::llround(k * dr * (1 + sc + 0.5 * e) / p.MetresPerTickRight());
    s.has_steering = p.model == WheelModelType::kAckermann;
    s.steering_rad = delta + b;
    odo.AddSample(s);
  }
  return odo;
}

TEST(WheelOdometry, DifferentialStraightLine) {
  const WheelOdometry odo = MakeConstant(DiffParams(), 20, 20, 100, 0.01);  // 2 m in 1 s
  const auto r = odo.Integrate(10.0, 11.0);
  ASSERT_TRUE(r.ok) << r.reason;
  ExpectPoseNear(r.T_a_b, Se2ToSe3(2.0, 0, 0), 1e-9);
  EXPECT_NEAR(r.distance_m, 2.0, 1e-9);
}

TEST(WheelOdometry, DifferentialArcAtArbitraryStamps) {
  // 18 mm left, 22 mm right per 10 ms: v = 2 m/s, w = (0.022-0.018)/0.5/0.01 = 0.8 rad/s.
  const WheelOdometry odo = MakeConstant(DiffParams(), 18, 22, 300, 0.01);
  const double t0 = 10.0137, t1 = 12.4071;  // not on sample stamps: interpolation, not nearest
  const auto r = odo.Integrate(t0, t1);
  ASSERT_TRUE(r.ok) << r.reason;
  const double T = t1 - t0;
  ExpectPoseNear(r.T_a_b, Arc(2.0 * T, 0.8 * T), 1e-9);
}

TEST(WheelOdometry, AckermannStraightAndArc) {
  const WheelOdometry straight = MakeConstant(AckParams(), 15, 15, 100, 0.01, 0.0);
  const auto rs = straight.Integrate(10.2, 10.9);
  ASSERT_TRUE(rs.ok);
  ExpectPoseNear(rs.T_a_b, Se2ToSe3(1.5 * 0.7, 0, 0), 1e-9);

  const double delta = 0.3;
  const WheelOdometry arc = MakeConstant(AckParams(), 15, 15, 400, 0.01, delta);
  const double t0 = 10.055, t1 = 13.5;
  const auto ra = arc.Integrate(t0, t1);
  ASSERT_TRUE(ra.ok) << ra.reason;
  const double D = 1.5 * (t1 - t0);
  ExpectPoseNear(ra.T_a_b, Arc(D, D * std::tan(delta) / 0.8), 1e-9);
  // Right turn (negative steering) mirrors the left turn.
  const WheelOdometry arc_r = MakeConstant(AckParams(), 15, 15, 400, 0.01, -delta);
  const auto rr = arc_r.Integrate(t0, t1);
  ASSERT_TRUE(rr.ok);
  EXPECT_NEAR(rr.T_a_b.translation().y(), -ra.T_a_b.translation().y(), 1e-9);
}

TEST(WheelOdometry, SplitIntervalEqualsWhole) {
  for (const WheelParameters& p : {DiffParams(), AckParams()}) {
    WheelOdometry odo(p);
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> dtick(5, 30);
    int64_t l = 0, rt = 0;
    for (int k = 0; k <= 200; ++k) {
      EncoderSample s;
      s.stamp = k * 0.01;
      l += dtick(rng);
      rt += dtick(rng);
      s.left_ticks = l;
      s.right_ticks = rt;
      s.steering_rad = 0.2 * std::sin(k * 0.05);
      odo.AddSample(s);
    }
    const auto whole = odo.Integrate(0.123, 1.877);
    const auto a = odo.Integrate(0.123, 0.9555);
    const auto b = odo.Integrate(0.9555, 1.877);
    ASSERT_TRUE(whole.ok && a.ok && b.ok);
    ExpectPoseNear(whole.T_a_b, a.T_a_b * b.T_a_b, 1e-12);
    // Covariance of the composition: Ad(Tb^-1) Pa Ad^T + Pb (planar block; the fixed z, roll,
    // pitch entries and the floors are added once per call, so compare x, y, yaw minus floors).
    const Matrix6d Ad = AdjointSE3(b.T_a_b.inverse());
    WheelOdometryConfig c;
    Matrix6d floors = Matrix6d::Zero();
    floors(0, 0) = floors(1, 1) = c.sigma_floor_xy_m * c.sigma_floor_xy_m;
    floors(5, 5) = c.sigma_floor_yaw_rad * c.sigma_floor_yaw_rad;
    auto planar = [&](const Matrix6d& P) {
      Matrix6d Q = P;
      Q.row(2).setZero();
      Q.row(3).setZero();
      Q.row(4).setZero();
      Q.col(2).setZero();
      Q.col(3).setZero();
      Q.col(4).setZero();
      return Q;
    };
    const Matrix6d composed = planar(Ad * (planar(a.covariance) - floors) * Ad.transpose() +
                                     planar(b.covariance) - floors);
    const Matrix6d direct = planar(whole.covariance) - floors;
    // Not bit-exact: splitting one sample interval splits its lumped wheel noise into two
    // independent halves, which differs at second order in the interval length (~1e-5 here).
    EXPECT_LT((composed - direct).norm(), 1e-3 * direct.norm());
    EXPECT_NEAR(whole.distance_m, a.distance_m + b.distance_m, 1e-12);
  }
}

TEST(WheelOdometry, CovarianceGrowsWithDistanceAsSpecified) {
  const WheelParameters p = DiffParams();
  const WheelOdometry odo = MakeConstant(p, 20, 20, 400, 0.01);
  const auto r1 = odo.Integrate(10.0, 11.0);  // 2 m
  const auto r2 = odo.Integrate(10.0, 12.0);  // 4 m
  ASSERT_TRUE(r1.ok && r2.ok);
  // Straight line: var(x) = (var_l + var_r) / 4 = k^2 * D / 2 (+ floor), linear in distance.
  const double floor = 1e-8;
  EXPECT_NEAR(r1.covariance(0, 0) - floor, p.noise_fraction * p.noise_fraction * 2.0 / 2.0, 1e-12);
  EXPECT_NEAR(r2.covariance(0, 0) - floor, 2.0 * (r1.covariance(0, 0) - floor), 1e-12);
  // Heading: var = (var_l + var_r) / b^2 = 2 k^2 D / b^2; lateral grows faster (D^3).
  EXPECT_NEAR(r1.covariance(5, 5) - 1e-8, 2 * 4e-4 * 2.0 / 0.25, 1e-12);
  EXPECT_GT(r2.covariance(1, 1), 7.0 * r1.covariance(1, 1));
  // z, roll, pitch fixed and small, uncorrelated with the planar part.
  EXPECT_DOUBLE_EQ(r2.covariance(2, 2), 1e-6);
  EXPECT_DOUBLE_EQ(r2.covariance(3, 3), 1e-6);
  EXPECT_DOUBLE_EQ(r2.covariance(0, 3), 0.0);
}

TEST(WheelOdometry, CovarianceMatchesMonteCarlo) {
  for (const bool ackermann : {false, true}) {
    WheelParameters p = ackermann ? AckParams() : DiffParams();
    p.ticks_per_revolution = 2.0 * M_PI * 1e7;  // 0.1 um ticks: quantisation negligible
    const int n = 50;
    const double dl = 0.02, dr = 0.024, delta = 0.25;
    auto run = [&](std::mt19937* rng) {
      std::normal_distribution<double> z(0.0, 1.0);
      WheelOdometry odo(p);
      double L = 0, R = 0;
      for (int k = 0; k <= n; ++k) {
        EncoderSample s;
        s.stamp = k * 0.1;
        s.left_ticks = std::llround(L / p.MetresPerTickLeft());
        s.right_ticks = std::llround(R / p.MetresPerTickRight());
        // The documented steering noise: white, independent per reading (as the simulator draws
        // it); each interval uses the mean of its two readings.
        s.steering_rad = delta + ((ackermann && rng) ? z(*rng) * p.steering_noise_rad : 0.0);
        odo.AddSample(s);
        const double nl = rng ? z(*rng) * p.noise_fraction * std::sqrt(dl) : 0.0;
        const double nr = rng ? z(*rng) * p.noise_fraction * std::sqrt(dr) : 0.0;
        L += dl + nl;
        R += dr + nr;
      }
      return odo.Integrate(0.0, n * 0.1);
    };
    const auto nominal = run(nullptr);
    ASSERT_TRUE(nominal.ok);
    std::mt19937 rng(11);
    const int trials = 3000;
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    for (int i = 0; i < trials; ++i) {
      const auto r = run(&rng);
      const Vector6d e = LogSE3(nominal.T_a_b.inverse() * r.T_a_b);
      const Eigen::Vector3d e3(e(0), e(1), e(5));
      S += e3 * e3.transpose() / trials;
    }
    Eigen::Matrix3d P;
    const int idx[3] = {0, 1, 5};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) P(a, b) = nominal.covariance(idx[a], idx[b]);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(S(a, a) / P(a, a), 1.0, 0.12) << "ackermann " << ackermann << " axis " << a;
    }
  }
}

// The steering term alone: white noise per reading averages out along the path, so the same 1 m
// arc sampled twice as often has half the heading variance, and the propagated variance follows.
TEST(WheelOdometry, SteeringNoiseIsWhitePerReading) {
  WheelParameters p = AckParams();
  p.ticks_per_revolution = 2.0 * M_PI * 1e7;
  p.noise_fraction = 0.0;
  const double delta = 0.2;
  std::mt19937 rng(3);
  std::normal_distribution<double> z(0.0, 1.0);
  double model_var[2] = {0, 0};
  for (const int n : {40, 80}) {
    const double step = 1.0 / n;  // arc per sample interval, m
    auto run = [&](bool noisy) {
      WheelOdometry odo(p);
      for (int k = 0; k <= n; ++k) {
        EncoderSample s;
        s.stamp = k * 0.01;
        s.left_ticks = s.right_ticks = std::llround(k * step / p.MetresPerTickLeft());
        s.steering_rad = delta + (noisy ? z(rng) * p.steering_noise_rad : 0.0);
        odo.AddSample(s);
      }
      return odo.Integrate(0.0, n * 0.01);
    };
    const auto nominal = run(false);
    ASSERT_TRUE(nominal.ok);
    double var = 0;
    const int trials = 4000;
    for (int i = 0; i < trials; ++i) {
      const double e = LogSE3(nominal.T_a_b.inverse() * run(true).T_a_b)(5);
      var += e * e / trials;
    }
    const double floor = std::pow(WheelOdometryConfig{}.sigma_floor_yaw_rad, 2);
    EXPECT_NEAR(var / (nominal.covariance(5, 5) - floor), 1.0, 0.08) << n << " samples";
    model_var[n == 80] = nominal.covariance(5, 5) - floor;
  }
  EXPECT_NEAR(model_var[1] / model_var[0], 0.5, 0.01);
}

// The systematic terms: a constant steering offset, wheel-radius scale and right/left ratio,
// each drawn once per trial, spread the integrated pose as the propagated G diag(sigma^2) G^T.
TEST(WheelOdometry, SystematicCalibrationTermsMatchMonteCarlo) {
  for (const bool ackermann : {false, true}) {
    WheelParameters p = ackermann ? AckParams() : DiffParams();
    p.ticks_per_revolution = 2.0 * M_PI * 1e7;
    p.noise_fraction = 0.0;  // only the systematic terms
    p.steering_noise_rad = 0.0;
    WheelOdometryConfig cfg;
    cfg.steering_offset_sigma_rad = ackermann ? 0.01 : 0.0;
    cfg.scale_sigma = 0.02;
    cfg.differential_scale_sigma = ackermann ? 0.0 : 0.01;
    const int n = 60;
    const double dl = 0.02, dr = 0.023, delta = 0.2;
    auto run = [&](double b, double sc, double e) {
      return OffsetRobot(p, cfg, n, dl, dr, delta, b, sc, e).Integrate(0.0, n * 0.1);
    };
    const auto nominal = run(0, 0, 0);
    ASSERT_TRUE(nominal.ok);
    std::mt19937 rng(5);
    std::normal_distribution<double> z(0.0, 1.0);
    const int trials = 3000;
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    for (int i = 0; i < trials; ++i) {
      const auto r = run(z(rng) * cfg.steering_offset_sigma_rad, z(rng) * cfg.scale_sigma,
                         z(rng) * cfg.differential_scale_sigma);
      const Vector6d d = LogSE3(nominal.T_a_b.inverse() * r.T_a_b);
      const Eigen::Vector3d d3(d(0), d(1), d(5));
      S += d3 * d3.transpose() / trials;
    }
    const int idx[3] = {0, 1, 5};
    for (int a = 0; a < 3; ++a) {
      // Minus the floors (1e-4 m and 1e-4 rad, squared) that keep a standing robot finite.
      const double P = nominal.covariance(idx[a], idx[a]) - 1e-8;
      EXPECT_NEAR(S(a, a) / P, 1.0, 0.12) << "ackermann " << ackermann << " axis " << a;
    }
    // Linear growth of the heading sigma with distance (not sqrt): twice the stretch, twice
    // the sigma, when only the systematic heading terms act.
    const WheelOdometry odo = OffsetRobot(p, cfg, 2 * n, dl, dr, delta, 0.0, 0.0, 0.0);
    const double s1 = std::sqrt(odo.Integrate(0.0, n * 0.1).covariance(5, 5) - 1e-8);
    const double s2 = std::sqrt(odo.Integrate(0.0, 2 * n * 0.1).covariance(5, 5) - 1e-8);
    EXPECT_NEAR(s2 / s1, 2.0, 0.02) << "ackermann " << ackermann;
  }
}

// The calibration Jacobian (one prior sigma per column) predicts, to first order, the motion a
// robot with those offsets reports, forwards and backwards.
TEST(WheelOdometry, CalibrationJacobianPredictsTheOffsetRobot) {
  for (const bool ackermann : {false, true}) {
    WheelParameters p = ackermann ? AckParams() : DiffParams();
    p.ticks_per_revolution = 2.0 * M_PI * 1e7;
    WheelOdometryConfig cfg;
    cfg.steering_offset_sigma_rad = ackermann ? 0.01 : 0.0;
    cfg.scale_sigma = 0.02;
    cfg.differential_scale_sigma = ackermann ? 0.0 : 0.01;
    const int n = 40;
    const double dl = 0.02, dr = 0.023, delta = 0.2;
    auto run = [&](const Eigen::Vector3d& c, bool backwards) {
      const WheelOdometry odo =
          OffsetRobot(p, cfg, n, dl, dr, delta, c(0) * cfg.steering_offset_sigma_rad,
                      c(1) * cfg.scale_sigma, c(2) * cfg.differential_scale_sigma);
      return backwards ? odo.Integrate(n * 0.1, 0.0) : odo.Integrate(0.0, n * 0.1);
    };
    for (const bool backwards : {false, true}) {
      const auto nominal = run(Eigen::Vector3d::Zero(), backwards);
      ASSERT_TRUE(nominal.ok);
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d c = 0.5 * Eigen::Vector3d::Unit(k);
        const Vector6d actual = LogSE3(nominal.T_a_b.inverse() * run(c, backwards).T_a_b);
        const Vector6d predicted = nominal.calibration_jacobian * c;
        EXPECT_LT((actual - predicted).norm(), 0.03 * actual.norm() + 1e-9)
            << "ackermann " << ackermann << " backwards " << backwards << " offset " << k;
      }
    }
  }
}

TEST(WheelOdometry, BadInputGivesReasonsNotCrashes) {
  WheelOdometry empty(DiffParams());
  EXPECT_FALSE(empty.Integrate(0, 1).ok);
  EXPECT_FALSE(empty.CanIntegrate(0, 1));
  WheelOdometry odo = MakeConstant(DiffParams(), 10, 10, 10, 0.1);  // stamps 10 .. 11
  EncoderSample back;
  back.stamp = 10.5;
  odo.AddSample(back);  // out of order: ignored and counted
  EXPECT_EQ(odo.rejected_samples(), 1u);
  EXPECT_FALSE(odo.Integrate(9.0, 10.5).ok);
  EXPECT_FALSE(odo.Integrate(10.5, 11.5).ok);
  EXPECT_FALSE(odo.Integrate(10.0, std::nan("")).ok);
  EXPECT_FALSE(odo.Integrate(9.0, 10.5).reason.empty());
  EXPECT_TRUE(odo.CanIntegrate(10.0, 11.0));
  const auto zero = odo.Integrate(10.3, 10.3);
  ASSERT_TRUE(zero.ok);
  EXPECT_NEAR(TranslationNorm(zero.T_a_b), 0.0, 1e-15);
  EXPECT_GT(zero.covariance.determinant(), 0.0);  // floors keep it invertible
}

TEST(WheelOdometry, ReverseIntervalIsInverseAndDropBeforeKeepsBracket) {
  WheelOdometry odo = MakeConstant(DiffParams(), 18, 23, 100, 0.01);
  const auto f = odo.Integrate(10.21, 10.77);
  const auto b = odo.Integrate(10.77, 10.21);
  ASSERT_TRUE(f.ok && b.ok);
  ExpectPoseNear(f.T_a_b * b.T_a_b, Eigen::Isometry3d::Identity(), 1e-12);
  odo.DropBefore(10.215);
  EXPECT_TRUE(odo.CanIntegrate(10.215, 10.77));
  EXPECT_FALSE(odo.CanIntegrate(10.2, 10.77));
  const auto after = odo.Integrate(10.215, 10.77);
  ASSERT_TRUE(after.ok);
  ExpectPoseNear(after.T_a_b, odo.Integrate(10.215, 10.77).T_a_b, 0.0);
  EXPECT_LT(odo.size(), 100u);
}

// int64 tick extremes (a 64-bit counter from a driver): the tick difference never overflows
// (UBSan would flag it) and the odometry stays finite.
TEST(WheelOdometry, Int64TickExtremesDoNotOverflow) {
  const int64_t max = std::numeric_limits<int64_t>::max(),
                min = std::numeric_limits<int64_t>::min();
  WheelParameters p = DiffParams();
  p.counter_bits = 64;
  p.max_wheel_speed_mps = 5.0;
  WheelOdometry odo(p);
  EncoderSample a, b;
  a.stamp = 0.0;
  a.left_ticks = min;
  a.right_ticks = max;
  b.stamp = 1.0;
  b.left_ticks = max;
  b.right_ticks = min;
  odo.AddSample(a);
  odo.AddSample(b);
  const WheelOdometry::Result r = odo.Integrate(0.0, 1.0);
  ASSERT_TRUE(r.ok);
  EXPECT_TRUE(r.T_a_b.matrix().allFinite());
}

}  // namespace
}  // namespace tofslam::frontend
