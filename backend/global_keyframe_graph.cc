#include "backend/global_keyframe_graph.h"

#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "backend/ceres_problem_parts.h"
#include "backend/dead_reckoning.h"
#include "backend/landmark_factors.h"
#include "backend/loop_closure_factors.h"
#include "backend/pose_factors.h"

namespace tofslam::backend {

struct GlobalKeyframeGraph::Impl {
  Impl(const EstimatorOptions& o, const GlobalGraphConfig& c)
      : options(o), config(c), problem(ProblemOptions()) {}

  EstimatorOptions options;
  GlobalGraphConfig config;
  ceres::EigenQuaternionManifold quaternion_manifold;
  ceres::Problem problem;
  std::map<int64_t, std::unique_ptr<PoseBlock>> poses;
  int64_t last_id = -1;
  std::map<int, std::unique_ptr<PoseBlock>> tags;  // unknown tags: T_world_tag variables
  std::vector<LoopConstraint> loops;
  std::vector<std::unique_ptr<double>> switches;
  std::vector<ceres::ResidualBlockId> landmark_residuals;
  // Per keyframe: its wheel increment's factor and measurement, and the keyframe before it.
  struct Odometry {
    ceres::ResidualBlockId residual = nullptr;
    RelativePoseMeasurement measurement;
    int64_t prev_id = 0;
    bool faulty = false;
  };
  std::map<int64_t, Odometry> odometry;
  OdometryCalibrationBlock calibration;  // when window.estimate_odometry_calibration
  EstimatorStats stats;
  int solves = 0;

  void AddPoseBlocks(PoseBlock* p) {
    problem.AddParameterBlock(p->t, 3);
    problem.AddParameterBlock(p->q, 4, &quaternion_manifold);
  }

  void AddLandmarks(const KeyframeMeasurements& m, PoseBlock* pose) {
    const WindowConfig& wc = options.window;
    for (const LandmarkObservation& obs : m.landmarks) {
      if (const Landmark* tag = options.landmarks.Find(obs.tag_id)) {
        landmark_residuals.push_back(
            problem.AddResidualBlock(KnownTagFactor::Create(options.T_base_cam, obs.T_cam_tag,
                                                            obs.information, tag->T_world_tag),
                                     MakeLoss(wc.landmark_loss), pose->t, pose->q));
      } else {
        auto it = tags.find(obs.tag_id);
        if (it == tags.end()) {
          auto v = std::make_unique<PoseBlock>();
          v->Set(Orthonormalized(pose->Get() * options.T_base_cam * obs.T_cam_tag));
          AddPoseBlocks(v.get());
          it = tags.emplace(obs.tag_id, std::move(v)).first;
        }
        landmark_residuals.push_back(problem.AddResidualBlock(
            TagLandmarkFactor::Create(options.T_base_cam, obs.T_cam_tag, obs.information),
            MakeLoss(wc.landmark_loss), pose->t, pose->q, it->second->t, it->second->q));
      }
      ++stats.factors["landmark"];
    }
    for (const RangeBearingObservation& obs : m.range_bearing) {
      auto it = options.point_landmarks.find(obs.landmark_id);
      if (it == options.point_landmarks.end()) continue;
      landmark_residuals.push_back(problem.AddResidualBlock(
          RangeBearingFactor::Create(it->second, obs.range_m, obs.bearing_rad, obs.sigma_range_m,
                                     obs.sigma_bearing_rad),
          MakeLoss(wc.landmark_loss), pose->t, pose->q));
      ++stats.factors["range_bearing"];
    }
  }

  // The window's relative factors (SlidingWindowSmoother::Impl::Add), without gating.
  void AddRelative(const KeyframeMeasurements& m, int64_t prev_id, PoseBlock* prev,
                   PoseBlock* cur) {
    const WindowConfig& wc = options.window;
    if (m.odometry.has_value()) {
      odometry[m.keyframe_id] = {
          AddOdometryFactor(&problem, *m.odometry, prev, cur,
                            wc.estimate_odometry_calibration ? &calibration : nullptr),
          *m.odometry, prev_id};
      ++stats.factors["odometry"];
    }
    if (m.icp.has_value()) {
      problem.AddResidualBlock(RelativePoseFactor::Create(m.icp->T_a_b, m.icp->information),
                               MakeLoss(wc.icp_loss), prev->t, prev->q, cur->t, cur->q);
      ++stats.factors["icp"];
    }
    if (!m.odometry.has_value() && !m.icp.has_value()) {
      problem.AddResidualBlock(
          RelativePoseFactor::Create(Eigen::Isometry3d::Identity(), DiagonalInformation(1.0, 1.0)),
          nullptr, prev->t, prev->q, cur->t, cur->q);
    }
  }

