#include "backend/marginalization.h"

#include <ceres/loss_function.h>
#include <ceres/manifold.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace tofslam::backend {
namespace {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Evaluates one residual block: whitened residual and ambient Jacobians (row-major, Ceres layout).
bool EvaluateCost(const ceres::Problem& problem, const ceres::CostFunction* cost,
                  const std::vector<double*>* params, Eigen::VectorXd* r,
                  std::vector<RowMajorMatrix>* J_ambient) {
  const int m = cost->num_residuals();
  r->resize(m);
  J_ambient->resize(params->size());
  std::vector<double*> jac_ptrs(params->size());
  for (size_t i = 0; i < params->size(); ++i) {
    (*J_ambient)[i].resize(m, problem.ParameterBlockSize((*params)[i]));
    jac_ptrs[i] = (*J_ambient)[i].data();
  }
  return cost->Evaluate(params->data(), r->data(), jac_ptrs.data()) && r->allFinite();
}

bool EvaluateBlock(const ceres::Problem& problem, ceres::ResidualBlockId id,
                   std::vector<double*>* params, Eigen::VectorXd* r,
                   std::vector<RowMajorMatrix>* J_ambient) {
  problem.GetParameterBlocksForResidualBlock(id, params);
  return EvaluateCost(problem, problem.GetCostFunctionForResidualBlock(id), params, r, J_ambient);
}

// Ambient -> tangent Jacobian of one block: J_amb * PlusJacobian(x).
Eigen::MatrixXd ToTangent(const ceres::Problem& problem, double* block,
                          const RowMajorMatrix& J_amb) {
  const ceres::Manifold* manifold = problem.GetManifold(block);
  if (manifold == nullptr) return J_amb;
  RowMajorMatrix plus(manifold->AmbientSize(), manifold->TangentSize());
  manifold->PlusJacobian(block, plus.data());
  return J_amb * plus;
}

}  // namespace

int LinearizedSystem::IndexOf(const double* block) const {
  for (size_t i = 0; i < blocks.size(); ++i)
    if (blocks[i] == block) return static_cast<int>(i);
  return -1;
}

LinearizedSystem Linearize(const ceres::Problem& problem,
                           const std::vector<ceres::ResidualBlockId>& residuals,
                           const std::vector<double*>& leading) {
  LinearizedSystem sys;
  int dim = 0;
  auto add_block = [&](double* block) {
    if (sys.IndexOf(block) >= 0 || problem.IsParameterBlockConstant(block)) return;
    sys.blocks.push_back(block);
    sys.offsets.push_back(dim);
    const int ts = problem.ParameterBlockTangentSize(block);
    const ceres::Manifold* manifold = problem.GetManifold(block);
    const bool quaternion =
        dynamic_cast<const ceres::EigenQuaternionManifold*>(manifold) != nullptr;
    if (manifold != nullptr && !quaternion) {
      throw std::logic_error(
          "marginalization: a parameter block with a manifold other than "
          "EigenQuaternionManifold");
    }
    sys.tangent_sizes.push_back(ts);
    sys.ambient_sizes.push_back(problem.ParameterBlockSize(block));
    sys.quaternion.push_back(quaternion);
    dim += ts;
  };
  for (double* block : leading) add_block(block);
  std::vector<double*> params;
  for (ceres::ResidualBlockId id : residuals) {
    problem.GetParameterBlocksForResidualBlock(id, &params);
    for (double* block : params) add_block(block);
  }
  sys.H = Eigen::MatrixXd::Zero(dim, dim);
  sys.b = Eigen::VectorXd::Zero(dim);
  Eigen::VectorXd r;
  std::vector<RowMajorMatrix> J_amb;
  for (ceres::ResidualBlockId id : residuals) {
    if (!EvaluateBlock(problem, id, &params, &r, &J_amb)) continue;
    // Robust loss: first-order reweighting by sqrt(ρ'(s)) of residual and Jacobian.
    double w = 1.0;
    if (const ceres::LossFunction* loss = problem.GetLossFunctionForResidualBlock(id)) {
      double rho[3];
      loss->Evaluate(r.squaredNorm(), rho);
      w = std::sqrt(std::max(rho[1], 0.0));
    }
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(r.size(), dim);
    for (size_t i = 0; i < params.size(); ++i) {
      const int idx = sys.IndexOf(params[i]);
      if (idx < 0) continue;  // constant block
      J.middleCols(sys.offsets[idx], sys.tangent_sizes[idx]) =
          ToTangent(problem, params[i], J_amb[i]);
    }
    J *= w;
    r *= w;
    sys.H.noalias() += J.transpose() * J;
    sys.b.noalias() += J.transpose() * r;
  }
  return sys;
}

