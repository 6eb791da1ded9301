// Every Ceres factor: zero residual at the truth, Jacobians equal to numeric differentiation, and
// residuals in the [δp, δθ] tangent of sensors/geometry.h. Also the marginalization prior.
#include <ceres/manifold.h>
#include <ceres/numeric_diff_cost_function.h>
#include <ceres/problem.h>
#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "backend/landmark_factors.h"
#include "backend/marginalization.h"
#include "backend/pose_factors.h"
#include "synthetic_run.h"

namespace tofslam::backend {
namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Block {
  std::vector<double> v;
};
Block T(const Eigen::Isometry3d& X) {
  return {{X.translation().x(), X.translation().y(), X.translation().z()}};
}
Block Q(const Eigen::Isometry3d& X) {
  Eigen::Quaterniond q(X.linear());
  return {{q.x(), q.y(), q.z(), q.w()}};
}

Eigen::VectorXd Residual(const ceres::CostFunction& f, std::vector<Block>& blocks) {
  std::vector<double*> p;
  for (auto& b : blocks) p.push_back(b.v.data());
  Eigen::VectorXd r(f.num_residuals());
  EXPECT_TRUE(f.Evaluate(p.data(), r.data(), nullptr));
  return r;
}

// Compares the analytic/automatic ambient Jacobians with central differences.
void ExpectJacobiansMatchNumeric(const ceres::CostFunction& f, std::vector<Block> blocks,
                                 double tol = 1e-6) {
  std::vector<double*> p;
  for (auto& b : blocks) p.push_back(b.v.data());
  const int m = f.num_residuals();
  std::vector<RowMajor> J(blocks.size());
  std::vector<double*> jp;
  for (size_t i = 0; i < blocks.size(); ++i) {
    J[i].resize(m, blocks[i].v.size());
    jp.push_back(J[i].data());
  }
  Eigen::VectorXd r(m);
  ASSERT_TRUE(f.Evaluate(p.data(), r.data(), jp.data()));
  const double h = 1e-6;
  for (size_t i = 0; i < blocks.size(); ++i) {
    for (size_t k = 0; k < blocks[i].v.size(); ++k) {
      const double x = blocks[i].v[k];
      blocks[i].v[k] = x + h;
      const Eigen::VectorXd rp = Residual(f, blocks);
      blocks[i].v[k] = x - h;
      const Eigen::VectorXd rm = Residual(f, blocks);
      blocks[i].v[k] = x;
      const Eigen::VectorXd numeric = (rp - rm) / (2 * h);
      EXPECT_LT((numeric - J[i].col(k)).norm(), tol * std::max(1.0, numeric.norm()))
          << "block " << i << " coord " << k;
    }
  }
}

Eigen::Isometry3d RandomPose(std::mt19937& rng, double scale = 1.0) {
  Vector6d xi = testing::SampleTangent(rng, Vector6d::Constant(scale));
  return ExpSE3(xi);
}

TEST(Factors, RelativePoseZeroAtTruthMatchesNumericAndTangent) {
  std::mt19937 rng(3);
  const Eigen::Isometry3d Ta = RandomPose(rng), Tb = RandomPose(rng);
  Matrix6d info = Matrix6d::Identity();
  info(0, 0) = 4.0;
  info(5, 1) = info(1, 5) = 0.3;
  std::unique_ptr<ceres::CostFunction> f(RelativePoseFactor::Create(Ta.inverse() * Tb, info));
  std::vector<Block> truth = {T(Ta), Q(Ta), T(Tb), Q(Tb)};
  EXPECT_LT(Residual(*f, truth).norm(), 1e-12);
  // Residual = sqrt_info · Log(T_meas⁻¹ T_pred) to first order, for a right perturbation of b.
  Vector6d d;
  d << 1e-4, -2e-4, 3e-4, 2e-4, 1e-4, -3e-4;
  const Eigen::Isometry3d Tb2 = Tb * ExpSE3(d);
  std::vector<Block> moved = {T(Ta), Q(Ta), T(Tb2), Q(Tb2)};
  const Eigen::VectorXd expected = SqrtInformation(info) * d;
  EXPECT_LT((Residual(*f, moved) - expected).norm(), 1e-6);
  ExpectJacobiansMatchNumeric(*f, moved);
}

TEST(Factors, CalibratedOdometryZeroAtTruthMatchesNumeric) {
  std::mt19937 rng(13);
  const Eigen::Isometry3d Ta = RandomPose(rng), T_meas = RandomPose(rng, 0.3);
  Eigen::Matrix<double, 6, 3> G;
  G.setRandom();
  G *= 0.02;
  const Eigen::Vector3d c(0.8, -1.2, 0.4);
  // The true motion is the measurement bent by the offsets: T_b = T_a T_meas Exp(G c).
  const Eigen::Isometry3d Tb = Ta * T_meas * ExpSE3(G * c);
  Matrix6d info = 25.0 * Matrix6d::Identity();
  info(1, 5) = info(5, 1) = 2.0;
  std::unique_ptr<ceres::CostFunction> f(CalibratedOdometryFactor::Create(T_meas, info, G));
  const Block offsets = {{c.x(), c.y(), c.z()}}, no_offsets = {{0.0, 0.0, 0.0}};
  std::vector<Block> truth = {T(Ta), Q(Ta), T(Tb), Q(Tb), offsets};
  // First order in G c (about 0.03 here): the residual left is second order.
  EXPECT_LT(Residual(*f, truth).norm(), 5e-3);
  std::vector<Block> uncorrected = {T(Ta), Q(Ta), T(Tb), Q(Tb), no_offsets};
  EXPECT_GT(Residual(*f, uncorrected).norm(), 0.1);
  // With no offsets it is the relative-pose factor.
  std::unique_ptr<ceres::CostFunction> plain(RelativePoseFactor::Create(T_meas, info));
  const Eigen::Isometry3d Tb0 = Ta * T_meas * ExpSE3(Vector6d::Constant(0.01));
  std::vector<Block> with_c = {T(Ta), Q(Ta), T(Tb0), Q(Tb0), no_offsets};
  std::vector<Block> without_c = {T(Ta), Q(Ta), T(Tb0), Q(Tb0)};
  EXPECT_LT((Residual(*f, with_c) - Residual(*plain, without_c)).norm(), 1e-12);
  ExpectJacobiansMatchNumeric(*f, truth);
  std::unique_ptr<ceres::CostFunction> prior(CalibrationPriorFactor::Create());
  std::vector<Block> c_only = {offsets};
  EXPECT_NEAR(Residual(*prior, c_only).norm(), c.norm(), 1e-15);
  ExpectJacobiansMatchNumeric(*prior, c_only);
}

// Evaluates f's residuals and ambient Jacobians (row-major, one matrix per block).
std::pair<Eigen::VectorXd, std::vector<RowMajor>> ResidualAndJacobians(const ceres::CostFunction& f,
                                                                       std::vector<Block>& blocks) {
  std::vector<double*> p, jp;
  for (auto& b : blocks) p.push_back(b.v.data());
  std::vector<RowMajor> J(blocks.size());
  for (size_t i = 0; i < blocks.size(); ++i) {
    J[i].resize(f.num_residuals(), blocks[i].v.size());
    jp.push_back(J[i].data());
  }
  Eigen::VectorXd r(f.num_residuals());
  EXPECT_TRUE(f.Evaluate(p.data(), r.data(), jp.data()));
  return {r, J};
}

// The analytic Jacobians are those of automatic differentiation, to rounding, at random poses,
// and also at quaternions off the unit sphere (the polynomial's exact derivative in every ambient
// coordinate, not only along the manifold). The residuals are the functors' to rounding (the
// whitening product of doubles is vectorized, that of jets is not).
TEST(Factors, AnalyticJacobiansEqualAutomaticDifferentiation) {
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> scale(0.8, 1.2);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d Ta = RandomPose(rng), Tb = RandomPose(rng);
    const Eigen::Isometry3d T_meas = RandomPose(rng, 0.3);
    Matrix6d info = Matrix6d::Identity() * 9.0;
    info(2, 4) = info(4, 2) = 1.5;
    Eigen::Matrix<double, 6, 3> G = 0.05 * Eigen::Matrix<double, 6, 3>::Random();
    std::vector<Block> blocks = {T(Ta), Q(Ta), T(Tb), Q(Tb), {{0.3, -0.7, 1.1}}};
    if (trial % 2 == 1) {
      for (double& x : blocks[1].v) x *= scale(rng);
      for (double& x : blocks[3].v) x *= scale(rng);
    }
    const std::unique_ptr<ceres::CostFunction> analytic[2] = {
        std::unique_ptr<ceres::CostFunction>(RelativePoseFactor::Create(T_meas, info)),
        std::unique_ptr<ceres::CostFunction>(CalibratedOdometryFactor::Create(T_meas, info, G))};
    const std::unique_ptr<ceres::CostFunction> automatic[2] = {
        std::unique_ptr<ceres::CostFunction>(RelativePoseFactor::CreateAutoDiff(T_meas, info)),
        std::unique_ptr<ceres::CostFunction>(
            CalibratedOdometryFactor::CreateAutoDiff(T_meas, info, G))};
    for (int k = 0; k < 2; ++k) {
      std::vector<Block> used(blocks.begin(), blocks.begin() + (k == 0 ? 4 : 5));
      const auto [r_an, J_an] = ResidualAndJacobians(*analytic[k], used);
      const auto [r_ad, J_ad] = ResidualAndJacobians(*automatic[k], used);
      EXPECT_LT((r_an - r_ad).norm(), 1e-13 * std::max(1.0, r_ad.norm()))
          << "trial " << trial << " factor " << k;
      for (size_t i = 0; i < used.size(); ++i) {
        EXPECT_LT((J_an[i] - J_ad[i]).norm(), 1e-12 * std::max(1.0, J_ad[i].norm()))
            << "trial " << trial << " factor " << k << " block " << i;
      }
    }
  }
}

