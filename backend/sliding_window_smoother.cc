#include "backend/sliding_window_smoother.h"

#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <deque>
#include <optional>
#include <set>

#include "backend/ceres_problem_parts.h"
#include "backend/dead_reckoning.h"
#include "backend/landmark_factors.h"
#include "backend/marginalization.h"
#include "backend/measurement_models.h"
#include "backend/pose_factors.h"
#include "backend/relocalization.h"
#include "backend/reopening_gate.h"

namespace tofslam::backend {
namespace {

// A window pose: its keyframe id and stamp, and its parameter blocks.
struct PoseVar : PoseBlock {
  int64_t id = 0;
  double stamp = 0.0;
};

}  // namespace

struct SlidingWindowSmoother::Impl {
  explicit Impl(const EstimatorOptions& o)
      : options(o),
        problem(ProblemOptions()),
        reopening_gate(o.window.gate_reopen_after),
        streak(o.window.relocalization) {}

  EstimatorOptions options;
  ceres::EigenQuaternionManifold quaternion_manifold;
  ceres::Problem problem;
  std::deque<std::unique_ptr<PoseVar>> window;
  std::map<int, std::unique_ptr<PoseVar>> tags;  // unknown tags: T_world_tag variables
  std::map<int64_t, Eigen::Isometry3d> finalized;
  std::map<int64_t, bool> reported;
  std::vector<FinalizedKeyframe> pending;
  EstimatorStats stats;
  ReopeningGate reopening_gate;  // the landmark and range-bearing gates
  // Landmark residuals with their gate (for the batch's outlier removal).
  std::vector<std::pair<ceres::ResidualBlockId, std::string>> landmark_residuals;
  OdometryCalibrationBlock calibration;  // estimated when window.estimate_odometry_calibration
  RejectionStreak streak;  // known-tag fixes rejected since the last one that passed its gate
  bool lost = false;       // a keyframe had no relative measurement and no absolute fix came since
  int64_t last_agreeing_keyframe = -1;  // the newest keyframe whose known tag passed its gate
  std::vector<OdometryFault> faults;    // found by relocalizations, not yet taken

  OdometryCalibrationBlock* Calibration() {
    return options.window.estimate_odometry_calibration ? &calibration : nullptr;
  }

  void AddPoseBlocks(PoseVar* v) {
    problem.AddParameterBlock(v->t, 3);
    problem.AddParameterBlock(v->q, 4, &quaternion_manifold);
  }

  // Innovation chi2 of a candidate factor at the current estimate: r is whitened, so the
  // innovation covariance is I + J Σ Jᵀ with Σ the window's marginal covariance of the blocks
  // (inverse of the window's Gauss-Newton Hessian).
  struct GateContext {
    bool ready = false;
    LinearizedSystem system;
    Eigen::MatrixXd covariance;
  };
  void PrepareGate(GateContext* g) {
    if (g->ready) return;
    std::vector<ceres::ResidualBlockId> all;
    problem.GetResidualBlocks(&all);
    g->system = Linearize(problem, all, {});
    const int n = g->system.Dim();
    g->covariance = (g->system.H + 1e-9 * Eigen::MatrixXd::Identity(n, n))
                        .ldlt()
                        .solve(Eigen::MatrixXd::Identity(n, n));
    g->ready = true;
  }
  double InnovationChi2(GateContext* g, const ceres::CostFunction& cost,
                        const std::vector<double*>& params) {
    PrepareGate(g);
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    if (!TangentJacobian(problem, cost, params, g->system, &r, &J))
      return std::numeric_limits<double>::infinity();
    const Eigen::MatrixXd S =
        Eigen::MatrixXd::Identity(r.size(), r.size()) + J * g->covariance * J.transpose();
    return r.dot(S.ldlt().solve(r));
  }

  // Gate decision with lock-out protection (backend/reopening_gate.h): after gate_reopen_after
  // consecutive rejections of a kind, the next observation is accepted.
  bool Accept(double chi2, double gate_chi2, const std::string& kind) {
    return reopening_gate.Decide(chi2, gate_chi2, kind, &stats.rejections) != GateDecision::kReject;
  }

