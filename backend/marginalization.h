// Marginalization for the sliding window: linearize the residual blocks attached to the blocks to
// drop, eliminate those blocks by a Schur complement, and keep what they said about the rest as a
// linear prior
//   r(x) = r0 + J (x ⊟ x0)        (x0: fixed linearization point; ⊟ in the manifold's tangent)
// so that ½|r|² = ½ dxᵀ H* dx + b*ᵀ dx + const with H* = H_rr − H_rm H_mm⁻¹ H_mr and
// b* = b_r − H_rm H_mm⁻¹ b_m. Tangents follow ceres::EigenQuaternionManifold (δ is half the
// rotation vector, applied on the left: q = [cos|δ|, sin|δ| δ/|δ|] ⊗ q0), blocks without a manifold
// are additive. Which is which comes from each block's manifold in the problem (any other
// manifold is a programming error: std::logic_error).
#pragma once

#include <ceres/cost_function.h>
#include <ceres/problem.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace tofslam::backend {

// A dense linear system over parameter blocks in tangent coordinates.
struct LinearizedSystem {
  std::vector<double*> blocks;  // in column order
  std::vector<int> offsets;     // tangent offset of each block
  std::vector<int> tangent_sizes;
  std::vector<int> ambient_sizes;
  std::vector<bool> quaternion;  // the block has an EigenQuaternionManifold (else Euclidean)
  Eigen::MatrixXd H;             // Σ Jᵀ J
  Eigen::VectorXd b;             // Σ Jᵀ r
  int Dim() const { return static_cast<int>(H.rows()); }
  int IndexOf(const double* block) const;  // -1 when absent
};

// Linearizes `residuals` of `problem` at the current parameter values. Blocks of `leading` come
// first (in that order), the others follow in the order they are met. Constant blocks are left
// out. Robust losses are applied as a sqrt(ρ') reweighting of residual and Jacobian.
LinearizedSystem Linearize(const ceres::Problem& problem,
                           const std::vector<ceres::ResidualBlockId>& residuals,
                           const std::vector<double*>& leading);

// Jacobian of the residual block in the tangent space of its (non-constant) parameter blocks:
// whitened residual r (loss not applied) and J with columns ordered like `system`.
bool TangentJacobian(const ceres::Problem& problem, ceres::ResidualBlockId id,
                     const LinearizedSystem& system, Eigen::VectorXd* residual, Eigen::MatrixXd* J);
// The same for a cost function not (yet) in the problem, over blocks that are in it.
bool TangentJacobian(const ceres::Problem& problem, const ceres::CostFunction& cost,
                     const std::vector<double*>& params, const LinearizedSystem& system,
                     Eigen::VectorXd* residual, Eigen::MatrixXd* J);

// The linear prior described above.
class MarginalizationPrior : public ceres::CostFunction {
 public:
  // blocks/ambient sizes/quaternion flags as in `system` after elimination; J and r0 in those
  // tangent coordinates.
  MarginalizationPrior(std::vector<double*> blocks, std::vector<int> ambient_sizes,
                       std::vector<bool> quaternion, std::vector<int> offsets, Eigen::MatrixXd J,
                       Eigen::VectorXd r0);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
  const std::vector<double*>& blocks() const { return blocks_; }
  // Re-expresses the prior after every block it constrains was moved rigidly in the world frame
  // (x_new = T_new_old x_old; quaternion blocks are world orientations, Euclidean 3-blocks world
  // translations unless listed in `unmoved` (calibration offsets), other blocks do not move): x0
  // moves the same way and J is rotated so that J dx is unchanged.
  void ApplyRigidCorrection(const Eigen::Isometry3d& T_new_old,
                            const std::vector<const double*>& unmoved = {});

 private:
  std::vector<double*> blocks_;
  std::vector<int> ambient_sizes_;
  std::vector<bool> quaternion_;
  std::vector<int> offsets_;
  std::vector<Eigen::VectorXd> x0_;
  Eigen::MatrixXd J_;
  Eigen::VectorXd r0_;
};

// Eliminates the first `num_marginalized_blocks` blocks of `system` (Schur complement) and returns
// the prior over the remaining blocks, or nullptr when nothing informative remains.
MarginalizationPrior* MarginalizeLeadingBlocks(const LinearizedSystem& system,
                                               int num_marginalized_blocks);

}  // namespace tofslam::backend