TEST(Factors, PosePriorAndPlanar) {
  std::mt19937 rng(4);
  const Eigen::Isometry3d X = RandomPose(rng);
  std::unique_ptr<ceres::CostFunction> prior(
      PosePriorFactor::Create(X, 9.0 * Matrix6d::Identity()));
  std::vector<Block> at = {T(X), Q(X)};
  EXPECT_LT(Residual(*prior, at).norm(), 1e-12);
  const Eigen::Isometry3d Y = X * ExpSE3(Vector6d::Constant(0.05));
  ExpectJacobiansMatchNumeric(*prior, {T(Y), Q(Y)});

  std::unique_ptr<ceres::CostFunction> planar(PlanarPriorFactor::Create(0.02, 0.01));
  const Eigen::Isometry3d P = Se2ToSe3(1.0, -2.0, 2.5);
  std::vector<Block> flat = {T(P), Q(P)};
  EXPECT_LT(Residual(*planar, flat).norm(), 1e-12);
  ExpectJacobiansMatchNumeric(*planar, {T(Y), Q(Y)});
}

TEST(Factors, TagFactorsZeroAtTruthAndMatchNumeric) {
  std::mt19937 rng(5);
  const Eigen::Isometry3d T_wb = Se2ToSe3(1.0, 2.0, 0.7), T_bc = testing::CameraInBase();
  const Eigen::Isometry3d T_wt =
      T_wb * T_bc * ExpSE3((Vector6d() << 0.1, -0.2, 1.5, 0.1, 0.2, -0.1).finished());
  const Eigen::Isometry3d T_ct = (T_wb * T_bc).inverse() * T_wt;
  const Matrix6d info = testing::InformationOf(Vector6d::Constant(0.02));
  std::unique_ptr<ceres::CostFunction> known(KnownTagFactor::Create(T_bc, T_ct, info, T_wt));
  std::unique_ptr<ceres::CostFunction> unknown(TagLandmarkFactor::Create(T_bc, T_ct, info));
  std::vector<Block> k = {T(T_wb), Q(T_wb)};
  std::vector<Block> u = {T(T_wb), Q(T_wb), T(T_wt), Q(T_wt)};
  EXPECT_LT(Residual(*known, k).norm(), 1e-9);
  EXPECT_LT(Residual(*unknown, u).norm(), 1e-9);
  // The absolute fix of eq. (6) is the pose where the known-tag residual vanishes.
  EXPECT_LT((BasePoseFromTag(T_wt, T_bc, T_ct).matrix() - T_wb.matrix()).norm(), 1e-12);
  const Eigen::Isometry3d T_wb2 = T_wb * RandomPose(rng, 0.05);
  const Eigen::Isometry3d T_wt2 = T_wt * RandomPose(rng, 0.05);
  ExpectJacobiansMatchNumeric(*known, {T(T_wb2), Q(T_wb2)}, 1e-5);
  ExpectJacobiansMatchNumeric(*unknown, {T(T_wb2), Q(T_wb2), T(T_wt2), Q(T_wt2)}, 1e-5);
}

