// The plane-fit batch against Eigen's eigen-solver, and the window moments from the summed-area
// tables against the neighbour-by-neighbour sums.
#include "frontend/plane_fit.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

#include "frontend/window_moments.h"

namespace tofslam::frontend {
namespace {

// Covariance of a noisy planar patch: spread s1, s2 in the plane, s0 along its normal n.
Eigen::Matrix3d PatchCovariance(const Eigen::Vector3d& n, double s0, double s1, double s2,
                                std::mt19937& rng) {
  Eigen::Vector3d a = n.unitOrthogonal();
  const double angle = std::uniform_real_distribution<double>(0, M_PI)(rng);
  a = Eigen::AngleAxisd(angle, n) * a;
  const Eigen::Vector3d b = n.cross(a);
  return s0 * s0 * n * n.transpose() + s1 * s1 * a * a.transpose() + s2 * s2 * b * b.transpose();
}

PlaneFitResult FitOne(const WindowMoments& m, const Eigen::Vector3f& point, bool line_of_sight) {
  PlaneFitBatch batch;
  batch.Resize(1);
  batch.Set(0, m, point);
  PlaneFitResult result;
  FitPlanes(batch, line_of_sight, &result);
  return result;
}

TEST(PlaneFit, NormalIsEigensSmallestEigenvector) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> spread(0.02, 0.2), ratio(0.0, 0.3);
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Vector3d n = Eigen::Vector3d::Random().normalized();
    const double s1 = spread(rng), s2 = spread(rng);
    WindowMoments m;
    m.n = 49;
    m.cov = PatchCovariance(n, ratio(rng) * std::min(s1, s2), s1, s2, rng);
    m.mean_from_c = 0.01 * Eigen::Vector3d::Random();
    const PlaneFitResult r = FitOne(m, Eigen::Vector3f(0.3f, -0.2f, 2.0f), false);
    ASSERT_TRUE(r.valid[0]) << "trial " << trial;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m.cov);
    const Eigen::Vector3d expected = es.eigenvectors().col(0);
    const Eigen::Vector3d got(r.nx[0], r.ny[0], r.nz[0]);
    EXPECT_NEAR(got.norm(), 1.0, 1e-5);
    EXPECT_GT(std::abs(got.dot(expected)), 1.0 - 1e-6) << "trial " << trial;
    EXPECT_NEAR(r.offset_m[0], -got.dot(m.mean_from_c), 1e-6);
  }
}

TEST(PlaneFit, LineOfSightCorrectionIsInverseCovarianceTimesRay) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    // A wall seen at up to 60 deg incidence, with range noise along the ray u.
    const Eigen::Vector3d u = Eigen::Vector3d(0.2, -0.1, 1.0).normalized();
    const Eigen::Vector3d n =
        (Eigen::AngleAxisd(1.0 * (trial % 10) / 10.0, Eigen::Vector3d::UnitX()) * -u).normalized();
    WindowMoments m;
    m.n = 49;
    m.cov = PatchCovariance(n, 0.0, 0.1, 0.08, rng) + 1e-5 * u * u.transpose();
    const PlaneFitResult r = FitOne(m, (2.0 * u).cast<float>(), true);
    ASSERT_TRUE(r.valid[0]);
    const Eigen::Vector3d expected = (m.cov.inverse() * u).normalized();
    const Eigen::Vector3d got(r.nx[0], r.ny[0], r.nz[0]);
    EXPECT_GT(std::abs(got.dot(expected)), 1.0 - 1e-5) << "trial " << trial;
    // And it is the wall's normal, which the plain fit misses at oblique incidence.
    EXPECT_GT(std::abs(got.dot(n)), 1.0 - 1e-5) << "trial " << trial;
  }
}