bool TangentJacobian(const ceres::Problem& problem, ceres::ResidualBlockId id,
                     const LinearizedSystem& system, Eigen::VectorXd* residual,
                     Eigen::MatrixXd* J) {
  std::vector<double*> params;
  problem.GetParameterBlocksForResidualBlock(id, &params);
  return TangentJacobian(problem, *problem.GetCostFunctionForResidualBlock(id), params, system,
                         residual, J);
}

bool TangentJacobian(const ceres::Problem& problem, const ceres::CostFunction& cost,
                     const std::vector<double*>& params, const LinearizedSystem& system,
                     Eigen::VectorXd* residual, Eigen::MatrixXd* J) {
  std::vector<RowMajorMatrix> J_amb;
  if (!EvaluateCost(problem, &cost, &params, residual, &J_amb)) return false;
  *J = Eigen::MatrixXd::Zero(residual->size(), system.Dim());
  for (size_t i = 0; i < params.size(); ++i) {
    const int idx = system.IndexOf(params[i]);
    if (idx < 0) continue;
    J->middleCols(system.offsets[idx], system.tangent_sizes[idx]) =
        ToTangent(problem, params[i], J_amb[i]);
  }
  return true;
}

MarginalizationPrior::MarginalizationPrior(std::vector<double*> blocks,
                                           std::vector<int> ambient_sizes,
                                           std::vector<bool> quaternion, std::vector<int> offsets,
                                           Eigen::MatrixXd J, Eigen::VectorXd r0)
    : blocks_(std::move(blocks)),
      ambient_sizes_(std::move(ambient_sizes)),
      quaternion_(std::move(quaternion)),
      offsets_(std::move(offsets)),
      J_(std::move(J)),
      r0_(std::move(r0)) {
  set_num_residuals(static_cast<int>(r0_.size()));
  for (size_t i = 0; i < blocks_.size(); ++i) {
    mutable_parameter_block_sizes()->push_back(ambient_sizes_[i]);
    x0_.push_back(Eigen::Map<const Eigen::VectorXd>(blocks_[i], ambient_sizes_[i]));
  }
}

bool MarginalizationPrior::Evaluate(double const* const* parameters, double* residuals,
                                    double** jacobians) const {
  Eigen::VectorXd dx(J_.cols());
  std::vector<Eigen::Matrix<double, 3, 4>> D(blocks_.size());
  std::vector<double> signs(blocks_.size(), 1.0);
  for (size_t i = 0; i < blocks_.size(); ++i) {
    const double* x = parameters[i];
    if (quaternion_[i]) {
      // Quaternion block: dx = vec(q ⊗ q0⁻¹), which is linear in q: D = [pw I − [pv]×, pv] with
      // p = q0⁻¹ (columns x y z w, Eigen's memory order); first order equal to the tangent of
      // EigenQuaternionManifold at q0.
      const Eigen::Quaterniond q(x[3], x[0], x[1], x[2]);
      const Eigen::Quaterniond q0(x0_[i][3], x0_[i][0], x0_[i][1], x0_[i][2]);
      const Eigen::Quaterniond p = q0.conjugate();
      const Eigen::Quaterniond e = q * p;
      signs[i] = e.w() < 0 ? -1.0 : 1.0;
      dx.segment<3>(offsets_[i]) = signs[i] * e.vec();
      Eigen::Matrix3d skew;
      skew << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
      D[i].leftCols<3>() = p.w() * Eigen::Matrix3d::Identity() - skew;
      D[i].col(3) = p.vec();
      D[i] *= signs[i];
    } else {
      for (int k = 0; k < ambient_sizes_[i]; ++k) dx(offsets_[i] + k) = x[k] - x0_[i][k];
    }
  }
  Eigen::Map<Eigen::VectorXd> r(residuals, num_residuals());
  r = r0_ + J_ * dx;
  if (jacobians != nullptr) {
    for (size_t i = 0; i < blocks_.size(); ++i) {
      if (jacobians[i] == nullptr) continue;
      Eigen::Map<RowMajorMatrix> Ji(jacobians[i], num_residuals(), ambient_sizes_[i]);
      if (quaternion_[i]) {
        Ji = J_.middleCols<3>(offsets_[i]) * D[i];
      } else {
        Ji = J_.middleCols(offsets_[i], ambient_sizes_[i]);
      }
    }
  }
  return true;
}

