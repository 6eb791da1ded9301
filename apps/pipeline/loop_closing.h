// Loop closing in the pipeline: routes each keyframe to the loop-closure detector (frontend) and
// the global keyframe graph (backend). On an accepted closure the graph is solved and the window
// moved onto the corrected poses; at the end the graph's last solution is the trajectory.
// Closures (accepted and rejected, with reasons) go to report.json, checked against the ground
// truth when there is one.
#pragma once

#include <functional>
#include <future>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/pipeline/loop_closing_config.h"
#include "backend/estimator.h"
#include "backend/global_keyframe_graph.h"
#include "frontend/appearance_index.h"
#include "frontend/loop_closure_detector.h"
#include "sensors/io/tum_io.h"
#include "sensors/stage_timer.h"

namespace tofslam::pipeline {

class LoopClosing {
 public:
  // Turns the frontend's ICP information (camera tangent, T_candcam_curcam) into the base-frame
  // information of T_cand_cur_base, as the pipeline does for its keyframe-to-keyframe ICP.
  using InformationToBase =
      std::function<Matrix6d(const Matrix6d& info_cam, const Eigen::Isometry3d& T_a_b_base)>;

  LoopClosing(const LoopClosingConfig& config, const backend::EstimatorOptions& estimator_options,
              const TofParameters& tof, const frontend::DepthToCloudConfig& icp_cloud,
              const frontend::IcpConfig& icp, InformationToBase information_to_base);
  ~LoopClosing();

  // A keyframe's colour image for the appearance search (rgb null: none), with the ToF camera at
  // the depth stamp from the one at the image stamp.
  struct KeyframeColor {
    const ColorImage* rgb = nullptr;
    Eigen::Isometry3d T_camdepth_camrgb = Eigen::Isometry3d::Identity();
  };
  // The appearance fallback (when config.appearance.enabled) for runs with a colour camera.
  void EnableAppearance(const ColorCameraParameters& rgb, const Eigen::Isometry3d& T_cam_rgb);

  // After `estimator` took keyframe m (its ICP cloud in the camera frame): records it, searches
  // and verifies closures, and on acceptance solves the global graph and corrects the estimator.
  // Returns true when the poses were corrected.
  bool OnKeyframe(const KeyframeMeasurements& m, const PointCloud& icp_cloud,
                  const KeyframeColor& color, backend::Estimator* estimator, StageTimes* times);
  // Solves the graph a last time (the window's finalized keyframes were fixed before the later
  // landmarks, closures and relocalizations' odometry faults could correct them), with `refine`
  // (--final-batch) to convergence with the batch's budget; returns whether Poses() should replace
  // the estimator's trajectory.
  // A background solve still running is waited for and applied to `estimator` first.
  bool Finish(backend::Estimator* estimator, StageTimes* times, bool refine = false);
  const backend::GlobalSolveSummary& last_solve() const { return last_solve_; }
  backend::EstimatorStats GraphStats() const { return graph_.Stats(); }
  // The graph's poses (during a background solve: the last ones collected, and the estimator's
  // for newer keyframes).
  std::map<int64_t, Eigen::Isometry3d> Poses() const { return solving() ? poses_ : graph_.Poses(); }
  int accepted() const { return accepted_; }
  // The graph's odometry calibration offsets in prior sigmas (empty: not estimated).
  std::vector<double> OdometryCalibration() const { return graph_.Stats().odometry_calibration; }

  // Every attempt with its checks; with ground truth (T_world_gtframe, and T_base_gtframe to get
  // the base), each accepted closure's error against the true relative pose and the count of
  // false ones: > 10 cm or > 3 deg off in the directions the closure constrains (ICP's
  // degenerate directions, where its information is nil and it keeps the prediction, are
  // projected out; the full error is reported beside).
  nlohmann::json Report(const std::vector<StampedPose>* groundtruth,
                        const Eigen::Isometry3d& T_base_gtframe) const;