  void AddLandmarks(const KeyframeMeasurements& m, PoseVar* pose, bool gate) {
    GateContext g;
    const WindowConfig& wc = options.window;
    bool any_passed = false;
    std::vector<RejectedFix> rejected;  // known tags of this keyframe that failed their gate
    std::set<int> reopened;             // of those, added anyway (gate reopened)
    for (const LandmarkObservation& obs : m.landmarks) {
      std::vector<double*> params = {pose->t, pose->q};
      ceres::CostFunction* cost = nullptr;
      if (const Landmark* tag = options.landmarks.Find(obs.tag_id)) {
        cost = KnownTagFactor::Create(options.T_base_cam, obs.T_cam_tag, obs.information,
                                      tag->T_world_tag);
      } else {
        auto it = tags.find(obs.tag_id);
        if (it == tags.end()) {
          // First sighting of an unknown tag: a new landmark variable at the observed pose.
          auto v = std::make_unique<PoseVar>();
          v->id = obs.tag_id;
          v->Set(Orthonormalized(pose->Get() * options.T_base_cam * obs.T_cam_tag));
          AddPoseBlocks(v.get());
          params.push_back(v->t);
          params.push_back(v->q);
          tags[obs.tag_id] = std::move(v);
          landmark_residuals.push_back(
              {problem.AddResidualBlock(
                   TagLandmarkFactor::Create(options.T_base_cam, obs.T_cam_tag, obs.information),
                   MakeLoss(wc.landmark_loss), params),
               "landmark"});
          ++stats.factors["landmark"];
          ++stats.factors["landmark_new"];
          continue;
        }
        params.push_back(it->second->t);
        params.push_back(it->second->q);
        cost = TagLandmarkFactor::Create(options.T_base_cam, obs.T_cam_tag, obs.information);
      }
      double chi2 = 0.0;
      if (gate) {
        chi2 = InnovationChi2(&g, *cost, params);
        const Landmark* known = options.landmarks.Find(obs.tag_id);
        if (known && chi2 <= wc.tag_gate_chi2) any_passed = true;
        if (known && !(chi2 <= wc.tag_gate_chi2)) {
          rejected.push_back(
              {m.keyframe_id, m.stamp, obs,
               BasePoseFromTag(known->T_world_tag, options.T_base_cam, obs.T_cam_tag)});
        }
        if (!Accept(chi2, wc.tag_gate_chi2, "landmark")) {
          delete cost;
          continue;
        }
        if (known && chi2 > wc.tag_gate_chi2) reopened.insert(obs.tag_id);
      }
      ceres::LossFunction* loss = MakeLoss(wc.landmark_loss);
      if (gate && chi2 > wc.tag_gate_chi2) {
        // The gate reopened: the estimate has drifted beyond its own covariance, so this
        // observation is accepted as an inlier with its covariance inflated until its chi2 equals
        // the gate (as the Kalman filter does), without the robust loss that would otherwise
        // reduce its pull to nothing.
        delete cost;
        const Matrix6d inflated = obs.information * (wc.tag_gate_chi2 / chi2);
        const Landmark* tag = options.landmarks.Find(obs.tag_id);
        cost = tag ? KnownTagFactor::Create(options.T_base_cam, obs.T_cam_tag, inflated,
                                            tag->T_world_tag)
                   : TagLandmarkFactor::Create(options.T_base_cam, obs.T_cam_tag, inflated);
        delete loss;
        loss = nullptr;
      }
      landmark_residuals.push_back({problem.AddResidualBlock(cost, loss, params), "landmark"});
      ++stats.factors["landmark"];
      if (options.landmarks.Find(obs.tag_id))
        lost = false;  // an absolute fix anchors the window again
    }
    if (gate) UpdateStreak(m.keyframe_id, any_passed, rejected, reopened);
    for (const RangeBearingObservation& obs : m.range_bearing) {
      auto it = options.point_landmarks.find(obs.landmark_id);
      if (it == options.point_landmarks.end()) {
        ++stats.rejections["range_bearing_unknown_id"];
        continue;
      }
      ceres::CostFunction* cost = RangeBearingFactor::Create(
          it->second, obs.range_m, obs.bearing_rad, obs.sigma_range_m, obs.sigma_bearing_rad);
      const std::vector<double*> params = {pose->t, pose->q};
      if (gate &&
          !Accept(InnovationChi2(&g, *cost, params), wc.range_bearing_gate_chi2, "range_bearing")) {
        delete cost;
        continue;
      }
      landmark_residuals.push_back(
          {problem.AddResidualBlock(cost, MakeLoss(wc.landmark_loss), params), "range_bearing"});
      ++stats.factors["range_bearing"];
    }
  }

