#include "backend/pose_graph_optimizer.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <Eigen/Eigenvalues>
#include <array>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "backend/chordal_initialization.h"
#include "backend/pose_factors.h"

namespace tofslam::backend {
namespace {

// 2D g2o error: e = [R̃ᵀ(R_iᵀ(t_j − t_i) − t̃); wrap(θ_j − θ_i − θ̃)], whitened by sqrt(Ω).
struct Se2Chi2Factor {
  Se2Chi2Factor(const Eigen::Vector3d& z, const Eigen::Matrix3d& sqrt_info) : z(z), L(sqrt_info) {}
  template <typename T>
  bool operator()(const T* pi, const T* ti, const T* pj, const T* tj, T* r) const {
    using std::atan2;
    using std::cos;
    using std::sin;
    const T dx = pj[0] - pi[0], dy = pj[1] - pi[1];
    const T ci = cos(ti[0]), si = sin(ti[0]);
    const T lx = ci * dx + si * dy, ly = -si * dx + ci * dy;
    const T cz = T(std::cos(z.z())), sz = T(std::sin(z.z()));
    const T ex = lx - T(z.x()), ey = ly - T(z.y());
    const T dth = tj[0] - ti[0] - T(z.z());
    Eigen::Matrix<T, 3, 1> e(cz * ex + sz * ey, -sz * ex + cz * ey, atan2(sin(dth), cos(dth)));
    Eigen::Map<Eigen::Matrix<T, 3, 1>> rm(r);
    rm = L.cast<T>() * e;
    return true;
  }
  const Eigen::Vector3d z;
  const Eigen::Matrix3d L;
};

// 2D chordal: [√κ vec(R_j − R_i R̃); √τ (t_j − t_i − R_i t̃)].
struct Se2ChordalFactor {
  Se2ChordalFactor(const Eigen::Vector3d& z, double tau, double kappa)
      : z(z), st(std::sqrt(tau)), sk(std::sqrt(kappa)) {}
  template <typename T>
  bool operator()(const T* pi, const T* ti, const T* pj, const T* tj, T* r) const {
    using std::cos;
    using std::sin;
    const T ci = cos(ti[0]), si = sin(ti[0]), cj = cos(tj[0]), sj = sin(tj[0]);
    const T cz = T(std::cos(z.z())), sz = T(std::sin(z.z()));
    // R_i R̃ = rotation by θ_i + θ̃.
    const T c = ci * cz - si * sz, s = si * cz + ci * sz;
    r[0] = T(sk) * (cj - c);
    r[1] = T(sk) * (-sj + s);
    r[2] = T(sk) * (sj - s);
    r[3] = T(sk) * (cj - c);
    r[4] = T(st) * (pj[0] - pi[0] - (ci * T(z.x()) - si * T(z.y())));
    r[5] = T(st) * (pj[1] - pi[1] - (si * T(z.x()) + ci * T(z.y())));
    return true;
  }
  const Eigen::Vector3d z;
  const double st, sk;
};

// 3D chordal on (t, q) blocks.
struct Se3ChordalFactor {
  Se3ChordalFactor(const Eigen::Isometry3d& z, double tau, double kappa)
      : R(z.linear()), t(z.translation()), st(std::sqrt(tau)), sk(std::sqrt(kappa)) {}
  template <typename T>
  bool operator()(const T* pi, const T* qi, const T* pj, const T* qj, T* r) const {
    const Eigen::Matrix<T, 3, 3> Ri =
        Eigen::Map<const Eigen::Quaternion<T>>(qi).normalized().toRotationMatrix();
    const Eigen::Matrix<T, 3, 3> Rj =
        Eigen::Map<const Eigen::Quaternion<T>>(qj).normalized().toRotationMatrix();
    const Eigen::Matrix<T, 3, 3> dR = Rj - Ri * R.cast<T>();
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) r[3 * c + k] = T(sk) * dR(k, c);
    Eigen::Map<const Eigen::Matrix<T, 3, 1>> ti(pi), tj(pj);
    const Eigen::Matrix<T, 3, 1> dt = tj - ti - Ri * t.cast<T>();
    for (int k = 0; k < 3; ++k) r[9 + k] = T(st) * dt(k);
    return true;
  }
  const Eigen::Matrix3d R;
  const Eigen::Vector3d t;
  const double st, sk;
};

Eigen::Matrix3d Sqrt3(const Eigen::Matrix3d& I) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (I + I.transpose()));
  return eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
}

}  // namespace

const char* PoseGraphCostName(PoseGraphCost cost) {
  return cost == PoseGraphCost::kChi2 ? "chi2" : "chordal";
}

const char* PoseGraphInitName(PoseGraphInit init) {
  return init == PoseGraphInit::kChordal ? "chordal" : "file";
}

std::string PoseGraphOptions::Validate() const {
  if (max_iterations < 0) return "max_iterations: must be >= 0";
  return "";
}