TEST(Factors, RangeBearingZeroAtTruthAndMatchesNumeric) {
  const Eigen::Isometry3d T_wb = Se2ToSe3(1.0, 2.0, 3.0);  // near ±pi: bearing wrap exercised
  const Eigen::Vector2d l(-2.0, 2.5);
  const Eigen::Vector3d p = T_wb.inverse() * Eigen::Vector3d(l.x(), l.y(), 0.0);
  std::unique_ptr<ceres::CostFunction> f(
      RangeBearingFactor::Create(l, std::hypot(p.x(), p.y()), std::atan2(p.y(), p.x()), 0.1, 0.05));
  std::vector<Block> at = {T(T_wb), Q(T_wb)};
  EXPECT_LT(Residual(*f, at).norm(), 1e-5);
  const Eigen::Isometry3d moved = Se2ToSe3(1.1, 1.9, 3.05);
  ExpectJacobiansMatchNumeric(*f, {T(moved), Q(moved)}, 1e-5);
}

// Marginalizing one pose of a 3-pose chain with a prior: the prior's cost matches the Schur
// complement, it is zero-gradient at the linearization point when that was an optimum, and its
// Jacobian matches numeric differentiation.
TEST(Marginalization, PriorJacobianAndSchurComplement) {
  std::mt19937 rng(6);
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.enable_fast_removal = true;
  ceres::Problem problem(po);
  ceres::EigenQuaternionManifold manifold;
  std::vector<Eigen::Isometry3d> X = {Eigen::Isometry3d::Identity(), Se2ToSe3(1, 0, 0.3),
                                      Se2ToSe3(2, 0.5, 0.6)};
  std::vector<Block> t, q;
  for (auto& x : X) {
    t.push_back(T(x));
    q.push_back(Q(x));
  }
  for (size_t i = 0; i < X.size(); ++i) {
    problem.AddParameterBlock(t[i].v.data(), 3);
    problem.AddParameterBlock(q[i].v.data(), 4, &manifold);
  }
  problem.AddResidualBlock(PosePriorFactor::Create(X[0], 100 * Matrix6d::Identity()), nullptr,
                           t[0].v.data(), q[0].v.data());
  for (int i = 0; i < 2; ++i) {
    const Eigen::Isometry3d meas = X[i].inverse() * X[i + 1] * RandomPose(rng, 0.01);
    problem.AddResidualBlock(RelativePoseFactor::Create(meas, 25 * Matrix6d::Identity()), nullptr,
                             t[i].v.data(), q[i].v.data(), t[i + 1].v.data(), q[i + 1].v.data());
  }
  std::vector<ceres::ResidualBlockId> all;
  problem.GetResidualBlocks(&all);
  const LinearizedSystem sys = Linearize(problem, all, {t[0].v.data(), q[0].v.data()});
  ASSERT_EQ(sys.Dim(), 18);
  std::unique_ptr<MarginalizationPrior> prior(MarginalizeLeadingBlocks(sys, 2));
  ASSERT_NE(prior, nullptr);
  // Its information equals the Schur complement.
  std::vector<Block> blocks = {t[1], q[1], t[2], q[2]};
  Eigen::VectorXd r0 = Residual(*prior, blocks);
  const Eigen::MatrixXd Hmm = sys.H.topLeftCorner(6, 6);
  const Eigen::MatrixXd Hrm = sys.H.bottomLeftCorner(12, 6);
  const Eigen::MatrixXd schur =
      sys.H.bottomRightCorner(12, 12) - Hrm * Hmm.inverse() * Hrm.transpose();
  const Eigen::VectorXd bs = sys.b.tail(12) - Hrm * Hmm.inverse() * sys.b.head(6);
  // Gradient of ½|r|² at x0 in tangent coordinates is Jᵀ r0 = b*.
  ExpectJacobiansMatchNumeric(*prior,
                              {T(X[1] * RandomPose(rng, 0.05)), Q(X[1] * RandomPose(rng, 0.05)),
                               T(X[2] * RandomPose(rng, 0.05)), Q(X[2] * RandomPose(rng, 0.05))});
  // Tangent Jacobian through the manifold at x0 reproduces H* and b*.
  problem.AddResidualBlock(prior.release(), nullptr,
                           {t[1].v.data(), q[1].v.data(), t[2].v.data(), q[2].v.data()});
  std::vector<ceres::ResidualBlockId> ids;
  problem.GetResidualBlocksForParameterBlock(t[2].v.data(), &ids);
  std::vector<ceres::ResidualBlockId> prior_only;
  for (auto id : ids) {
    std::vector<double*> ps;
    problem.GetParameterBlocksForResidualBlock(id, &ps);
    if (ps.size() == 4 && ps[0] == t[1].v.data()) {
      const ceres::CostFunction* c = problem.GetCostFunctionForResidualBlock(id);
      if (c->num_residuals() != 6) prior_only.push_back(id);
    }
  }
  ASSERT_EQ(prior_only.size(), 1u);
  const LinearizedSystem lin =
      Linearize(problem, prior_only, {t[1].v.data(), q[1].v.data(), t[2].v.data(), q[2].v.data()});
  EXPECT_LT((lin.H - schur).norm(), 1e-6 * schur.norm());
  EXPECT_LT((lin.b - bs).norm(), 1e-6 * std::max(1.0, bs.norm()));
  EXPECT_EQ(r0.size(), 12);
}

