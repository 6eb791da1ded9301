#include "apps/pipeline/loop_closing.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "backend/keyframe_graph_batch.h"
#include "sensors/geometry.h"

namespace tofslam::pipeline {

using json = nlohmann::json;

namespace {
// --final-batch with loop closing: the global graph to convergence, with the keyframe batch's
// budget (backend/keyframe_graph_batch.h).
backend::GlobalKeyframeGraph::Budget RefineBudget() {
  const backend::BatchOptions b;
  return {b.max_iterations, b.max_solve_time_s, b.outlier_rounds};
}
}  // namespace

LoopClosing::LoopClosing(const LoopClosingConfig& config,
                         const backend::EstimatorOptions& estimator_options,
                         const TofParameters& tof, const frontend::DepthToCloudConfig& icp_cloud,
                         const frontend::IcpConfig& icp, InformationToBase information_to_base)
    : config_(config),
      detector_(config.detector, tof, icp_cloud, icp, estimator_options.T_base_cam),
      graph_(estimator_options, config.graph),
      information_to_base_(std::move(information_to_base)),
      T_base_cam_(estimator_options.T_base_cam) {}

LoopClosing::~LoopClosing() = default;

namespace {

// Landmark observations the estimator has accepted so far (each one anchors it absolutely).
int64_t AbsoluteFixes(const backend::Estimator& estimator) {
  const auto factors = estimator.Stats().factors;
  int64_t n = 0;
  for (const char* kind : {"landmark", "range_bearing"}) {
    auto it = factors.find(kind);
    if (it != factors.end()) n += it->second;
  }
  return n;
}

}  // namespace

bool LoopClosing::OnKeyframe(const KeyframeMeasurements& m, const PointCloud& icp_cloud,
                             const KeyframeColor& color, backend::Estimator* estimator,
                             StageTimes* times) {
  const bool corrected = solving() && CollectBackgroundSolve(estimator, times, false);
  const Eigen::Isometry3d T_world_cur = estimator->LatestPose();
  OnGraph([this, m, T_world_cur] { graph_.AddKeyframe(m, waiting_correction_ * T_world_cur); });
  TrackReach(m, estimator);
  poses_[m.keyframe_id] = T_world_cur;
  stamps_[m.keyframe_id] = m.stamp;
  order_.push_back(m.keyframe_id);
  const int index = static_cast<int>(order_.size()) - 1;
  int accepted_now = 0;
  {
    ScopedStage whole(nullptr, "");
    std::vector<frontend::LoopCandidate> candidates;
    const bool search = index - last_closure_index_ >= config_.min_keyframes_between_closures;
    if (search) {
      candidates = detector_.FindCandidates(m.keyframe_id, path_m_, T_world_cur, icp_cloud, poses_,
                                            search_from_keyframe_);
    }
    for (const frontend::LoopCandidate& c : candidates) accepted_now += TryClosure(m, c, icp_cloud);
    if (accepted_now > 0) last_closure_index_ = index;
    detector_.AddKeyframe(m.keyframe_id, path_m_, icp_cloud);
    if (search) search_ms_.push_back(whole.ElapsedMs());  // the figure per keyframe searched
    if (times) times->Add("loop_search", whole.ElapsedMs());
  }
  bool reanchored = false;
  if (appearance_ && color.rgb) {
    const int n = AppearanceSearch(m, icp_cloud, color, times);
    accepted_now += n;
    reanchored = n > 0;
  }
  if (index == config_.inject_false_loop_at_keyframe) {
    InjectFalseLoop(m);
    ++accepted_now;
  }
  if (!SolveNow(accepted_now, reanchored, index)) return corrected;
  if (!config_.solve_in_background) {
    Optimize(estimator, m.keyframe_id, times);
    return true;
  }
  if (solving()) {
    solve_again_ = true;  // once this one is in
  } else {
    StartBackgroundSolve(m.keyframe_id);
  }
  return corrected;
}

// The path travelled, and which older keyframes the geometric search can reach: none before a
// break in the relative measurements, all again once a relocalization's fault or a landmark fix
// re-anchored the estimate (the odometry faults also go to the graph).
void LoopClosing::TrackReach(const KeyframeMeasurements& m, backend::Estimator* estimator) {
  for (const backend::OdometryFault& f : estimator->TakeOdometryFaults()) {
    OnGraph([this, f] { odometry_faults_ += graph_.MarkOdometryFault(f) > 0; });
    search_from_keyframe_ = kAllInReach;  // re-anchored: all in reach
  }
  if (lost() && AbsoluteFixes(*estimator) > fixes_at_break_) {
    search_from_keyframe_ = kAllInReach;  // a landmark re-anchored it
  }
  if (!order_.empty()) {
    if (m.icp.has_value()) {
      path_m_ += TranslationNorm(m.icp->T_a_b);
    } else if (m.odometry.has_value()) {
      path_m_ += TranslationNorm(m.odometry->T_a_b);
    } else {
      search_from_keyframe_ = m.keyframe_id;  // a break: carried anywhere meanwhile
      fixes_at_break_ = AbsoluteFixes(*estimator);
      ++measurement_breaks_;
    }
  }
}

// Closures in quick succession (a revisit gives one at nearly every keyframe) are solved
// together, at most every min_keyframes_between_solves keyframes; a re-anchoring one at once.
bool LoopClosing::SolveNow(int accepted_now, bool reanchored, int index) {
  unsolved_closures_ += accepted_now;
  if (unsolved_closures_ == 0) return false;
  if (!reanchored && index - last_solve_index_ < config_.min_keyframes_between_solves) return false;
  unsolved_closures_ = 0;
  last_solve_index_ = index;
  return true;
}

bool LoopClosing::TryClosure(const KeyframeMeasurements& m, const frontend::LoopCandidate& c,
                             const PointCloud& icp_cloud, bool by_appearance) {
  Attempt a;
  a.keyframe = m.keyframe_id;
  a.candidate = c.keyframe_id;
  a.stamp = m.stamp;
  a.candidate_stamp = stamps_[c.keyframe_id];
  a.travelled_m = c.travelled_m;
  a.by_appearance = by_appearance;
  a.v = detector_.Verify(c, icp_cloud);
  ++reasons_[a.v.reason];
  attempts_.push_back(std::move(a));
  const frontend::LoopVerification& v = attempts_.back().v;
  if (!v.accepted) return false;
  backend::LoopConstraint loop;
  loop.keyframe_a = c.keyframe_id;
  loop.keyframe_b = m.keyframe_id;
  loop.T_a_b = v.T_cand_cur_base;
  loop.information = information_to_base_(v.icp.information, v.T_cand_cur_base);
  const size_t i = attempts_.size() - 1;
  OnGraph([this, loop, i] { attempts_[i].loop_index = graph_.AddLoop(loop); });
  detector_.AddClosure(c.keyframe_id, path_m_);
  ++accepted_;
  appearance_accepted_ += by_appearance;
  return true;
}

// Every keyframe's colour image joins the appearance index; while the older keyframes are out of
// the geometric search's reach (after a break), the index proposes them instead, each verified
// like a geometric candidate from the PnP pose. An accepted one re-anchors the estimate.
int LoopClosing::AppearanceSearch(const KeyframeMeasurements& m, const PointCloud& icp_cloud,
                                  const KeyframeColor& color, StageTimes* times) {
  ScopedStage whole(times, "appearance");
  int accepted = 0;
  if (lost()) {
    const frontend::AppearanceConfig& ac = appearance_->config();
    for (const frontend::AppearanceMatch& a :
         appearance_->Query(*color.rgb, search_from_keyframe_, color.T_camdepth_camrgb)) {
      frontend::LoopCandidate c;
      c.keyframe_id = a.keyframe_id;
      c.T_cand_cur_base_pred = T_base_cam_ * a.T_cand_cur_cam * T_base_cam_.inverse();
      c.bound_m = ac.bound_m;
      c.bound_rad = ac.bound_rad;
      accepted += TryClosure(m, c, icp_cloud, true);
    }
    ++appearance_queries_;
  }
  if (accepted > 0) search_from_keyframe_ = kAllInReach;
  if (path_m_ >= appearance_indexed_path_m_ + appearance_->config().index_spacing_m) {
    appearance_->AddKeyframe(m.keyframe_id, *color.rgb, icp_cloud, color.T_camdepth_camrgb);
    appearance_indexed_path_m_ = path_m_;
  }
  return accepted;
}

void LoopClosing::EnableAppearance(const ColorCameraParameters& rgb,
                                   const Eigen::Isometry3d& T_cam_rgb) {
  if (config_.appearance.enabled)
    appearance_ = std::make_unique<frontend::AppearanceIndex>(config_.appearance, rgb, T_cam_rgb);
}

void LoopClosing::OnGraph(std::function<void()> op) {
  if (solving()) {
    waiting_ops_.push_back(std::move(op));
  } else {
    op();
  }
}

void LoopClosing::StartBackgroundSolve(int64_t newest) {
  solve_newest_ = newest;
  solve_ = std::async(std::launch::async, [this] {
    ScopedStage timer(nullptr, "");
    backend::GlobalSolveSummary summary = graph_.Optimize();
    return std::make_pair(summary, timer.ElapsedMs());
  });
}

bool LoopClosing::CollectBackgroundSolve(backend::Estimator* estimator, StageTimes* times,
                                         bool at_end) {
  if (!at_end && solve_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) {
    return false;
  }
  const auto [summary, ms] = solve_.get();
  if (times) times->Add("global_graph", ms);
  last_solve_ = summary;
  // The window moves rigidly with the newest keyframe the solve included, and so do the
  // keyframes that came meanwhile (their estimates, and the graph's start for them).
  bool corrected = false;
  if (summary.solved) {
    const std::map<int64_t, Eigen::Isometry3d> estimated = estimator->Poses();
    auto it = estimated.find(solve_newest_);
    if (it != estimated.end()) {
      waiting_correction_ = Orthonormalized(graph_.Pose(solve_newest_) * it->second.inverse());
      if (!at_end) corrected = estimator->ApplyCorrection(waiting_correction_);  // (finished)
    }
    for (auto& [id, T] : poses_) T = waiting_correction_ * T;
    for (const auto& [id, T] : graph_.Poses()) poses_[id] = T;
  }
  for (const std::function<void()>& op : waiting_ops_) op();
  waiting_ops_.clear();
  waiting_correction_ = Eigen::Isometry3d::Identity();
  if (solve_again_) {
    solve_again_ = false;
    StartBackgroundSolve(order_.back());
  }
  return corrected;
}

void LoopClosing::InjectFalseLoop(const KeyframeMeasurements& m) {
  const int index = static_cast<int>(order_.size()) - 1;
  if (index < config_.inject_false_loop_gap) return;
  Attempt a;
  a.keyframe = m.keyframe_id;
  a.candidate = order_[index - config_.inject_false_loop_gap];
  a.stamp = m.stamp;
  a.candidate_stamp = stamps_[a.candidate];
  a.injected = true;
  a.v.accepted = true;
  a.v.reason = "injected";
  backend::LoopConstraint loop;
  loop.keyframe_a = a.candidate;
  loop.keyframe_b = m.keyframe_id;
  Vector6d sigma;
  sigma << 0.01, 0.01, 0.01, 0.5 * M_PI / 180, 0.5 * M_PI / 180, 0.5 * M_PI / 180;
  loop.information = sigma.cwiseAbs2().cwiseInverse().asDiagonal();
  a.v.T_cand_cur_base = loop.T_a_b;
  ++reasons_["injected"];
  attempts_.push_back(std::move(a));
  const size_t i = attempts_.size() - 1;
  OnGraph([this, loop, i] { attempts_[i].loop_index = graph_.AddLoop(loop); });
}

void LoopClosing::Optimize(backend::Estimator* estimator, int64_t newest, StageTimes* times) {
  ScopedStage s(times, "global_graph");
  last_solve_ = graph_.Optimize();
  if (!last_solve_.solved) return;
  poses_ = graph_.Poses();
  // The window continues from the corrected pose of the newest keyframe (rigid correction).
  const Eigen::Isometry3d T_new_old = graph_.Pose(newest) * estimator->LatestPose().inverse();
  estimator->ApplyCorrection(Orthonormalized(T_new_old));
}

bool LoopClosing::Finish(backend::Estimator* estimator, StageTimes* times, bool refine) {
  while (solving()) CollectBackgroundSolve(estimator, times, true);
  if (graph_.num_keyframes() == 0) return false;
  ScopedStage s(times, "global_graph");
  last_solve_ = refine ? graph_.Optimize(RefineBudget()) : graph_.Optimize();
  return last_solve_.solved;
}

namespace {

// The error (camera tangent) with its components along the degenerate directions removed.
Vector6d ConstrainedPart(Vector6d e_cam, const std::vector<Vector6d>& degenerate) {
  std::vector<Vector6d> basis;
  for (Vector6d d : degenerate) {
    for (const Vector6d& b : basis) d -= d.dot(b) * b;
    if (d.norm() > 1e-9) basis.push_back(d.normalized());
  }
  for (const Vector6d& b : basis) e_cam -= e_cam.dot(b) * b;
  return e_cam;
}

json PoseJson(const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  const Eigen::Vector3d t = T.translation();
  return json::array({t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()});
}

}  // namespace

json LoopClosing::Report(const std::vector<StampedPose>* gt,
                         const Eigen::Isometry3d& T_base_gtframe) const {
  const std::vector<double> switches = graph_.Switches();
  const bool have_gt = gt && !gt->empty();
  const Eigen::Isometry3d T_gtframe_base = T_base_gtframe.inverse();
  json list = json::array();
  int64_t false_accepted = 0, checked = 0, neutralised = 0;
  double max_err_m = 0.0, max_err_deg = 0.0;
  for (const Attempt& a : attempts_) {
    json j = {{"keyframe", a.keyframe},
              {"candidate", a.candidate},
              {"stamp", a.stamp},
              {"candidate_stamp", a.candidate_stamp},
              {"accepted", a.v.accepted},
              {"reason", a.v.reason},
              {"by", a.injected ? "injected" : (a.by_appearance ? "appearance" : "geometry")}};
    if (!a.injected) {
      j["overlap"] = a.v.overlap;
      j["inlier_fraction"] = a.v.inlier_fraction;
      j["rmse_m"] = a.v.rmse_m;
      j["min_hessian_eigenvalue"] = a.v.min_eigenvalue;
      j["deviation_from_prediction_m"] = a.v.deviation_m;
      j["deviation_from_prediction_deg"] = a.v.deviation_rad * 180.0 / M_PI;
      j["travelled_m"] = a.travelled_m;
    }
    if (a.v.accepted) j["T_candidate_keyframe_base"] = PoseJson(a.v.T_cand_cur_base);
    if (a.loop_index >= 0 && a.loop_index < static_cast<int>(switches.size())) {
      const double s = switches[a.loop_index];
      j["switch"] = s;
      if (s < config_.graph.switch_off_below) ++neutralised;
    }
    if (have_gt && a.v.accepted) {
      const Eigen::Isometry3d T_a = PoseAtStamp(*gt, a.candidate_stamp) * T_gtframe_base;
      const Eigen::Isometry3d T_b = PoseAtStamp(*gt, a.stamp) * T_gtframe_base;
      const Eigen::Isometry3d err = (T_a.inverse() * T_b).inverse() * a.v.T_cand_cur_base;
      const double em = TranslationNorm(err), edeg = RotationAngle(err) * 180.0 / M_PI;
      j["error_vs_groundtruth_m"] = em;
      j["error_vs_groundtruth_deg"] = edeg;
      // δ_cam = Ad(T_cam_base) δ_base (right perturbations of the relative pose).
      const Vector6d e_cam = AdjointSE3(T_base_cam_.inverse()) * LogSE3(err);
      const Vector6d c = ConstrainedPart(e_cam, a.v.icp.degenerate_directions);
      const double cm = c.head<3>().norm(), cdeg = c.tail<3>().norm() * 180.0 / M_PI;
      j["constrained_error_m"] = cm;
      j["constrained_error_deg"] = cdeg;
      j["degenerate_directions"] = a.v.icp.degenerate_directions.size();
      const bool is_false = a.injected ? (em > 0.10 || edeg > 3.0) : (cm > 0.10 || cdeg > 3.0);
      j["false"] = is_false;
      if (!a.injected) {
        ++checked;
        if (is_false) ++false_accepted;
        max_err_m = std::max(max_err_m, cm);
        max_err_deg = std::max(max_err_deg, cdeg);
      }
    }
    list.push_back(std::move(j));
  }
  json r = {{"enabled", config_.detector.enabled},
            {"attempts", attempts_.size()},
            {"accepted", accepted_},
            {"reasons", reasons_},
            {"neutralised_by_switch", neutralised},
            {"global_solves", graph_.num_solves()},
            {"odometry_faults", odometry_faults_},
            {"measurement_breaks", measurement_breaks_},
            {"appearance",
             {{"enabled", appearance_ != nullptr},
              {"queries", appearance_queries_},
              {"accepted", appearance_accepted_},
              {"stored_mb", appearance_ ? appearance_->MemoryBytes() / 1e6 : 0.0}}},
            {"search_from_keyframe", lost() ? json(search_from_keyframe_) : json()},
            {"last_solve_ms", last_solve_.solve_ms},
            {"last_solve_landmark_outliers", last_solve_.landmark_outliers_removed},
            {"stored_keyframes", detector_.size()},
            {"stored_mb", detector_.MemoryBytes() / 1e6},
            {"search_ms_median", StageTimes::Percentile(search_ms_, 0.5)},
            {"search_ms_p95", StageTimes::Percentile(search_ms_, 0.95)},
            {"closures", list}};
  if (have_gt) {
    r["false_accepted"] = false_accepted;
    r["checked_against_groundtruth"] = checked;
    r["max_constrained_error_m"] = max_err_m;
    r["max_constrained_error_deg"] = max_err_deg;
  }
  return r;
}

}  // namespace tofslam::pipeline