TEST(PlaneFit, NoPlaneFromALineAPointOrTooFewPoints) {
  WindowMoments line;
  line.n = 20;
  line.cov = 0.01 * Eigen::Vector3d(1, 2, 3).normalized() *
             Eigen::Vector3d(1, 2, 3).normalized().transpose();
  EXPECT_FALSE(FitOne(line, Eigen::Vector3f(0, 0, 1), true).valid[0]);
  WindowMoments point;
  point.n = 20;
  EXPECT_FALSE(FitOne(point, Eigen::Vector3f(0, 0, 1), true).valid[0]);
  WindowMoments few;
  few.n = 4;
  few.cov = Eigen::Vector3d(1e-2, 1e-2, 1e-6).asDiagonal();
  EXPECT_FALSE(FitOne(few, Eigen::Vector3f(0, 0, 1), true).valid[0]);
  WindowMoments blob;  // isotropic: ev1 is not 4x ev0
  blob.n = 49;
  blob.cov = 1e-2 * Eigen::Matrix3d::Identity();
  EXPECT_FALSE(FitOne(blob, Eigen::Vector3f(0, 0, 1), true).valid[0]);
  WindowMoments nan = blob;
  nan.cov(0, 1) = nan.cov(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(FitOne(nan, Eigen::Vector3f(0, 0, 1), true).valid[0]);
}

TEST(WindowMoments, TablesEqualNeighbourSumsWithHolesAndBorders) {
  std::mt19937 rng(3);
  const int W = 23, H = 17;
  std::vector<Eigen::Vector3f> grid(W * H);
  std::vector<uint8_t> keep(W * H);
  std::vector<float> z(W * H);
  for (int i = 0; i < W * H; ++i) {
    grid[i] = Eigen::Vector3f::Random() + Eigen::Vector3f(0, 0, 4);
    z[i] = grid[i].z();
    keep[i] = std::uniform_real_distribution<double>(0, 1)(rng) > 0.2;
  }
  for (int r : {1, 3}) {
    PlaneFitBatch batch;
    BoxMoments(grid, keep, W, H, r, &batch);
    for (int v = 0; v < H; ++v) {
      for (int u = 0; u < W; ++u) {
        const size_t i = static_cast<size_t>(v) * W + u;
        const WindowMoments m = NeighbourMoments(grid, keep, z, W, H, u, v, r, 1e9f);
        ASSERT_EQ(batch.count[i], static_cast<float>(m.n)) << u << "," << v;
        if (m.n == 0) continue;
        EXPECT_NEAR(batch.c00[i], m.cov(0, 0), 1e-5);
        EXPECT_NEAR(batch.c01[i], m.cov(0, 1), 1e-5);
        EXPECT_NEAR(batch.c12[i], m.cov(1, 2), 1e-5);
        EXPECT_NEAR(batch.c22[i], m.cov(2, 2), 1e-5);
        EXPECT_NEAR(batch.mx[i], m.mean_from_c.x(), 1e-5);
        EXPECT_NEAR(batch.mz[i], m.mean_from_c.z(), 1e-5);
      }
    }
  }
}

TEST(WindowMoments, DepthRangeIsTheWindowsMinAndMax) {
  std::mt19937 rng(5);
  const int W = 19, H = 13, r = 2;
  std::vector<float> z(W * H);
  std::vector<uint8_t> keep(W * H);
  for (int i = 0; i < W * H; ++i) {
    z[i] = std::uniform_real_distribution<float>(0.5f, 5.0f)(rng);
    keep[i] = i % 7 != 0;
  }
  std::vector<float> zmin, zmax;
  WindowDepthRange(z, keep, W, H, r, &zmin, &zmax);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      float lo = std::numeric_limits<float>::infinity(), hi = -lo;
      for (int y = std::max(0, v - r); y <= std::min(H - 1, v + r); ++y)
        for (int x = std::max(0, u - r); x <= std::min(W - 1, u + r); ++x)
          if (keep[y * W + x]) lo = std::min(lo, z[y * W + x]), hi = std::max(hi, z[y * W + x]);
      EXPECT_EQ(zmin[v * W + u], lo);
      EXPECT_EQ(zmax[v * W + u], hi);
    }
  }
}

}  // namespace
}  // namespace tofslam::frontend