// A Euclidean 4-vector (no manifold) is not a quaternion: the prior is linear in it, with the
// Schur complement as information. (The block kind comes from the manifold, not the size.)
// A rigid world correction moves the prior with its pose blocks (same residual after the move)
// and leaves a block listed as unmoved (calibration offsets, a 3-vector like a translation) alone.
TEST(Marginalization, RigidCorrectionMovesPosesNotCalibration) {
  std::mt19937 rng(21);
  const Eigen::Isometry3d X = RandomPose(rng), T_new_old = RandomPose(rng);
  Block t = T(X), q = Q(X), c = {{0.3, -0.5, 0.1}};
  Eigen::MatrixXd J = Eigen::MatrixXd::Random(9, 9);
  const Eigen::VectorXd r0 = Eigen::VectorXd::Random(9);
  MarginalizationPrior moved({t.v.data(), q.v.data(), c.v.data()}, {3, 4, 3}, {false, true, false},
                             {0, 3, 6}, J, r0);
  MarginalizationPrior naive({t.v.data(), q.v.data(), c.v.data()}, {3, 4, 3}, {false, true, false},
                             {0, 3, 6}, J, r0);
  // Evaluate away from the linearization point, then move the poses by the correction.
  const Eigen::Isometry3d Y = X * ExpSE3(Vector6d::Constant(0.05));
  const Block c1 = {{0.4, -0.45, 0.0}};
  std::vector<Block> before = {T(Y), Q(Y), c1};
  std::vector<Block> after = {T(T_new_old * Y), Q(T_new_old * Y), c1};
  const Eigen::VectorXd r_before = Residual(moved, before);
  moved.ApplyRigidCorrection(T_new_old, {c.v.data()});
  naive.ApplyRigidCorrection(T_new_old);
  EXPECT_LT((Residual(moved, after) - r_before).norm(), 1e-9);
  EXPECT_GT((Residual(naive, after) - r_before).norm(), 1e-3);  // c moved as if a position
}

