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

}  // namespace

std::map<int, Eigen::Isometry3d> ChordalInitialization(const PoseGraph& g, int anchor_id) {
  const int d = g.dimension == 2 ? 2 : 3;
  std::map<int, int> index;  // vertex id -> unknown index (anchor excluded)
  for (const auto& [id, T] : g.vertices)
    if (id != anchor_id) index.emplace(id, static_cast<int>(index.size()));
  const int n = static_cast<int>(index.size());
  const Eigen::Isometry3d T_anchor = g.vertices.at(anchor_id);
  const Eigen::Matrix3d R_anchor3 = T_anchor.linear();
  const Eigen::MatrixXd R_anchor = R_anchor3.topLeftCorner(d, d);

  // Rotations: each row r of R_i is an unknown d-vector x_i^r; an edge gives x_j = R̃ᵀ x_i (per
  // row, same matrix for all rows), so one sparse normal-equation matrix with d right-hand sides.
  using Triplet = Eigen::Triplet<double>;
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
    const bool fi = e.i == anchor_id, fj = e.j == anchor_id;
    const int i = fi ? -1 : index.at(e.i), j = fj ? -1 : index.at(e.j);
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
  Eigen::SparseMatrix<double> A(n * d, n * d);
  A.setFromTriplets(trip.begin(), trip.end());
  for (int k = 0; k < n * d; ++k) A.coeffRef(k, k) += 1e-9;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
  const Eigen::MatrixXd X = solver.solve(rhs);
  std::map<int, Eigen::Matrix3d> R;
  R[anchor_id] = R_anchor3;
  for (const auto& [id, k] : index) {
    Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
    for (int r = 0; r < d; ++r) M.block(r, 0, 1, d) = X.block(k * d, r, d, 1).transpose();
    if (d == 2) {
      Eigen::Matrix2d M2 = M.topLeftCorner<2, 2>();
      Eigen::JacobiSVD<Eigen::Matrix2d> svd(M2, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix2d D = Eigen::Matrix2d::Identity();
      if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) D(1, 1) = -1;
      M = Eigen::Matrix3d::Identity();
      M.topLeftCorner<2, 2>() = svd.matrixU() * D * svd.matrixV().transpose();
    } else {
      M = ProjectToSO3(M);
    }
    R[id] = M;
  }

  // Translations: t_j − t_i = R_i t̃_ij, weight τ: a weighted graph Laplacian, d right-hand sides.
  trip.clear();
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n, d);
  const Eigen::VectorXd ta = T_anchor.translation().head(d);
  for (const auto& e : g.edges) {
    double tau, kappa;
    ChordalWeights(e, g.dimension, &tau, &kappa);
    const Eigen::VectorXd m = (R.at(e.i) * e.T_i_j.translation()).head(d);
    const bool fi = e.i == anchor_id, fj = e.j == anchor_id;
    const int i = fi ? -1 : index.at(e.i), j = fj ? -1 : index.at(e.j);
    if (!fi) trip.emplace_back(i, i, tau);
    if (!fj) trip.emplace_back(j, j, tau);
    if (!fi && !fj) {
      trip.emplace_back(i, j, -tau);
      trip.emplace_back(j, i, -tau);
    }
    if (!fj) b.row(j) += tau * (m + (fi ? ta : Eigen::VectorXd::Zero(d))).transpose();
    if (!fi) b.row(i) -= tau * (m - (fj ? ta : Eigen::VectorXd::Zero(d))).transpose();
  }
  Eigen::SparseMatrix<double> L(n, n);
  L.setFromTriplets(trip.begin(), trip.end());
  for (int k = 0; k < n; ++k) L.coeffRef(k, k) += 1e-9;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> lsolver(L);
  const Eigen::MatrixXd t = lsolver.solve(b);
  std::map<int, Eigen::Isometry3d> out;
  out[anchor_id] = T_anchor;
  for (const auto& [id, k] : index) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R.at(id);
    T.translation().head(d) = t.row(k).transpose();
    out[id] = T;
  }
  return out;
}

}  // namespace tofslam::backend
