// IcpRegistration on synthetic 64x48 ToF pairs with known relative pose, on degenerate and
// well-constrained geometry, and on bad input.
#include "frontend/icp_registration.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "frontend/depth_to_cloud.h"
#include "test/frontend/icp_synthetic_scene.h"

namespace tofslam::frontend {
namespace {

using testing::Box;
using testing::SyntheticScene;

struct Pair {
  PointCloud source, target;
  Eigen::Isometry3d T_target_source;
};

Pair MakePair(const SyntheticScene& scene, const Eigen::Isometry3d& T_world_target,
              const Eigen::Isometry3d& T_target_source, uint32_t seed,
              const testing::ToFNoise& noise = {}) {
  const TofParameters tof = testing::SyntheticTof64x48();
  Pair p;
  p.T_target_source = T_target_source;
  p.target = DepthToCloud(testing::RenderDepth(scene, tof, T_world_target, noise, seed), tof, {});
  p.source = DepthToCloud(
      testing::RenderDepth(scene, tof, T_world_target * T_target_source, noise, seed + 1000), tof,
      {});
  return p;
}

void ExpectNear(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double t_m, double r_rad) {
  const Eigen::Isometry3d d = a.inverse() * b;
  EXPECT_LT(TranslationNorm(d), t_m);
  EXPECT_LT(RotationAngle(d), r_rad);
}

IcpTarget Prepare(const IcpRegistration& reg, const PointCloud& target) {
  return reg.PrepareTarget(target, testing::SyntheticTof64x48().intrinsics);
}

TEST(IcpRegistration, CorridorPairsConvergeWithBothAssociations) {
  for (IcpAssociation assoc : {IcpAssociation::kProjective, IcpAssociation::kKdTree}) {
    IcpConfig cfg;
    cfg.association = assoc;
    const IcpRegistration reg(cfg);
    std::mt19937 rng(42);
    for (uint32_t seed = 1; seed <= 8; ++seed) {
      const Eigen::Isometry3d offset = testing::RandomOffset(rng, 0.10, 5.0 * M_PI / 180.0);
      const Pair p =
          MakePair(testing::MakeCorridor(seed), testing::CorridorCameraPose(seed), offset, seed);
      const IcpResult r =
          reg.Align(p.source, Prepare(reg, p.target), Eigen::Isometry3d::Identity());
      SCOPED_TRACE("seed " + std::to_string(seed) + " " + ToString(assoc) + ": " + r.reason);
      EXPECT_TRUE(r.converged);
      EXPECT_EQ(r.association, ToString(assoc));
      ExpectNear(r.T_target_source, p.T_target_source, 0.02, 1.0 * M_PI / 180.0);
      EXPECT_GT(r.num_inliers, 100);
      EXPECT_LT(r.rmse_m, 0.03);
      EXPECT_TRUE(r.information.allFinite());
    }
  }
}

// A ToF frame whose right half returns little light (amplitude 100 instead of 2000): its range
// noise follows DepthToCloudConfig's amplitude model (20 mm there, 2 mm in the bright half).
DepthFrame RenderWithAmplitudeNoise(const SyntheticScene& scene,
                                    const Eigen::Isometry3d& T_world_cam,
                                    const DepthToCloudConfig& model, uint32_t seed) {
  const TofParameters tof = testing::SyntheticTof64x48();
  DepthFrame f = testing::RenderDepth(scene, tof, T_world_cam, {0.0, 0.0, 0.0}, seed);
  f.amplitude = ImageU16(64, 48);
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u) {
      const double amplitude = u < 32 ? 2000.0 : 100.0;
      f.amplitude.at(u, v) = static_cast<uint16_t>(amplitude);
      const double sigma =
          model.noise_sigma_at_ref_m *
          std::pow(model.noise_ref_amplitude / amplitude, model.noise_amplitude_exponent);
      if (f.depth.at(u, v) > 0)
        f.depth.at(u, v) =
            static_cast<uint16_t>(std::lround(f.depth.at(u, v) + 1000.0 * sigma * N(rng)));
    }
  return f;
}

// Range noise from the amplitude, and ICP weighing its pairs by it: with the weights the noisy
// half no longer drags the estimate (RMS error over 12 noisy pairs clearly lower than unweighted).
TEST(IcpRegistration, AmplitudeNoiseModelWeighsThePairs) {
  DepthToCloudConfig model;
  model.noise_sigma_at_ref_m = 0.0035;
  model.noise_ref_amplitude = 1000.0;
  model.noise_amplitude_exponent = 0.75;
  const TofParameters tof = testing::SyntheticTof64x48();
  const SyntheticScene scene = testing::MakeCorridor(3);
  const Eigen::Isometry3d T_w_t = testing::CorridorCameraPose(3);
  {
    const PointCloud c = DepthToCloud(RenderWithAmplitudeNoise(scene, T_w_t, model, 1), tof, model);
    ASSERT_TRUE(c.has_range_sigma());
    for (size_t i = 0; i < c.size(); ++i) {
      const double expected = (c.pixel_index[i] % 64) < 32 ? 0.0035 * std::pow(0.5, 0.75)
                                                           : 0.0035 * std::pow(10.0, 0.75);
      ASSERT_NEAR(c.range_sigma_m[i], expected, 1e-6);
    }
    DepthToCloudConfig decimated = model;
    decimated.decimation = 2;
    const PointCloud d =
        DepthToCloud(RenderWithAmplitudeNoise(scene, T_w_t, model, 1), tof, decimated);
    ASSERT_TRUE(d.has_range_sigma());
    EXPECT_NEAR(d.range_sigma_m.front(), 0.0035 * std::pow(0.5, 0.75) / 2.0, 1e-4);  // 4 pixels
    DepthToCloudConfig none = model;
    none.noise_sigma_at_ref_m = 0.0;
    EXPECT_FALSE(DepthToCloud(RenderWithAmplitudeNoise(scene, T_w_t, model, 1), tof, none)
                     .has_range_sigma());
  }
  IcpConfig weighted, plain;
  plain.weight_by_range_noise = false;
  double sq_weighted = 0, sq_plain = 0;
  std::mt19937 rng(7);
  const int pairs = 12;
  for (int k = 0; k < pairs; ++k) {
    const Eigen::Isometry3d offset = testing::RandomOffset(rng, 0.03, 1.0 * M_PI / 180.0);
    const PointCloud target =
        DepthToCloud(RenderWithAmplitudeNoise(scene, T_w_t, model, 10 + k), tof, model);
    const PointCloud source =
        DepthToCloud(RenderWithAmplitudeNoise(scene, T_w_t * offset, model, 50 + k), tof, model);
    for (const IcpConfig* cfg : {&weighted, &plain}) {
      const IcpRegistration reg(*cfg);
      const IcpResult r = reg.Align(source, Prepare(reg, target), Eigen::Isometry3d::Identity());
      ASSERT_TRUE(r.converged) << r.reason;
      const Vector6d e = LogSE3(r.T_target_source.inverse() * offset);
      (cfg == &weighted ? sq_weighted : sq_plain) += e.head<3>().squaredNorm();
    }
  }
  const double rms_weighted = std::sqrt(sq_weighted / pairs),
               rms_plain = std::sqrt(sq_plain / pairs);
  std::printf("translation RMS error: weighted %.2f mm, unweighted %.2f mm\n", rms_weighted * 1000,
              rms_plain * 1000);
  EXPECT_LT(rms_weighted, 0.9 * rms_plain);
}

// Eqs. (7)-(13): when the source is an exactly moved copy of the target, the closed-form SVD
// step recovers the motion.
TEST(IcpRegistration, PointToPointSvdRecoversExactCopy) {
  IcpConfig cfg;
  cfg.method = IcpMethod::kPointToPointSvd;
  cfg.association = IcpAssociation::kKdTree;
  cfg.select_points = false;
  const IcpRegistration reg(cfg);
  const Pair p = MakePair(testing::MakeCorridor(3), testing::CorridorCameraPose(3),
                          Eigen::Isometry3d::Identity(), 3);
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
  offset.translation() << 0.004, -0.003, 0.002;
  offset.linear() =
      Eigen::AngleAxisd(0.004, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
  PointCloud source = p.target;
  for (auto& q : source.points) q = (offset.inverse() * q.cast<double>()).cast<float>();
  const IcpResult r = reg.Align(source, p.target, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(r.converged) << r.reason;
  EXPECT_GT(r.iterations, 1);
  ExpectNear(r.T_target_source, offset, 0.001, 0.001);
  EXPECT_LT(r.rmse_m, 0.002);
}

// Camera straight in front of an (infinite for the camera) flat wall: motion along the wall and
// rotation about its normal are unobservable.
TEST(IcpRegistration, FlatWallExposesInPlaneTranslation) {
  SyntheticScene wall;
  wall.boxes.push_back(
      {{-50, -50, 2.0}, {50, 50, 2.2}});  // plane z = 2 in the world = camera frame
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
  offset.translation() << 0.0, 0.0, 0.03;
  const Pair p = MakePair(wall, Eigen::Isometry3d::Identity(), offset, 5);
  const IcpRegistration reg{IcpConfig()};
  const IcpResult r = reg.Align(p.source, Prepare(reg, p.target), Eigen::Isometry3d::Identity());
  ASSERT_TRUE(r.converged) << r.reason;
  EXPECT_NEAR(r.T_target_source.translation().z(), 0.03, 0.005);  // the observable direction
  ASSERT_GE(r.degenerate_directions.size(), 3u);
  // x and y translation lie (almost) entirely in the degenerate subspace ...
  // Orthonormal basis of the degenerate subspace (Gram-Schmidt).
  std::vector<Vector6d> basis;
  for (Vector6d d : r.degenerate_directions) {
    for (const auto& q : basis) d -= q.dot(d) * q;
    if (d.norm() > 1e-6) basis.push_back(d.normalized());
  }
  auto in_subspace = [&](const Vector6d& e) {
    double s2 = 0;
    for (const auto& q : basis) s2 += q.dot(e) * q.dot(e);
    return std::sqrt(s2);
  };
  for (int axis : {0, 1, 5}) {
    Vector6d e = Vector6d::Zero();
    e(axis) = 1;
    EXPECT_GT(in_subspace(e), 0.95) << "axis " << axis;
  }
  // ... and z translation does not.
  Vector6d ez = Vector6d::Zero();
  ez(2) = 1;
  EXPECT_LT(in_subspace(ez), 0.1);
  // The information says the same: x translation carries far less than z translation.
  EXPECT_LT(r.information(0, 0), 1e-2 * r.information(2, 2));
  EXPECT_LT(r.information(1, 1), 1e-2 * r.information(2, 2));
}

// A corridor view whose motion along the corridor is pinned only weakly (normalized eigenvalue
// below solve_eigenvalue_threshold): without the guess's covariance ICP leaves that direction at
// the guess, which is right for a wheel guess along a wall; told that the guess may be 3 cm off
// per axis, it solves the direction the data still pins, and ends near the truth. A flat wall's
// in-plane directions stay at the guess either way: no data pins them.
TEST(IcpRegistration, GuessCovarianceLetsTheDataSolveWeakDirections) {
  const Eigen::Matrix<double, 6, 6> cov = testing::RandomOffsetCovariance(0.10, 5.0 * M_PI / 180.0);
  const IcpRegistration reg{IcpConfig()};
  int weak = 0;
  for (uint32_t seed = 200; seed < 500 && weak < 3; ++seed) {
    std::mt19937 rng(seed);
    const Eigen::Isometry3d offset = testing::RandomOffset(rng, 0.10, 5.0 * M_PI / 180.0);
    const Pair p =
        MakePair(testing::MakeCorridor(seed), testing::CorridorCameraPose(seed), offset, seed);
    const IcpTarget target = Prepare(reg, p.target);
    const IcpResult held = reg.Align(p.source, target, Eigen::Isometry3d::Identity());
    if (!held.converged || held.hessian_eigenvalues(0) > IcpConfig().solve_eigenvalue_threshold ||
        held.hessian_eigenvalues(0) < 1e-4)
      continue;
    // The guess's offset along the weakest direction, where the held estimate stays.
    const Vector6d e_held = LogSE3(held.T_target_source.inverse() * offset);
    if (e_held.head<3>().norm() < 0.02) continue;  // the offset happened to miss that direction
    ++weak;
    SCOPED_TRACE("corridor seed " + std::to_string(seed));
    const IcpResult solved = reg.Align(p.source, target, Eigen::Isometry3d::Identity(), cov);
    ASSERT_TRUE(solved.converged) << solved.reason;
    const Vector6d e = LogSE3(solved.T_target_source.inverse() * offset);
    std::printf(
        "seed %u: min eigenvalue %.4f, held error %.1f mm, with the guess covariance %.1f mm\n",
        seed, held.hessian_eigenvalues(0), e_held.head<3>().norm() * 1000,
        e.head<3>().norm() * 1000);
    EXPECT_LT(e.head<3>().norm(), 0.5 * e_held.head<3>().norm());
    EXPECT_LT(e.head<3>().norm(), 0.015);
  }
  EXPECT_EQ(weak, 3) << "not enough weakly constrained corridor views among the seeds";

  SyntheticScene wall;
  wall.boxes.push_back({{-50, -50, 2.0}, {50, 50, 2.2}});
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
  offset.translation() << 0.04, 0.0, 0.03;
  const Pair p = MakePair(wall, Eigen::Isometry3d::Identity(), offset, 5);
  const IcpTarget wall_target = Prepare(reg, p.target);
  const IcpResult r = reg.Align(p.source, wall_target, Eigen::Isometry3d::Identity(), cov);
  const IcpResult r_held = reg.Align(p.source, wall_target, Eigen::Isometry3d::Identity());
  ASSERT_TRUE(r.converged && r_held.converged) << r.reason << " / " << r_held.reason;
  EXPECT_NEAR(r.T_target_source.translation().z(), 0.03, 0.005);
  // x stays near the guess (0), not the 40 mm offset, and is still reported as unobservable. Noise
  // in the normals alone gives the in-plane directions eigenvalues of about 1e-3, so with the
  // covariance noise may move the pose along the wall, but by less than the guess's uncertainty.
  EXPECT_NEAR(r.T_target_source.translation().x(), 0.0, 0.01);
  EXPECT_NEAR(r.T_target_source.translation().y(), 0.0, 0.01);
  EXPECT_GE(r.degenerate_directions.size(), 3u);
  EXPECT_NEAR(r_held.T_target_source.translation().x(), 0.0, 0.001);
  // Counting only structural constraints along weak directions, the wall's in-plane motion has
  // no data at all: it stays at the guess exactly as without the covariance.
  IcpConfig structural;
  structural.weak_direction_min_component = 0.15;
  const IcpRegistration reg_s(structural);
  const IcpResult r_s = reg_s.Align(p.source, wall_target, Eigen::Isometry3d::Identity(), cov);
  ASSERT_TRUE(r_s.converged) << r_s.reason;
  EXPECT_LT((r_s.T_target_source.translation() - r_held.T_target_source.translation()).norm(),
            2e-4);
}

// Three orthogonal planes (looking into a box corner): every direction is constrained.
TEST(IcpRegistration, BoxCornerIsFullyObservable) {
  SyntheticScene corner;
  corner.boxes.push_back({{-5, -5, 2.5}, {5, 5, 2.7}});  // back wall
  corner.boxes.push_back({{0.3, -5, -5}, {0.5, 5, 5}});  // right wall
  corner.boxes.push_back({{-5, 0.3, -5}, {5, 0.5, 5}});  // floor (y down)
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  T_world_cam.linear() = (Eigen::AngleAxisd(0.25, Eigen::Vector3d::UnitY()) *
                          Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitX()))
                             .toRotationMatrix();
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
  offset.translation() << 0.03, -0.02, 0.02;
  offset.linear() =
      Eigen::AngleAxisd(0.03, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Pair p = MakePair(corner, T_world_cam, offset, 6);
  const IcpRegistration reg{IcpConfig()};
  const IcpResult r = reg.Align(p.source, Prepare(reg, p.target), Eigen::Isometry3d::Identity());
  ASSERT_TRUE(r.converged) << r.reason;
  EXPECT_TRUE(r.degenerate_directions.empty());
  EXPECT_GT(r.hessian_eigenvalues.minCoeff(), IcpConfig().degenerate_eigenvalue_threshold);
  ExpectNear(r.T_target_source, offset, 0.01, 0.5 * M_PI / 180.0);
  EXPECT_EQ(r.information.llt().info(), Eigen::Success);  // positive definite
}

// Points selected ahead (slam_offline --threads 2 does it on a worker) give the same registration
// as the selection inside Align; an index outside the source is refused.
TEST(IcpRegistration, SelectionComputedAheadGivesTheSameResult) {
  const IcpRegistration reg{IcpConfig()};
  std::mt19937 rng(3);
  const Pair p = MakePair(testing::MakeCorridor(3), testing::CorridorCameraPose(3),
                          testing::RandomOffset(rng, 0.08, 4.0 * M_PI / 180.0), 3);
  const IcpTarget target = Prepare(reg, p.target);
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const std::vector<int> selected = reg.SelectSource(p.source);
  const IcpResult inside = reg.Align(p.source, target, I);
  const IcpResult ahead = reg.Align(p.source, selected, target, I);
  ASSERT_TRUE(inside.converged) << inside.reason;
  EXPECT_EQ(ahead.num_selected, static_cast<int>(selected.size()));
  EXPECT_EQ(ahead.iterations, inside.iterations);
  EXPECT_EQ(ahead.num_inliers, inside.num_inliers);
  EXPECT_TRUE(ahead.T_target_source.matrix() == inside.T_target_source.matrix());
  std::vector<int> bad = selected;
  bad.back() = static_cast<int>(p.source.size());
  const IcpResult refused = reg.Align(p.source, bad, target, I);
  EXPECT_FALSE(refused.converged);
  EXPECT_NE(refused.reason.find("not in the source"), std::string::npos) << refused.reason;
}

TEST(IcpRegistration, BadInputFailsWithReason) {
  const IcpRegistration reg{IcpConfig()};
  const Pair p = MakePair(testing::MakeCorridor(2), testing::CorridorCameraPose(2),
                          Eigen::Isometry3d::Identity(), 2);
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  auto expect_fail = [](const IcpResult& r, const std::string& what) {
    EXPECT_FALSE(r.converged) << what;
    EXPECT_FALSE(r.reason.empty()) << what;
    EXPECT_TRUE(r.T_target_source.matrix().allFinite()) << what;
  };
  expect_fail(reg.Align(PointCloud(), p.target, I), "empty source");
  expect_fail(reg.Align(p.source, PointCloud(), I), "empty target");
  // All-invalid depth gives an empty cloud.
  DepthFrame zeros;
  zeros.depth = ImageU16(64, 48, 0);
  const PointCloud none = DepthToCloud(zeros, testing::SyntheticTof64x48(), {});
  expect_fail(reg.Align(none, p.target, I), "all-invalid depth");
  // NaN points: all NaN fails; a few NaN are ignored.
  PointCloud nan_cloud = p.source;
  for (auto& q : nan_cloud.points) q.x() = std::numeric_limits<float>::quiet_NaN();
  expect_fail(reg.Align(nan_cloud, p.target, I), "all NaN");
  PointCloud some_nan = p.source;
  for (size_t i = 0; i < some_nan.size(); i += 7)
    some_nan.points[i].z() = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 3; i < some_nan.size(); i += 11)
    some_nan.normals[i].y() = std::numeric_limits<float>::infinity();
  const IcpResult ok = reg.Align(some_nan, p.target, I);
  EXPECT_TRUE(ok.converged) << ok.reason;
  ExpectNear(ok.T_target_source, I, 0.02, 0.02);
  PointCloud nan_target = p.target;
  for (size_t i = 0; i < nan_target.size(); i += 5)
    nan_target.points[i].y() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(reg.Align(p.source, nan_target, I).converged);
  // A guess 5 m off, with both associations.
  Eigen::Isometry3d far = I;
  far.translation() << 5.0, 0.0, 0.0;
  expect_fail(reg.Align(p.source, p.target, far), "5 m off (kd-tree)");
  expect_fail(reg.Align(p.source, Prepare(reg, p.target), far), "5 m off (projective)");
  Eigen::Isometry3d nan_guess = I;
  nan_guess.translation().x() = std::numeric_limits<double>::quiet_NaN();
  expect_fail(reg.Align(p.source, p.target, nan_guess), "NaN guess");
  Matrix6d nan_cov = Matrix6d::Identity() * 1e-3;
  nan_cov(2, 2) = std::numeric_limits<double>::quiet_NaN();
  expect_fail(reg.Align(p.source, Prepare(reg, p.target), I, nan_cov), "NaN guess covariance");
  expect_fail(reg.Align(p.source, Prepare(reg, p.target), I, Matrix6d(-Matrix6d::Identity())),
              "negative guess covariance");
  IcpConfig bad;
  bad.max_iterations = 0;
  EXPECT_FALSE(bad.Validate().empty());
  expect_fail(IcpRegistration(bad).Align(p.source, p.target, I), "bad config");
}

}  // namespace
}  // namespace tofslam::frontend