TEST(Marginalization, EuclideanFourVectorBlockIsAdditive) {
  ceres::Problem problem;
  Eigen::Vector4d a(0.1, -0.2, 0.3, 0.9), c(1.0, 2.0, -1.0, 0.5);
  problem.AddParameterBlock(a.data(), 4);
  problem.AddParameterBlock(c.data(), 4);
  // r1 = 2 (a - a0), r2 = 3 (c - a - d): linear, so the prior is exact.
  struct Diff {
    Eigen::Vector4d offset;
    double scale;
    bool operator()(const double* x, const double* y, double* r) const {
      for (int k = 0; k < 4; ++k) r[k] = scale * (y[k] - x[k] - offset[k]);
      return true;
    }
  };
  struct Anchor {
    bool operator()(const double* x, double* r) const {
      for (int k = 0; k < 4; ++k) r[k] = 2.0 * (x[k] - 0.1 * k);
      return true;
    }
  };
  problem.AddResidualBlock(
      new ceres::NumericDiffCostFunction<Anchor, ceres::CENTRAL, 4, 4>(new Anchor), nullptr,
      a.data());
  problem.AddResidualBlock(new ceres::NumericDiffCostFunction<Diff, ceres::CENTRAL, 4, 4, 4>(
                               new Diff{Eigen::Vector4d(1, 1, 1, 1), 3.0}),
                           nullptr, a.data(), c.data());
  std::vector<ceres::ResidualBlockId> all;
  problem.GetResidualBlocks(&all);
  const LinearizedSystem sys = Linearize(problem, all, {a.data()});
  ASSERT_EQ(sys.Dim(), 8);
  EXPECT_FALSE(sys.quaternion[0]);
  std::unique_ptr<MarginalizationPrior> prior(MarginalizeLeadingBlocks(sys, 1));
  ASSERT_NE(prior, nullptr);
  const Eigen::MatrixXd Hmm = sys.H.topLeftCorner(4, 4);
  const Eigen::MatrixXd Hrm = sys.H.bottomLeftCorner(4, 4);
  const Eigen::MatrixXd schur =
      sys.H.bottomRightCorner(4, 4) - Hrm * Hmm.inverse() * Hrm.transpose();
  const Eigen::VectorXd bs = sys.b.tail(4) - Hrm * Hmm.inverse() * sys.b.head(4);
  // ½|r(c)|² of the prior is exactly ½ dcᵀ H* dc + b*ᵀ dc + const for any dc (linear in c).
  auto cost = [&](const Eigen::Vector4d& x) {
    const double* p[] = {x.data()};
    Eigen::VectorXd r(prior->num_residuals());
    EXPECT_TRUE(prior->Evaluate(p, r.data(), nullptr));
    return 0.5 * r.squaredNorm();
  };
  const Eigen::Vector4d dc(0.3, -0.5, 0.2, 0.7);
  const double expected = cost(c) + bs.dot(dc) + 0.5 * dc.dot(schur * dc);
  EXPECT_NEAR(cost(c + dc), expected, 1e-9 * std::max(1.0, std::abs(expected)));
}

}  // namespace
}  // namespace tofslam::backend