void MarginalizationPrior::ApplyRigidCorrection(const Eigen::Isometry3d& T_new_old,
                                                const std::vector<const double*>& unmoved) {
  const Eigen::Matrix3d R = T_new_old.linear();
  const Eigen::Quaterniond q_c(R);
  for (size_t i = 0; i < blocks_.size(); ++i) {
    // Translations: dx_new = R dx_old. Orientations: vec(q q0⁻¹) is rotated by R as well.
    // Other blocks (not positions or orientations) do not move with the world.
    if (!quaternion_[i] && ambient_sizes_[i] != 3) continue;
    if (std::find(unmoved.begin(), unmoved.end(), blocks_[i]) != unmoved.end()) continue;
    J_.middleCols<3>(offsets_[i]) = J_.middleCols<3>(offsets_[i]) * R.transpose();
    if (quaternion_[i]) {
      const Eigen::Quaterniond q0(x0_[i][3], x0_[i][0], x0_[i][1], x0_[i][2]);
      const Eigen::Quaterniond q = (q_c * q0).normalized();
      x0_[i] << q.x(), q.y(), q.z(), q.w();
    } else {
      x0_[i] = R * x0_[i] + T_new_old.translation();
    }
  }
}

MarginalizationPrior* MarginalizeLeadingBlocks(const LinearizedSystem& sys,
                                               int num_marginalized_blocks) {
  if (num_marginalized_blocks >= static_cast<int>(sys.blocks.size())) return nullptr;
  const int m = sys.offsets[num_marginalized_blocks];
  const int n = sys.Dim() - m;
  const Eigen::MatrixXd Hmm =
      0.5 * (sys.H.topLeftCorner(m, m) + sys.H.topLeftCorner(m, m).transpose());
  // Pseudo-inverse of H_mm: directions the dropped blocks never constrained carry no information.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig_m(Hmm);
  const double tol_m = std::max(1e-12, 1e-10 * eig_m.eigenvalues().cwiseAbs().maxCoeff());
  Eigen::VectorXd inv = eig_m.eigenvalues();
  for (int i = 0; i < inv.size(); ++i) inv(i) = inv(i) > tol_m ? 1.0 / inv(i) : 0.0;
  const Eigen::MatrixXd Hmm_inv =
      eig_m.eigenvectors() * inv.asDiagonal() * eig_m.eigenvectors().transpose();
  const Eigen::MatrixXd Hrm = sys.H.bottomLeftCorner(n, m);
  Eigen::MatrixXd Hs = sys.H.bottomRightCorner(n, n) - Hrm * Hmm_inv * Hrm.transpose();
  const Eigen::VectorXd bs = sys.b.tail(n) - Hrm * Hmm_inv * sys.b.head(m);
  Hs = 0.5 * (Hs + Hs.transpose());
  // H* = V Λ Vᵀ  ->  J = Λ^½ Vᵀ, r0 = Λ^-½ Vᵀ b* (rows for informative directions only).
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Hs);
  const double tol = std::max(1e-12, 1e-9 * eig.eigenvalues().cwiseAbs().maxCoeff());
  std::vector<int> keep;
  for (int i = 0; i < n; ++i)
    if (eig.eigenvalues()(i) > tol) keep.push_back(i);
  if (keep.empty()) return nullptr;
  Eigen::MatrixXd J(keep.size(), n);
  Eigen::VectorXd r0(keep.size());
  for (size_t k = 0; k < keep.size(); ++k) {
    const double lambda = eig.eigenvalues()(keep[k]);
    const Eigen::VectorXd v = eig.eigenvectors().col(keep[k]);
    J.row(k) = std::sqrt(lambda) * v.transpose();
    r0(k) = v.dot(bs) / std::sqrt(lambda);
  }
  std::vector<double*> blocks(sys.blocks.begin() + num_marginalized_blocks, sys.blocks.end());
  std::vector<int> ambient(sys.ambient_sizes.begin() + num_marginalized_blocks,
                           sys.ambient_sizes.end());
  std::vector<bool> quaternion(sys.quaternion.begin() + num_marginalized_blocks,
                               sys.quaternion.end());
  std::vector<int> offsets;
  for (size_t i = num_marginalized_blocks; i < sys.blocks.size(); ++i)
    offsets.push_back(sys.offsets[i] - m);
  return new MarginalizationPrior(std::move(blocks), std::move(ambient), std::move(quaternion),
                                  std::move(offsets), std::move(J), std::move(r0));
}

}  // namespace tofslam::backend