  // Rejected fixes join the streak unless a tag passed its gate in this keyframe; an agreeing
  // streak re-anchors the window (Relocalize).
  void UpdateStreak(int64_t keyframe_id, bool any_passed, const std::vector<RejectedFix>& rejected,
                    const std::set<int>& reopened) {
    if (any_passed) {
      streak.Clear();
      last_agreeing_keyframe = keyframe_id;
      return;
    }
    if (rejected.empty()) return;
    for (const RejectedFix& f : rejected) streak.Add(f);
    std::map<int64_t, Eigen::Isometry3d> poses = finalized;
    for (const auto& v : window) poses[v->id] = v->Get();
    const std::optional<RelocalizationFix> fix = streak.Check(poses, keyframe_id);
    if (fix) Relocalize(*fix, keyframe_id, reopened);
  }

  // Moves the whole window onto the agreeing fixes (a world-frame correction of the newest pose),
  // drops the marginalization prior (it anchors the old, wrong absolute pose; the relative
  // factors inside the window stay) and adds the agreeing observations that are still in the
  // window as landmark factors, which anchor the window from now on.
  void Relocalize(const RelocalizationFix& fix, int64_t newest_id, const std::set<int>& reopened) {
    std::map<int64_t, PoseVar*> by_id;
    for (const auto& v : window) by_id[v->id] = v.get();
    std::vector<std::pair<PoseVar*, const RejectedFix*>> anchors;
    for (const RejectedFix& f : fix.agreeing) {
      auto it = by_id.find(f.keyframe_id);
      if (it == by_id.end()) continue;
      if (f.keyframe_id == newest_id && reopened.count(f.observation.tag_id))
        continue;  // already in
      anchors.push_back({it->second, &f});
    }
    if (anchors.empty()) return;  // nothing left in the window to anchor it
    const Eigen::Isometry3d correction = fix.T_world_base_newest * window.back()->Get().inverse();
    for (auto& v : window) v->Set(Orthonormalized(correction * v->Get()));
    std::vector<ceres::ResidualBlockId> all;
    problem.GetResidualBlocks(&all);
    for (ceres::ResidualBlockId id : all) {
      if (dynamic_cast<const MarginalizationPrior*>(problem.GetCostFunctionForResidualBlock(id))) {
        problem.RemoveResidualBlock(id);
      }
    }
    for (const auto& [pose, f] : anchors) {
      const Landmark* tag = options.landmarks.Find(f->observation.tag_id);
      ceres::CostFunction* cost =
          KnownTagFactor::Create(options.T_base_cam, f->observation.T_cam_tag,
                                 f->observation.information, tag->T_world_tag);
      landmark_residuals.push_back(
          {problem.AddResidualBlock(cost, MakeLoss(options.window.landmark_loss), pose->t, pose->q),
           "landmark"});
      ++stats.factors["landmark"];
    }
    // The fault lies between the last agreement and the first fix that disagreed.
    int64_t first_disagreeing = newest_id;
    for (const RejectedFix& f : fix.agreeing)
      first_disagreeing = std::min(first_disagreeing, f.keyframe_id);
    faults.push_back({last_agreeing_keyframe, first_disagreeing});
    last_agreeing_keyframe = newest_id;
    streak.Clear();
    reopening_gate.Reset();
    lost = false;
    ++stats.factors["relocalization"];
  }

