// ATE / RPE with the TUM RGB-D definitions: seeded synthetic trajectories with known errors, the
// association against a literal re-implementation of associate.py, the SVD (Umeyama) alignment
// against Horn's closed-form quaternion method, and the real TUM ground truth + SLAM estimates.
#include "apps/eval/trajectory_metrics.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <tuple>

#include "sensors/geometry.h"
#include "sensors/input_error.h"
#include "sensors/io/tum_io.h"
#include "test/temp_dir.h"

namespace tofslam::eval {
namespace {

// A smooth 3D trajectory (figure-eight with height and attitude changes), `rate_hz` samples.
std::vector<StampedPose> Lissajous(double t0, double duration_s, double rate_hz) {
  std::vector<StampedPose> out;
  const int n = static_cast<int>(duration_s * rate_hz);
  for (int k = 0; k < n; ++k) {
    const double t = t0 + k / rate_hz;
    const double u = 0.4 * (t - t0);
    StampedPose p;
    p.stamp = t;
    p.pose.translation() =
        Eigen::Vector3d(2.0 * std::sin(u), 1.5 * std::sin(2 * u), 0.3 * std::cos(u));
    p.pose.linear() = (Eigen::AngleAxisd(u, Eigen::Vector3d::UnitZ()) *
                       Eigen::AngleAxisd(0.2 * std::sin(3 * u), Eigen::Vector3d::UnitX()))
                          .toRotationMatrix();
    out.push_back(p);
  }
  return out;
}

Eigen::Isometry3d SomeTransform() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(4.0, -2.0, 0.7);
  return T;
}

// associate.py taken literally: all candidate pairs with |dt| < max_dt as (|dt|, t_gt, t_est)
// tuples, sorted, then taken greedily when both stamps are still free.
std::vector<std::pair<size_t, size_t>> BruteForceAssociate(const std::vector<StampedPose>& gt,
                                                           const std::vector<StampedPose>& est,
                                                           double max_dt) {
  std::vector<std::tuple<double, double, double, size_t, size_t>> candidates;
  for (size_t g = 0; g < gt.size(); ++g) {
    for (size_t e = 0; e < est.size(); ++e) {
      const double d = std::abs(gt[g].stamp - (est[e].stamp + 0.0));
      if (d < max_dt) candidates.emplace_back(d, gt[g].stamp, est[e].stamp, g, e);
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<bool> gu(gt.size()), eu(est.size());
  std::vector<std::pair<size_t, size_t>> m;
  for (const auto& [d, tg, te, g, e] : candidates) {
    if (gu[g] || eu[e]) continue;
    gu[g] = eu[e] = true;
    m.emplace_back(g, e);
  }
  std::sort(m.begin(), m.end());
  return m;
}

// Horn (1987), "Closed-form solution of absolute orientation using unit quaternions": the rotation
// is the eigenvector of the largest eigenvalue of the symmetric 4x4 matrix N built from
// S = sum m_c d_c^T. Independent of the SVD route used by AlignUmeyama.
Eigen::Isometry3d HornQuaternion(const std::vector<Eigen::Vector3d>& model,
                                 const std::vector<Eigen::Vector3d>& data) {
  Eigen::Vector3d mm = Eigen::Vector3d::Zero(), md = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < model.size(); ++k) mm += model[k], md += data[k];
  mm /= double(model.size());
  md /= double(model.size());
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (size_t k = 0; k < model.size(); ++k) S += (model[k] - mm) * (data[k] - md).transpose();
  const double xx = S(0, 0), xy = S(0, 1), xz = S(0, 2), yx = S(1, 0), yy = S(1, 1), yz = S(1, 2),
               zx = S(2, 0), zy = S(2, 1), zz = S(2, 2);
  Eigen::Matrix4d N;
  N << xx + yy + zz, yz - zy, zx - xz, xy - yx,  //
      yz - zy, xx - yy - zz, xy + yx, zx + xz,   //
      zx - xz, xy + yx, -xx + yy - zz, yz + zy,  //
      xy - yx, zx + xz, yz + zy, -xx - yy + zz;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(N);
  const Eigen::Vector4d q = es.eigenvectors().col(3);  // eigenvalues ascending
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized().toRotationMatrix();
  T.translation() = md - T.linear() * mm;
  return T;
}

double RmseAfter(const Eigen::Isometry3d& T, const std::vector<Eigen::Vector3d>& model,
                 const std::vector<Eigen::Vector3d>& data) {
  double s = 0.0;
  for (size_t k = 0; k < model.size(); ++k) s += (data[k] - T * model[k]).squaredNorm();
  return std::sqrt(s / double(model.size()));
}

TEST(TrajectoryMetrics, RigidlyMovedGroundTruthHasZeroError) {
  const auto gt = Lissajous(100.0, 60.0, 100.0);
  const Eigen::Isometry3d T_est_gt = SomeTransform();
  std::vector<StampedPose> est;
  for (size_t k = 0; k < gt.size(); k += 3) est.push_back({gt[k].stamp, T_est_gt * gt[k].pose});
  const TrajectoryErrors r = EvaluateTrajectory(gt, est, {});
  EXPECT_EQ(r.pairs, est.size());
  EXPECT_LT(r.ate_rmse_m, 1e-9);
  EXPECT_LT(r.ate_max_m, 1e-9);
  EXPECT_LT(r.rpe_trans_rmse_m, 1e-9);
  EXPECT_LT(r.rpe_rot_rmse_deg, 1e-6);
  EXPECT_LT(r.rpe_trans_m_per_m, 1e-9);
  EXPECT_GT(r.rpe_pairs, est.size() / 2);
  EXPECT_LT((r.T_gt_est.matrix() - T_est_gt.inverse().matrix()).norm(), 1e-9);
  EXPECT_DOUBLE_EQ(r.scale, 1.0);
}

TEST(TrajectoryMetrics, IsotropicNoiseGivesSigmaTimesSqrt3) {
  std::mt19937 rng(11);
  const double sigma = 0.02;
  std::normal_distribution<double> noise(0.0, sigma);
  const auto gt = Lissajous(0.0, 100.0, 50.0);  // 5000 poses
  std::vector<StampedPose> est;
  for (const StampedPose& p : gt) {
    StampedPose e = p;
    e.stamp += 0.004;  // a stamp offset inside max_dt
    e.pose.translation() += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    est.push_back({e.stamp, SomeTransform() * e.pose});
  }
  const TrajectoryErrors r = EvaluateTrajectory(gt, est, {});
  EXPECT_EQ(r.pairs, gt.size());
  // E[||n||^2] = 3 sigma^2; the alignment absorbs 6 of 3N degrees of freedom (0.04 %).
  EXPECT_NEAR(r.ate_rmse_m, sigma * std::sqrt(3.0), 0.03 * sigma * std::sqrt(3.0));
  // The mean of a chi(3) distribution: sigma * 2 sqrt(2/pi).
  EXPECT_NEAR(r.ate_mean_m, sigma * 2.0 * std::sqrt(2.0 / M_PI), 0.03 * sigma);
  EXPECT_GT(r.ate_max_m, r.ate_rmse_m);
  EXPECT_LT(r.ate_median_m, r.ate_rmse_m);
}

TEST(TrajectoryMetrics, Sim3RecoversAKnownScale) {
  const auto gt = Lissajous(0.0, 40.0, 30.0);
  const double s_est_gt = 0.37;  // a monocular estimate 0.37 times the true size
  const Eigen::Isometry3d T = SomeTransform();
  std::vector<StampedPose> est;
  for (const StampedPose& p : gt) {
    Eigen::Isometry3d e = T * p.pose;
    e.translation() *= s_est_gt;
    est.push_back({p.stamp, e});
  }
  TrajectoryErrorOptions o;
  o.sim3 = true;
  const TrajectoryErrors r = EvaluateTrajectory(gt, est, o);
  EXPECT_NEAR(r.scale, 1.0 / s_est_gt, 1e-9);
  EXPECT_LT(r.ate_rmse_m, 1e-9);
  EXPECT_LT(r.rpe_trans_rmse_m, 1e-9);  // RPE uses the scaled, aligned estimate
  EXPECT_EQ(r.aligned_estimate.size(), r.pairs);
  EXPECT_LT((r.aligned_estimate[5].pose.translation() - gt[5].pose.translation()).norm(), 1e-9);
  const TrajectoryErrors se3 = EvaluateTrajectory(gt, est, {});
  EXPECT_GT(se3.ate_rmse_m, 0.3);  // without the scale the error is large
  EXPECT_DOUBLE_EQ(se3.scale, 1.0);
}

// A straight drive along x at 0.5 m/s; the estimate has a known drift per metre.
std::vector<StampedPose> StraightLine(double speed_mps, double duration_s, double rate_hz) {
  std::vector<StampedPose> out;
  for (int k = 0; k < int(duration_s * rate_hz); ++k) {
    StampedPose p;
    p.stamp = 10.0 + k / rate_hz;
    p.pose.translation() = Eigen::Vector3d(speed_mps * k / rate_hz, 0.0, 0.0);
    out.push_back(p);
  }
  return out;
}

TEST(TrajectoryMetrics, RpeOfAConstantScaleDriftIsThatRatePerMetre) {
  const auto gt = StraightLine(0.5, 60.0, 20.0);
  const double drift = 0.03;  // the estimate travels 3 % too far
  std::vector<StampedPose> est;
  for (const StampedPose& p : gt) {
    StampedPose e = p;
    e.pose.translation() *= 1.0 + drift;
    est.push_back(e);
  }
  const TrajectoryErrors r = EvaluateTrajectory(gt, est, {});
  EXPECT_NEAR(r.rpe_trans_m_per_m, drift, 1e-9);
  EXPECT_NEAR(r.rpe_rot_deg_per_m, 0.0, 1e-9);
  EXPECT_NEAR(r.rpe_trans_rmse_m, drift * 0.5, 1e-9);  // 1 s at 0.5 m/s
  EXPECT_NEAR(r.gt_length_m, 0.5 * (gt.size() - 1) / 20.0, 1e-9);
  EXPECT_GT(r.rpe_segments, gt.size() / 2);
}

TEST(TrajectoryMetrics, RpeOfAConstantHeadingDriftIsThatRatePerMetre) {
  const auto gt = StraightLine(0.5, 60.0, 20.0);
  const double deg_per_m = 0.8;
  std::vector<StampedPose> est;
  for (const StampedPose& p : gt) {
    StampedPose e = p;
    const double travelled_m = p.pose.translation().x();
    e.pose.linear() =
        Eigen::AngleAxisd(deg_per_m * travelled_m * M_PI / 180.0, Eigen::Vector3d::UnitZ())
            .toRotationMatrix();
    est.push_back(e);
  }
  TrajectoryErrorOptions o;
  o.rpe_delta_m = 2.0;
  const TrajectoryErrors r = EvaluateTrajectory(gt, est, o);
  EXPECT_NEAR(r.rpe_rot_deg_per_m, deg_per_m, 1e-7);
  EXPECT_NEAR(r.rpe_rot_rmse_deg, deg_per_m * 0.5, 1e-7);
}

TEST(TrajectoryMetrics, AssociationIsGreedyByTimeDifferenceLikeAssociatePy) {
  auto at = [](std::vector<double> stamps) {
    std::vector<StampedPose> v;
    for (double s : stamps) v.push_back({s, Eigen::Isometry3d::Identity()});
    return v;
  };
  // One gt stamp, two estimates: only the closer one is matched.
  EXPECT_EQ(AssociateByStamp(at({1.0}), at({1.001, 1.005}), 0.02),
            (std::vector<std::pair<size_t, size_t>>{{0, 0}}));
  // |dt| == max_dt is not a match (associate.py uses <); 2^-6 is exact in binary.
  EXPECT_TRUE(AssociateByStamp(at({1.0}), at({1.0 + 0.015625}), 0.015625).empty());
  // Greedy, not per-estimate nearest: e0 = 0.009's nearest gt is 0.010, but gt 0.010 is taken by
  // e1 = 0.0101 first (|dt| 0.0001 < 0.001), so e0 falls back to gt 0.0 (|dt| 0.009).
  EXPECT_EQ(AssociateByStamp(at({0.0, 0.010}), at({0.009, 0.0101}), 0.02),
            (std::vector<std::pair<size_t, size_t>>{{0, 0}, {1, 1}}));

  // Random jittered streams at different rates, with gaps: the same pairs as the literal version.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.012, 0.012), gap(0.0, 1.0);
  std::vector<StampedPose> gt, est;
  for (int k = 0; k < 900; ++k) gt.push_back({1.3e9 + k * 0.01 + 0.003 * (k % 3), {}});
  for (int k = 0; k < 300; ++k) {
    if (gap(rng) < 0.1) continue;
    est.push_back({1.3e9 + k * 0.03 + jitter(rng), {}});
  }
  for (double max_dt : {0.02, 0.005, 0.001}) {
    const auto fast = AssociateByStamp(gt, est, max_dt);
    EXPECT_EQ(fast, BruteForceAssociate(gt, est, max_dt)) << "max_dt " << max_dt;
    EXPECT_FALSE(fast.empty());
  }
}

TEST(TrajectoryMetrics, TooFewPairsGivesNaNNotACrash) {
  const auto gt = Lissajous(0.0, 10.0, 30.0);
  for (const auto& est :
       {std::vector<StampedPose>{}, std::vector<StampedPose>(gt.begin(), gt.begin() + 2),
        Lissajous(1000.0, 10.0, 30.0)}) {
    const TrajectoryErrors r = EvaluateTrajectory(gt, est, {});
    EXPECT_EQ(r.pairs, 0u);
    EXPECT_TRUE(std::isnan(r.ate_rmse_m));
    EXPECT_TRUE(std::isnan(r.rpe_trans_m_per_m));
    EXPECT_NE(r.Summary().find("ate_rmse_m nan\n"), std::string::npos);
  }
  EXPECT_EQ(EvaluateTrajectory({}, {}, {}).pairs, 0u);
  // Three identical positions: SE(3) works (zero error), Sim(3) has no scale to find.
  std::vector<StampedPose> still(3);
  for (int k = 0; k < 3; ++k) still[k].stamp = k;
  EXPECT_EQ(EvaluateTrajectory(still, still, {}).pairs, 3u);
  TrajectoryErrorOptions o;
  o.sim3 = true;
  EXPECT_EQ(EvaluateTrajectory(still, still, o).pairs, 0u);
  o.max_dt_s = -1.0;
  EXPECT_FALSE(o.Validate().empty());
}

TEST(TrajectoryMetrics, EvaluationReaderKeepsTheLastOfEqualStampsLikeTum) {
  const std::string path = testing::MakeTempDir("eval-reader") + "/equal_stamps.tum";
  {
    std::ofstream f(path);
    f << "# comment\n2.0 2 0 0 0 0 0 1\n1.0 1 0 0 0 0 0 1\n2.0 3 0 0 0 0 0 1\n3.0 4 0 0 0 0 0 1\n";
  }
  size_t dup = 0;
  const auto poses = ReadTumFileForEvaluation(path, &dup);
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_EQ(dup, 1u);
  EXPECT_DOUBLE_EQ(poses[0].stamp, 1.0);
  EXPECT_DOUBLE_EQ(poses[1].pose.translation().x(), 3.0);  // the later of the two 2.0 lines
  {
    std::ofstream f(path);
    f << "1.0 1 0 0 0 0 0 1\n2.0 x 0 0 0 0 0 1\n";
  }
  try {
    ReadTumFileForEvaluation(path);
    ADD_FAILURE() << "no error for a bad field";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(std::string(e.what()).find(path + ":2: "), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(TrajectoryMetrics, SummaryHasOneLinePerMetric) {
  const auto gt = Lissajous(0.0, 10.0, 30.0);
  const std::string s = EvaluateTrajectory(gt, gt, {}).Summary();
  for (const char* key : {"pairs 300\n", "ate_rmse_m ", "ate_mean_m ", "ate_median_m ",
                          "ate_max_m ", "rpe_trans_rmse_m ", "rpe_rot_rmse_deg ",
                          "rpe_trans_m_per_m ", "rpe_rot_deg_per_m ", "gt_length_m "}) {
    EXPECT_NE(s.find(key), std::string::npos) << key << " in\n" << s;
  }
}

// ---- real data: TUM RGB-D ground truth and real SLAM estimates ----

struct TumCase {
  const char* gt;
  const char* est;
  bool sim3;
  // ATE RMSE printed by a separate numpy implementation of TUM's evaluate_ate.py definition
  // (associate.py matching, offset 0, max_difference 0.02, SVD alignment; Umeyama's scale for
  // Sim(3)) on the same files, to 9 decimals.
  double reference_ate_m;
};

void PrintTo(const TumCase& c, std::ostream* os) { *os << c.est << (c.sim3 ? " sim3" : " se3"); }

class TumData : public ::testing::TestWithParam<TumCase> {};

TEST_P(TumData, AteMatchesTheReferenceAndHornsMethod) {
  const std::string dir = std::string(TOFSLAM_SHARED_DATA) + "/tum_rgbd_trajectories_evo/";
  const TumCase c = GetParam();
  if (!std::filesystem::exists(dir + c.gt) || !std::filesystem::exists(dir + c.est)) {
    GTEST_SKIP() << "no TUM trajectories in " << dir;
  }
  // ReadTumFileForEvaluation: fr2_desk_groundtruth.txt repeats stamp 1311868229.5760 (lines
  // 10862-10863), which the strict ReadTumFile rejects and TUM's dict-based reader resolves to
  // the later line.
  const auto gt = ReadTumFileForEvaluation(dir + c.gt);
  const auto est = ReadTumFileForEvaluation(dir + c.est);
  TrajectoryErrorOptions o;
  o.sim3 = c.sim3;
  const TrajectoryErrors r = EvaluateTrajectory(gt, est, o);
  EXPECT_NEAR(r.ate_rmse_m, c.reference_ate_m, 1e-6) << c.est;
  EXPECT_GT(r.pairs, est.size() * 3 / 4);

  // The association equals the literal associate.py (brute force over all stamp pairs).
  const auto matches = AssociateByStamp(gt, est, o.max_dt_s);
  ASSERT_EQ(matches, BruteForceAssociate(gt, est, o.max_dt_s));
  ASSERT_EQ(matches.size(), r.pairs);

  if (!c.sim3) {
    // Horn's quaternion solution reaches the same minimum within 1e-6 m.
    std::vector<Eigen::Vector3d> m, d;
    for (const auto& [g, e] : matches) {
      m.push_back(est[e].pose.translation());
      d.push_back(gt[g].pose.translation());
    }
    const Eigen::Isometry3d T_horn = HornQuaternion(m, d);
    EXPECT_NEAR(RmseAfter(T_horn, m, d), r.ate_rmse_m, 1e-6);
    EXPECT_LT((T_horn.matrix() - r.T_gt_est.matrix()).norm(), 1e-6);
  }

  // Moving the estimate rigidly changes no metric (all are alignment-invariant for SE(3)).
  std::vector<StampedPose> moved = est;
  for (StampedPose& p : moved) p.pose = SomeTransform() * p.pose;
  const TrajectoryErrors r2 = EvaluateTrajectory(gt, moved, o);
  EXPECT_NEAR(r2.ate_rmse_m, r.ate_rmse_m, 1e-9);
  EXPECT_NEAR(r2.rpe_trans_rmse_m, r.rpe_trans_rmse_m, 1e-9);
  EXPECT_NEAR(r2.rpe_rot_rmse_deg, r.rpe_rot_rmse_deg, 1e-7);
  EXPECT_NEAR(r2.rpe_trans_m_per_m, r.rpe_trans_m_per_m, 1e-9);
  std::cout << c.est << (c.sim3 ? " (sim3)" : " (se3)") << ":\n" << r.Summary();
}

INSTANTIATE_TEST_SUITE_P(
    Files, TumData,
    ::testing::Values(TumCase{"freiburg1_xyz-groundtruth.txt", "freiburg1_xyz-rgbdslam.txt", false,
                              0.013473468},
                      TumCase{"fr2_desk_groundtruth.txt", "fr2_desk_ORB.txt", false, 0.008143967},
                      TumCase{"fr2_desk_groundtruth.txt", "fr2_desk_ORB.txt", true, 0.006185673}),
    // Readable test names: the estimate file without its extension, and the alignment.
    [](const ::testing::TestParamInfo<TumCase>& info) {
      std::string name = info.param.est;
      name = name.substr(0, name.rfind('.'));
      for (char& ch : name)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return name + (info.param.sim3 ? "_sim3" : "_se3");
    });

}  // namespace
}  // namespace tofslam::eval