  int RemoveLandmarkOutliers() {
    int removed = 0;
    std::vector<ceres::ResidualBlockId> kept;
    for (ceres::ResidualBlockId id : landmark_residuals) {
      std::vector<double*> params;
      problem.GetParameterBlocksForResidualBlock(id, &params);
      const ceres::CostFunction* cost = problem.GetCostFunctionForResidualBlock(id);
      Eigen::VectorXd r(cost->num_residuals());
      cost->Evaluate(params.data(), r.data(), nullptr);
      const double gate =
          r.size() == 2 ? options.window.range_bearing_gate_chi2 : options.window.tag_gate_chi2;
      if (!(r.squaredNorm() <= gate)) {
        problem.RemoveResidualBlock(id);
        ++stats.rejections["global_landmark_chi2"];
        ++removed;
      } else {
        kept.push_back(id);
      }
    }
    landmark_residuals.swap(kept);
    return removed;
  }

  ceres::Solver::Summary Solve(const GlobalKeyframeGraph::Budget& budget) {
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    so.max_num_iterations = budget.max_iterations;
    so.max_solver_time_in_seconds = budget.max_solve_time_s;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    for (auto& [id, p] : poses) Eigen::Map<Eigen::Quaterniond>(p->q).normalize();
    return summary;
  }
};

GlobalKeyframeGraph::GlobalKeyframeGraph(const EstimatorOptions& options,
                                         const GlobalGraphConfig& config)
    : impl_(std::make_unique<Impl>(options, config)) {
  if (auto e = config.Validate(); !e.empty()) throw std::invalid_argument("global graph: " + e);
}
GlobalKeyframeGraph::~GlobalKeyframeGraph() = default;

void GlobalKeyframeGraph::AddKeyframe(const KeyframeMeasurements& m,
                                      const Eigen::Isometry3d& guess) {
  Impl& g = *impl_;
  auto p = std::make_unique<PoseBlock>();
  PoseBlock* cur = p.get();
  const WindowConfig& wc = g.options.window;
  if (g.poses.empty()) {
    bool from_landmark = false;
    const Eigen::Isometry3d T0 = InitialPose(g.options, m, &from_landmark);
    cur->Set(T0);
    g.AddPoseBlocks(cur);
    const Matrix6d info =
        from_landmark ? DiagonalInformation(wc.landmark_init_sigma_m, wc.landmark_init_sigma_rad)
                      : DiagonalInformation(wc.first_pose_sigma_m, wc.first_pose_sigma_rad);
    g.problem.AddResidualBlock(PosePriorFactor::Create(T0, info), nullptr, cur->t, cur->q);
    ++g.stats.factors["prior"];
  } else {
    cur->Set(Orthonormalized(guess));
    g.AddPoseBlocks(cur);
    g.AddRelative(m, g.last_id, g.poses.at(g.last_id).get(), cur);
  }
  if (wc.planar_prior) {
    g.problem.AddResidualBlock(
        PlanarPriorFactor::Create(wc.planar_sigma_z_m, wc.planar_sigma_tilt_rad), nullptr, cur->t,
        cur->q);
  }
  g.AddLandmarks(m, cur);
  g.last_id = m.keyframe_id;
  g.poses[m.keyframe_id] = std::move(p);
}

bool GlobalKeyframeGraph::HasKeyframe(int64_t id) const { return impl_->poses.count(id) > 0; }

int GlobalKeyframeGraph::AddLoop(const LoopConstraint& loop) {
  Impl& g = *impl_;
  PoseBlock* a = g.poses.at(loop.keyframe_a).get();
  PoseBlock* b = g.poses.at(loop.keyframe_b).get();
  g.switches.push_back(std::make_unique<double>(1.0));
  double* s = g.switches.back().get();
  g.problem.AddParameterBlock(s, 1);
  g.problem.SetParameterLowerBound(s, 0, 0.0);
  g.problem.SetParameterUpperBound(s, 0, 1.0);
  g.problem.AddResidualBlock(SwitchableLoopFactor::Create(loop.T_a_b, loop.information), nullptr,
                             a->t, a->q, b->t, b->q, s);
  g.problem.AddResidualBlock(SwitchPriorFactor::Create(g.config.switch_prior_sigma), nullptr, s);
  g.loops.push_back(loop);
  ++g.stats.factors["loop"];
  return static_cast<int>(g.loops.size()) - 1;
}

int GlobalKeyframeGraph::MarkOdometryFault(const OdometryFault& fault) {
  Impl& g = *impl_;
  const double k = g.config.odometry_fault_variance_factor;
  if (k == 0) return 0;
  int changed = 0;
  for (auto it = g.odometry.upper_bound(fault.after_keyframe);
       it != g.odometry.end() && it->first <= fault.through_keyframe; ++it) {
    Impl::Odometry& o = it->second;
    if (o.faulty) continue;
    g.problem.RemoveResidualBlock(o.residual);
    RelativePoseMeasurement weak = o.measurement;
    weak.information /= k;
    weak.calibration_jacobian.setZero();  // a faulty increment says nothing about calibration
    o.residual = AddOdometryFactor(&g.problem, weak, g.poses.at(o.prev_id).get(),
                                   g.poses.at(it->first).get(), nullptr);
    o.faulty = true;
    ++changed;
  }
  g.stats.factors["odometry_faulty"] += changed;
  return changed;
}

GlobalSolveSummary GlobalKeyframeGraph::Optimize() {
  const GlobalGraphConfig& c = impl_->config;
  return Optimize({c.max_iterations, c.max_solve_time_s, c.landmark_outlier_rounds});
}

GlobalSolveSummary GlobalKeyframeGraph::Optimize(const Budget& budget) {
  Impl& g = *impl_;
  GlobalSolveSummary out;
  if (g.poses.empty()) return out;
  const auto start = std::chrono::steady_clock::now();
  ceres::Solver::Summary s = g.Solve(budget);
  out.initial_cost = s.initial_cost;
  out.iterations = static_cast<int>(s.iterations.size());
  for (int round = 0; round < budget.landmark_outlier_rounds; ++round) {
    const int removed = g.RemoveLandmarkOutliers();
    out.landmark_outliers_removed += removed;
    if (removed == 0) break;
    s = g.Solve(budget);
    out.iterations += static_cast<int>(s.iterations.size());
  }
  out.final_cost = s.final_cost;
  out.solved = s.IsSolutionUsable();
  out.switches = Switches();
  out.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  g.stats.solve_ms.push_back(out.solve_ms);
  ++g.solves;
  return out;
}

std::map<int64_t, Eigen::Isometry3d> GlobalKeyframeGraph::Poses() const {
  std::map<int64_t, Eigen::Isometry3d> out;
  for (const auto& [id, p] : impl_->poses) out[id] = p->Get();
  return out;
}

Eigen::Isometry3d GlobalKeyframeGraph::Pose(int64_t id) const {
  auto it = impl_->poses.find(id);
  return it == impl_->poses.end() ? Eigen::Isometry3d::Identity() : it->second->Get();
}

const std::vector<LoopConstraint>& GlobalKeyframeGraph::loops() const { return impl_->loops; }

std::vector<double> GlobalKeyframeGraph::Switches() const {
  std::vector<double> out;
  for (const auto& s : impl_->switches) out.push_back(*s);
  return out;
}

int GlobalKeyframeGraph::num_keyframes() const { return static_cast<int>(impl_->poses.size()); }
int GlobalKeyframeGraph::num_solves() const { return impl_->solves; }
EstimatorStats GlobalKeyframeGraph::Stats() const {
  EstimatorStats s = impl_->stats;
  s.odometry_calibration = impl_->calibration.Estimate();
  return s;
}

}  // namespace tofslam::backend