  void Add(const KeyframeMeasurements& m, const Eigen::Isometry3d* guess, bool gate) {
    auto v = std::make_unique<PoseVar>();
    v->id = m.keyframe_id;
    v->stamp = m.stamp;
    const WindowConfig& wc = options.window;
    PoseVar* prev = window.empty() ? nullptr : window.back().get();
    if (prev == nullptr && finalized.empty()) {
      bool from_landmark = false;
      const Eigen::Isometry3d T0 = InitialPose(options, m, &from_landmark);
      v->Set(guess ? *guess : T0);
      AddPoseBlocks(v.get());
      const Matrix6d info =
          from_landmark ? DiagonalInformation(wc.landmark_init_sigma_m, wc.landmark_init_sigma_rad)
                        : DiagonalInformation(wc.first_pose_sigma_m, wc.first_pose_sigma_rad);
      problem.AddResidualBlock(PosePriorFactor::Create(v->Get(), info), nullptr, v->t, v->q);
      ++stats.factors["prior"];
    } else {
      Eigen::Isometry3d T = prev ? prev->Get() : Eigen::Isometry3d::Identity();
      if (m.odometry.has_value()) {
        T = T * CorrectedOdometry(*m.odometry, Calibration());
      } else if (m.icp.has_value()) {
        T = T * m.icp->T_a_b;
      }
      v->Set(guess ? *guess : Orthonormalized(T));
      AddPoseBlocks(v.get());
      if (prev != nullptr && m.odometry.has_value()) {
        AddOdometryFactor(&problem, *m.odometry, prev, v.get(), Calibration());
        ++stats.factors["odometry"];
      }
      if (prev != nullptr && m.icp.has_value()) {
        problem.AddResidualBlock(RelativePoseFactor::Create(m.icp->T_a_b, m.icp->information),
                                 MakeLoss(wc.icp_loss), prev->t, prev->q, v->t, v->q);
        ++stats.factors["icp"];
      }
      if (prev != nullptr && !m.odometry.has_value() && !m.icp.has_value()) {
        // Nothing links this keyframe to the previous one: a weak identity motion keeps the
        // problem well posed (counted, so reports show the gap).
        problem.AddResidualBlock(RelativePoseFactor::Create(Eigen::Isometry3d::Identity(),
                                                            DiagonalInformation(1.0, 1.0)),
                                 nullptr, prev->t, prev->q, v->t, v->q);
        ++stats.rejections["no_relative_measurement"];
        lost = options.window.relocalization.enabled &&
               options.window.relocalization.max_lost_keyframes > 0;
      }
    }
    if (wc.planar_prior) {
      problem.AddResidualBlock(
          PlanarPriorFactor::Create(wc.planar_sigma_z_m, wc.planar_sigma_tilt_rad), nullptr, v->t,
          v->q);
      ++stats.factors["planar"];
    }
    PoseVar* pose = v.get();
    window.push_back(std::move(v));
    AddLandmarks(m, pose, gate);
  }

  double Solve(int max_iterations, double max_time_s) {
    ceres::Solver::Options so;
    so.linear_solver_type = options.window.linear_solver == WindowConfig::LinearSolver::kSparse
                                ? ceres::SPARSE_NORMAL_CHOLESKY
                                : ceres::DENSE_NORMAL_CHOLESKY;
    so.max_num_iterations = max_iterations;
    so.max_solver_time_in_seconds = max_time_s;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    for (auto& v : window) {
      Eigen::Map<Eigen::Quaterniond> qm(v->q);
      qm.normalize();
    }
    return summary.final_cost;
  }

  void Finalize(const PoseVar& v) {
    finalized[v.id] = v.Get();
    if (!reported[v.id]) {
      reported[v.id] = true;
      pending.push_back({v.id, v.stamp, v.Get()});
    }
  }

