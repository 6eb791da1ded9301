#include "backend/chordal_initialization.h"

#include <Eigen/SVD>
#include <Eigen/SparseCholesky>
#include <vector>

namespace tofslam::backend {
namespace {

Eigen::Matrix3d ProjectToSO3(const Eigen::Matrix3d& M) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) D(2, 2) = -1;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

Eigen::Matrix3d ProjectToSO2(const Eigen::Matrix3d& M) {
  Eigen::Matrix2d M2 = M.topLeftCorner<2, 2>();
  Eigen::JacobiSVD<Eigen::Matrix2d> svd(M2, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix2d D = Eigen::Matrix2d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) D(1, 1) = -1;
  Eigen::Matrix3d out = Eigen::Matrix3d::Identity();
  out.topLeftCorner<2, 2>() = svd.matrixU() * D * svd.matrixV().transpose();
  return out;
}

using Triplet = Eigen::Triplet<double>;

// The unknowns: every vertex but the anchor, d = 2 or 3 the rotation block size.
struct Unknowns {
  int anchor_id = 0;
  int d = 3;
  std::map<int, int> index;  // vertex id -> unknown index
  int n() const { return static_cast<int>(index.size()); }
  int Of(int id) const { return id == anchor_id ? -1 : index.at(id); }  // -1: the anchor
};

// Solves A X = rhs (A symmetric positive semi-definite, a tiny ridge for the gauge-free rest).
Eigen::MatrixXd SolveNormalEquations(const std::vector<Triplet>& trip, int size,
                                     const Eigen::MatrixXd& rhs) {
  Eigen::SparseMatrix<double> A(size, size);
  A.setFromTriplets(trip.begin(), trip.end());
  for (int k = 0; k < size; ++k) A.coeffRef(k, k) += 1e-9;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
  return solver.solve(rhs);
}

// Rotations relaxed to d x d matrices: each row r of R_i is an unknown d-vector x_i^r; an edge
// gives x_j = R̃ᵀ x_i (per row, same matrix for all rows), so one sparse normal-equation matrix
// with d right-hand sides; then each solution projected onto the rotations.
std::map<int, Eigen::Matrix3d> SolveRotations(const PoseGraph& g, const Unknowns& u,
                                              const Eigen::Matrix3d& R_anchor3) {
  const int d = u.d, n = u.n();
  const Eigen::MatrixXd R_anchor = R_anchor3.topLeftCorner(d, d);
  std::vector<Triplet> trip;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n * d, d);
  auto add_block = [&](int a, int b, const Eigen::MatrixXd& M) {
    for (int r = 0; r < d; ++r)
      for (int c = 0; c < d; ++c)
        if (M(r, c) != 0.0) trip.emplace_back(a * d + r, b * d + c, M(r, c));
  };
  for (const auto& e : g.edges) {
    double tau, kappa;
    ChordalWeights(e, g.dimension, &tau, &kappa);
    const Eigen::MatrixXd Rt = Eigen::Matrix3d(e.T_i_j.linear()).topLeftCorner(d, d).transpose();
    // Residual (per row vector): x_j − Rt x_i. Jacobians: +I on j, −Rt on i.
    const int i = u.Of(e.i), j = u.Of(e.j);
    const bool fi = i < 0, fj = j < 0;
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(d, d);
    if (!fi) add_block(i, i, kappa * Rt.transpose() * Rt);
    if (!fj) add_block(j, j, kappa * I);
    if (!fi && !fj) {
      add_block(i, j, -kappa * Rt.transpose());
      add_block(j, i, -kappa * Rt);
    }
    // Known anchor rows move to the right-hand side: column r of rhs holds row r of the rotations.
    for (int r = 0; r < d; ++r) {
      const Eigen::VectorXd xa = R_anchor.row(r).transpose();
      if (fi && !fj) rhs.block(j * d, r, d, 1) += kappa * Rt * xa;
      if (fj && !fi) rhs.block(i * d, r, d, 1) += kappa * Rt.transpose() * xa;
    }
  }
  const Eigen::MatrixXd X = SolveNormalEquations(trip, n * d, rhs);
  std::map<int, Eigen::Matrix3d> R;
  R[u.anchor_id] = R_anchor3;
  for (const auto& [id, k] : u.index) {
    Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
    for (int r = 0; r < d; ++r) M.block(r, 0, 1, d) = X.block(k * d, r, d, 1).transpose();
    R[id] = d == 2 ? ProjectToSO2(M) : ProjectToSO3(M);
  }
  return R;
}

// Translations given the rotations: t_j − t_i = R_i t̃_ij with weight τ, a weighted graph
// Laplacian with d right-hand sides. Row k of the result is unknown k's translation.
Eigen::MatrixXd SolveTranslations(const PoseGraph& g, const Unknowns& u,
                                  const std::map<int, Eigen::Matrix3d>& R,
                                  const Eigen::VectorXd& ta) {
  const int d = u.d;
  std::vector<Triplet> trip;
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(u.n(), d);
  for (const auto& e : g.edges) {
    double tau, kappa;
    ChordalWeights(e, g.dimension, &tau, &kappa);
    const Eigen::VectorXd m = (R.at(e.i) * e.T_i_j.translation()).head(d);
    const int i = u.Of(e.i), j = u.Of(e.j);
    const bool fi = i < 0, fj = j < 0;
    if (!fi) trip.emplace_back(i, i, tau);
    if (!fj) trip.emplace_back(j, j, tau);
    if (!fi && !fj) {
      trip.emplace_back(i, j, -tau);
      trip.emplace_back(j, i, -tau);
    }
    if (!fj) b.row(j) += tau * (m + (fi ? ta : Eigen::VectorXd::Zero(d))).transpose();
    if (!fi) b.row(i) -= tau * (m - (fj ? ta : Eigen::VectorXd::Zero(d))).transpose();
  }
  return SolveNormalEquations(trip, u.n(), b);
}

}  // namespace

std::map<int, Eigen::Isometry3d> ChordalInitialization(const PoseGraph& g, int anchor_id) {
  Unknowns u;
  u.anchor_id = anchor_id;
  u.d = g.dimension == 2 ? 2 : 3;
  for (const auto& [id, T] : g.vertices)
    if (id != anchor_id) u.index.emplace(id, static_cast<int>(u.index.size()));
  const Eigen::Isometry3d T_anchor = g.vertices.at(anchor_id);
  const std::map<int, Eigen::Matrix3d> R = SolveRotations(g, u, T_anchor.linear());
  const Eigen::MatrixXd t = SolveTranslations(g, u, R, T_anchor.translation().head(u.d));
  std::map<int, Eigen::Isometry3d> out;
  out[anchor_id] = T_anchor;
  for (const auto& [id, k] : u.index) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R.at(id);
    T.translation().head(u.d) = t.row(k).transpose();
    out[id] = T;
  }
  return out;
}

}  // namespace tofslam::backend
