// Hessian analysis: the rotation block is scaled by the source's RMS range L so that eigenvalues
// of translation and rotation directions are comparable (both "metres of point motion per unit
// step"), and normalized per point so that one threshold fits clouds of any size.
#include "frontend/icp_hessian.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>

namespace tofslam::frontend {
namespace {

// Cyclic Jacobi eigen-decomposition of a symmetric 6x6 matrix (ascending eigenvalues, eigenvectors
// in the columns). Own code because GCC 12 -O3 reports a false maybe-uninitialized inside Eigen's
// SelfAdjointEigenSolver for fixed 6x6 matrices, which -Werror turns into a build failure.
void SymmetricEigen6(const Matrix6d& M, Vector6d* values, Matrix6d* vectors) {
  Matrix6d A = M;
  Matrix6d V = Matrix6d::Identity();
  for (int sweep = 0; sweep < 50; ++sweep) {
    double off = 0;
    for (int p = 0; p < 6; ++p)
      for (int q = p + 1; q < 6; ++q) off += A(p, q) * A(p, q);
    if (off <= 1e-30 * std::max(1e-300, A.squaredNorm())) break;
    for (int p = 0; p < 6; ++p) {
      for (int q = p + 1; q < 6; ++q) {
        if (std::abs(A(p, q)) < 1e-300) continue;
        const double theta = (A(q, q) - A(p, p)) / (2.0 * A(p, q));
        const double t =
            (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (int k = 0; k < 6; ++k) {  // A = J^T A J
          const double akp = A(k, p), akq = A(k, q);
          A(k, p) = c * akp - s * akq;
          A(k, q) = s * akp + c * akq;
        }
        for (int k = 0; k < 6; ++k) {
          const double apk = A(p, k), aqk = A(q, k);
          A(p, k) = c * apk - s * aqk;
          A(q, k) = s * apk + c * aqk;
        }
        for (int k = 0; k < 6; ++k) {
          const double vkp = V(k, p), vkq = V(k, q);
          V(k, p) = c * vkp - s * vkq;
          V(k, q) = s * vkp + c * vkq;
        }
      }
    }
  }
  std::array<int, 6> order = {0, 1, 2, 3, 4, 5};
  std::sort(order.begin(), order.end(), [&](int a, int b) { return A(a, a) < A(b, b); });
  for (int k = 0; k < 6; ++k) {
    (*values)(k) = A(order[k], order[k]);
    vectors->col(k) = V.col(order[k]);
  }
}

}  // namespace

HessianAnalysis AnalyzeHessian(const Matrix6d& H, double sum_weights, double length_scale_m,
                               double degenerate_threshold) {
  HessianAnalysis a;
  a.length_scale_m = length_scale_m > 1e-6 ? length_scale_m : 1.0;
  a.sum_weights = sum_weights;
  Vector6d s;
  s << 1, 1, 1, 1 / a.length_scale_m, 1 / a.length_scale_m, 1 / a.length_scale_m;
  const Matrix6d Hs = s.asDiagonal() * H * s.asDiagonal() / std::max(sum_weights, 1e-12);
  SymmetricEigen6(0.5 * (Hs + Hs.transpose()), &a.eigenvalues, &a.eigenvectors);
  for (int k = 0; k < 6; ++k) {
    if (a.eigenvalues(k) < degenerate_threshold) {
      const Vector6d d = s.asDiagonal() * a.eigenvectors.col(k);
      a.degenerate_directions.push_back(d.normalized());
    }
  }
  return a;
}

DirectionMask ObservableDirections(const HessianAnalysis& a, double threshold) {
  DirectionMask solve{};
  for (int k = 0; k < 6; ++k) solve[k] = a.eigenvalues(k) >= threshold && a.eigenvalues(k) > 0;
  return solve;
}

Vector6d SolveWithGuessPrior(const Matrix6d& H_step, const Vector6d& b,
                             const HessianAnalysis& geometry, const DirectionMask& observable,
                             const Matrix6d& guess_covariance, const Vector6d& offset_from_guess,
                             double sigma_residual_m, double noise_factor,
                             const std::vector<IcpRow>* rows, double min_component, int min_rows) {
  Vector6d s, s_inv;
  s << 1, 1, 1, 1 / geometry.length_scale_m, 1 / geometry.length_scale_m,
      1 / geometry.length_scale_m;
  s_inv = s.cwiseInverse();
  // Scaled coordinates delta = S delta', delta' = V y (V the eigenvectors in use).
  Eigen::Matrix<double, 6, Eigen::Dynamic> V(6, 0);
  std::vector<double> precision;  // of the prior along each column of V (0: none)
  std::vector<double> offset;     // the estimate's offset from the guess along it
  const Vector6d e_scaled = s_inv.asDiagonal() * offset_from_guess;
  for (int k = 0; k < 6; ++k) {
    const Vector6d v = geometry.eigenvectors.col(k);
    double p = 0;
    if (!observable[k]) {
      if (!(geometry.eigenvalues(k) > 0)) continue;
      const Vector6d u = s_inv.asDiagonal() * v;  // prior variance of v . delta'
      const double var = u.dot(guess_covariance * u);
      if (!(var > 0)) continue;
      p = 1.0 / var;
    }
    V.conservativeResize(Eigen::NoChange, V.cols() + 1);
    V.col(V.cols() - 1) = v;
    precision.push_back(p);
    offset.push_back(v.dot(e_scaled));
  }
  if (V.cols() == 0) return Vector6d::Zero();
  const double s2 =
      std::max(noise_factor * noise_factor * sigma_residual_m * sigma_residual_m, 1e-18);
  const Matrix6d Hs = s.asDiagonal() * H_step * s.asDiagonal();
  Eigen::MatrixXd A = V.transpose() * Hs * V / s2;
  Eigen::VectorXd g = V.transpose() * (s.asDiagonal() * b) / s2;
  for (int c = 0; c < V.cols(); ++c) {
    if (rows && precision[c] > 0) {
      // Structural data only along this weak direction (and no coupling to the others).
      const Vector6d v = s.asDiagonal() * V.col(c);  // (S J) . v = J . (S v)
      double h = 0, gr = 0;
      int n = 0;
      for (const IcpRow& row : *rows) {
        const double a = row.J.dot(v);
        if (std::abs(a) < min_component || row.w <= 0) continue;
        h += row.w * a * a;
        gr += row.w * row.r * a;
        ++n;
      }
      if (n < min_rows) h = gr = 0;
      A.row(c).setZero();
      A.col(c).setZero();
      A(c, c) = h / s2;
      g(c) = gr / s2;
    }
    A(c, c) += precision[c];
    g(c) += precision[c] * offset[c];
  }
  const Eigen::VectorXd y = A.ldlt().solve(-g);
  return s.asDiagonal() * (V * y);
}

Vector6d SolveObservable(const HessianAnalysis& a, const Vector6d& b, const DirectionMask& solve) {
  Vector6d s;
  s << 1, 1, 1, 1 / a.length_scale_m, 1 / a.length_scale_m, 1 / a.length_scale_m;
  // Scaled system: (S H S / W) delta' = -(S b / W), delta = S delta'.
  const Vector6d bs = s.asDiagonal() * b / std::max(a.sum_weights, 1e-12);
  Vector6d delta_s = Vector6d::Zero();
  for (int k = 0; k < 6; ++k) {
    const double lambda = a.eigenvalues(k);
    if (!solve[k] || !(lambda > 0)) continue;
    const Vector6d v = a.eigenvectors.col(k);
    delta_s -= v * (v.dot(bs) / lambda);
  }
  return s.asDiagonal() * delta_s;
}

Vector6d SolveInSubspace(const Matrix6d& H_weighted, const Vector6d& b_weighted,
                         const HessianAnalysis& geometry, const DirectionMask& solve) {
  Vector6d s;
  s << 1, 1, 1, 1 / geometry.length_scale_m, 1 / geometry.length_scale_m,
      1 / geometry.length_scale_m;
  Eigen::Matrix<double, 6, Eigen::Dynamic> V(6, 0);
  for (int k = 0; k < 6; ++k) {
    const double lambda = geometry.eigenvalues(k);
    if (!solve[k] || !(lambda > 0)) continue;
    V.conservativeResize(Eigen::NoChange, V.cols() + 1);
    V.col(V.cols() - 1) = geometry.eigenvectors.col(k);
  }
  if (V.cols() == 0) return Vector6d::Zero();
  // Scaled coordinates delta = S V y: minimize 1/2 y^T (V^T S H S V) y + y^T V^T S b.
  const Matrix6d Hs = s.asDiagonal() * H_weighted * s.asDiagonal();
  const Eigen::MatrixXd A = V.transpose() * Hs * V;
  const Eigen::VectorXd g = V.transpose() * (s.asDiagonal() * b_weighted);
  const Eigen::VectorXd y = A.ldlt().solve(-g);
  return s.asDiagonal() * (V * y);
}

}  // namespace tofslam::frontend