  // Schur-complements the oldest keyframe into a prior on everything it was connected to.
  void MarginalizeOldest() {
    PoseVar* old = window.front().get();
    std::vector<ceres::ResidualBlockId> residuals, more;
    problem.GetResidualBlocksForParameterBlock(old->t, &residuals);
    problem.GetResidualBlocksForParameterBlock(old->q, &more);
    for (ceres::ResidualBlockId id : more)
      if (std::find(residuals.begin(), residuals.end(), id) == residuals.end())
        residuals.push_back(id);
    const LinearizedSystem sys = Linearize(problem, residuals, {old->t, old->q});
    MarginalizationPrior* prior = MarginalizeLeadingBlocks(sys, 2);
    for (ceres::ResidualBlockId id : residuals) problem.RemoveResidualBlock(id);
    landmark_residuals.erase(std::remove_if(landmark_residuals.begin(), landmark_residuals.end(),
                                            [&](const auto& p) {
                                              return std::find(residuals.begin(), residuals.end(),
                                                               p.first) != residuals.end();
                                            }),
                             landmark_residuals.end());
    problem.RemoveParameterBlock(old->t);
    problem.RemoveParameterBlock(old->q);
    if (prior != nullptr) problem.AddResidualBlock(prior, nullptr, prior->blocks());
    Finalize(*old);
    window.pop_front();
  }
};

SlidingWindowSmoother::SlidingWindowSmoother(const EstimatorOptions& options)
    : impl_(std::make_unique<Impl>(options)) {}
SlidingWindowSmoother::~SlidingWindowSmoother() = default;

void SlidingWindowSmoother::AddKeyframe(const KeyframeMeasurements& m) {
  const auto start = std::chrono::steady_clock::now();
  impl_->Add(m, nullptr, true);
  impl_->Solve(impl_->options.window.max_iterations, impl_->options.window.max_solve_time_s);
  // Lost (after a kidnap): hold the keyframes since then until an absolute fix re-anchors them.
  const int size = impl_->options.window.window_size;
  const int n = size > 0 && impl_->lost
                    ? size + impl_->options.window.relocalization.max_lost_keyframes
                    : size;
  while (n > 0 && static_cast<int>(impl_->window.size()) > n) impl_->MarginalizeOldest();
  impl_->stats.solve_ms.push_back(
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
}

void SlidingWindowSmoother::AddKeyframeUnsolved(const KeyframeMeasurements& m,
                                                const Eigen::Isometry3d& guess) {
  impl_->Add(m, &guess, false);
}

double SlidingWindowSmoother::Solve(int max_iterations, double max_time_s) {
  return impl_->Solve(max_iterations, max_time_s);
}

int SlidingWindowSmoother::RemoveLandmarkOutliers() {
  int removed = 0;
  std::vector<std::pair<ceres::ResidualBlockId, std::string>> kept;
  for (const auto& [id, kind] : impl_->landmark_residuals) {
    std::vector<double*> params;
    impl_->problem.GetParameterBlocksForResidualBlock(id, &params);
    const ceres::CostFunction* cost = impl_->problem.GetCostFunctionForResidualBlock(id);
    Eigen::VectorXd r(cost->num_residuals());
    cost->Evaluate(params.data(), r.data(), nullptr);
    const double gate = kind == "landmark" ? impl_->options.window.tag_gate_chi2
                                           : impl_->options.window.range_bearing_gate_chi2;
    if (!(r.squaredNorm() <= gate)) {
      impl_->problem.RemoveResidualBlock(id);
      ++impl_->stats.rejections[kind + "_chi2"];
      --impl_->stats.factors[kind];
      ++removed;
    } else {
      kept.push_back({id, kind});
    }
  }
  impl_->landmark_residuals.swap(kept);
  return removed;
}

std::vector<OdometryFault> SlidingWindowSmoother::TakeOdometryFaults() {
  std::vector<OdometryFault> out;
  out.swap(impl_->faults);
  return out;
}

Eigen::Isometry3d SlidingWindowSmoother::LatestPose() const {
  if (!impl_->window.empty()) return impl_->window.back()->Get();
  if (!impl_->finalized.empty()) return impl_->finalized.rbegin()->second;
  return Eigen::Isometry3d::Identity();
}

std::map<int64_t, Eigen::Isometry3d> SlidingWindowSmoother::Poses() const {
  std::map<int64_t, Eigen::Isometry3d> out = impl_->finalized;
  for (const auto& v : impl_->window) out[v->id] = v->Get();
  return out;
}

std::vector<FinalizedKeyframe> SlidingWindowSmoother::TakeFinalized() {
  std::vector<FinalizedKeyframe> out;
  out.swap(impl_->pending);
  return out;
}

void SlidingWindowSmoother::Finish() {
  for (const auto& v : impl_->window) impl_->Finalize(*v);
}

EstimatorStats SlidingWindowSmoother::Stats() const {
  EstimatorStats s = impl_->stats;
  s.odometry_calibration = impl_->calibration.Estimate();
  return s;
}

bool SlidingWindowSmoother::ApplyCorrection(const Eigen::Isometry3d& T_new_old) {
  for (auto& v : impl_->window) v->Set(Orthonormalized(T_new_old * v->Get()));
  for (auto& [id, v] : impl_->tags) v->Set(Orthonormalized(T_new_old * v->Get()));
  std::vector<ceres::ResidualBlockId> residuals;
  impl_->problem.GetResidualBlocks(&residuals);
  for (ceres::ResidualBlockId id : residuals) {
    const ceres::CostFunction* cost = impl_->problem.GetCostFunctionForResidualBlock(id);
    if (auto* prior = dynamic_cast<const MarginalizationPrior*>(cost)) {
      const_cast<MarginalizationPrior*>(prior)->ApplyRigidCorrection(T_new_old,
                                                                     {impl_->calibration.c});
    }
  }
  ++impl_->stats.factors["loop_corrections"];
  return true;
}

std::map<int, Eigen::Isometry3d> SlidingWindowSmoother::TagLandmarks() const {
  std::map<int, Eigen::Isometry3d> out;
  for (const auto& [id, v] : impl_->tags) out[id] = v->Get();
  return out;
}

}  // namespace tofslam::backend