 private:
  struct Attempt {
    int64_t keyframe = 0, candidate = 0;
    double stamp = 0.0, candidate_stamp = 0.0;
    frontend::LoopVerification v;
    double travelled_m = 0.0;
    int loop_index = -1;  // in the graph, when accepted
    bool injected = false;
    bool by_appearance = false;  // proposed by the appearance index, not the geometric search
  };
  void TrackReach(const KeyframeMeasurements& m, backend::Estimator* estimator);
  bool SolveNow(int accepted_now, bool reanchored, int index);
  // Verifies candidate c of keyframe m and, when accepted, adds the closure to the graph.
  bool TryClosure(const KeyframeMeasurements& m, const frontend::LoopCandidate& c,
                  const PointCloud& icp_cloud, bool by_appearance = false);
  int AppearanceSearch(const KeyframeMeasurements& m, const PointCloud& icp_cloud,
                       const KeyframeColor& color, StageTimes* times);
  void Optimize(backend::Estimator* estimator, int64_t newest, StageTimes* times);
  // The graph's operations: run now, or after the background solve in progress.
  void OnGraph(std::function<void()> op);
  void StartBackgroundSolve(int64_t newest);
  // A finished background solve applied (poses, the window's correction, the operations that
  // waited); `at_end`: also one still running, and the estimator (finished) is left as it is.
  // True when the window was corrected.
  bool CollectBackgroundSolve(backend::Estimator* estimator, StageTimes* times, bool at_end);
  bool solving() const { return solve_.valid(); }
  bool lost() const {
    return search_from_keyframe_ != kAllInReach;
  }  // older keyframes out of reach
  void InjectFalseLoop(const KeyframeMeasurements& m);

  LoopClosingConfig config_;
  frontend::LoopClosureDetector detector_;
  std::unique_ptr<frontend::AppearanceIndex> appearance_;  // null: no appearance fallback
  int appearance_queries_ = 0, appearance_accepted_ = 0;
  double appearance_indexed_path_m_ = -1e300;  // path_m_ of the last keyframe indexed
  backend::GlobalKeyframeGraph graph_;
  InformationToBase information_to_base_;
  std::map<int64_t, Eigen::Isometry3d> poses_;  // current best T_world_base per keyframe
  std::map<int64_t, double> stamps_;
  std::vector<int64_t> order_;
  double path_m_ = 0.0;
  std::vector<Attempt> attempts_;
  std::map<std::string, int64_t> reasons_;
  int accepted_ = 0;
  int unsolved_closures_ = 0;  // accepted since the last solve started
  int last_solve_index_ = std::numeric_limits<int>::min() / 2;    // keyframe index of that solve
  int last_closure_index_ = std::numeric_limits<int>::min() / 2;  // of the last geometric one
  int odometry_faults_ = 0;  // relocalizations' odometry faults marked in the graph
  // A keyframe without any relative measurement to the one before (sensors off: the robot may
  // have been carried anywhere) puts every older keyframe out of reach of the geometric search,
  // whose prediction assumes a bounded drift, until a landmark fix or a relocalization
  // re-anchors the estimate.
  static constexpr int64_t kAllInReach = std::numeric_limits<int64_t>::min();
  int64_t search_from_keyframe_ = kAllInReach;
  int64_t fixes_at_break_ = 0;
  int measurement_breaks_ = 0;
  std::vector<double> search_ms_;
  backend::GlobalSolveSummary last_solve_;
  Eigen::Isometry3d T_base_cam_;
  // Background solve: its result (and wall time), the newest keyframe it includes, the graph
  // operations waiting for it, and whether closures arrived meanwhile.
  std::future<std::pair<backend::GlobalSolveSummary, double>> solve_;
  int64_t solve_newest_ = -1;
  std::vector<std::function<void()>> waiting_ops_;
  bool solve_again_ = false;
  Eigen::Isometry3d waiting_correction_ = Eigen::Isometry3d::Identity();
};

}  // namespace tofslam::pipeline