namespace {

// Parameter blocks per vertex: 2D (x, y) + theta; 3D t + q (x y z w).
using VertexParameters = std::map<int, std::array<double, 7>>;

VertexParameters ToParameters(const std::map<int, Eigen::Isometry3d>& poses, int dimension) {
  VertexParameters x;
  for (const auto& [id, T] : poses) {
    if (dimension == 2) {
      const Eigen::Vector3d p = Se3ToSe2(T);
      x[id] = {p.x(), p.y(), p.z(), 0, 0, 0, 0};
    } else {
      const Eigen::Quaterniond q(T.linear());
      const Eigen::Vector3d t = T.translation();
      x[id] = {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
    }
  }
  return x;
}

std::map<int, Eigen::Isometry3d> FromParameters(const VertexParameters& x, int dimension) {
  std::map<int, Eigen::Isometry3d> poses;
  for (const auto& [id, v] : x) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    if (dimension == 2) {
      T = Se2ToSe3(v[0], v[1], WrapAngle(v[2]));
    } else {
      T.linear() = Eigen::Quaterniond(v[6], v[3], v[4], v[5]).normalized().toRotationMatrix();
      T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    }
    poses[id] = T;
  }
  return poses;
}

// The edge's factor: chi2 (its information) or chordal (isotropic weights tau, kappa).
void AddEdgeFactor(const PoseGraphEdge& e, int dimension, bool chi2, VertexParameters* x,
                   ceres::Manifold* quaternion, ceres::Problem* problem) {
  double* pi = (*x)[e.i].data();
  double* pj = (*x)[e.j].data();
  double tau, kappa;
  ChordalWeights(e, dimension, &tau, &kappa);
  if (dimension == 2) {
    const Eigen::Vector3d z = Se3ToSe2(e.T_i_j);
    ceres::CostFunction* f =
        chi2 ? static_cast<ceres::CostFunction*>(
                   new ceres::AutoDiffCostFunction<Se2Chi2Factor, 3, 2, 1, 2, 1>(
                       new Se2Chi2Factor(z, Sqrt3(e.information))))
             : new ceres::AutoDiffCostFunction<Se2ChordalFactor, 6, 2, 1, 2, 1>(
                   new Se2ChordalFactor(z, tau, kappa));
    problem->AddResidualBlock(f, nullptr, pi, pi + 2, pj, pj + 2);
    return;
  }
  // chi2: rotation error 2 vec(q_err), the log map to first order (exact chi2 is reported).
  ceres::CostFunction* f = chi2 ? RelativePoseFactor::Create(e.T_i_j, e.information)
                                : new ceres::AutoDiffCostFunction<Se3ChordalFactor, 12, 3, 4, 3, 4>(
                                      new Se3ChordalFactor(e.T_i_j, tau, kappa));
  problem->AddResidualBlock(f, nullptr, pi, pi + 3, pj, pj + 3);
  problem->SetManifold(pi + 3, quaternion);
  problem->SetManifold(pj + 3, quaternion);
}

ceres::Solver::Options SolverOptions(const PoseGraphOptions& options) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = options.max_iterations;
  so.max_solver_time_in_seconds = options.max_solve_time_s;
  so.function_tolerance = options.function_tolerance;
  so.gradient_tolerance = 1e-14;
  so.parameter_tolerance = 1e-12;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  return so;
}

double SecondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

// Initialization (chordal or the file's poses), one factor per edge with the first vertex held,
// Levenberg-Marquardt, and both objectives before and after.
PoseGraphResult OptimizePoseGraph(const PoseGraph& g, const PoseGraphOptions& options) {
  if (auto e = options.Validate(); !e.empty()) throw std::invalid_argument(e);
  PoseGraphResult result;
  const int anchor = g.vertices.begin()->first;
  const auto t0 = std::chrono::steady_clock::now();
  result.poses =
      options.init == PoseGraphInit::kChordal ? ChordalInitialization(g, anchor) : g.vertices;
  result.init_s = SecondsSince(t0);
  result.initial_F = ChordalObjective(g, result.poses);
  result.initial_chi2 = Chi2Objective(g, result.poses);

  VertexParameters x = ToParameters(result.poses, g.dimension);
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::EigenQuaternionManifold quaternion;
  for (const auto& e : g.edges)
    AddEdgeFactor(e, g.dimension, options.cost == PoseGraphCost::kChi2, &x, &quaternion, &problem);
  double* a = x[anchor].data();
  problem.SetParameterBlockConstant(a);
  problem.SetParameterBlockConstant(a + (g.dimension == 2 ? 2 : 3));

  ceres::Solver::Summary summary;
  const auto t1 = std::chrono::steady_clock::now();
  ceres::Solve(SolverOptions(options), &problem, &summary);
  result.solve_s = SecondsSince(t1);
  result.iterations = static_cast<int>(summary.iterations.size());
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.poses = FromParameters(x, g.dimension);
  result.F = ChordalObjective(g, result.poses);
  result.chi2 = Chi2Objective(g, result.poses);
  return result;
}

}  // namespace tofslam::backend
