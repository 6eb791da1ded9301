// Seeded synthetic keyframe streams with known truth for the backend tests: a planar robot driving
// a circle, noisy odometry (and optionally ICP), and AprilTag-like observations of tags placed
// ahead of chosen keyframes.
#pragma once

#include <Eigen/Cholesky>
#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "backend/estimator.h"
#include "sensors/geometry.h"

namespace tofslam::backend::testing {

struct SyntheticRun {
  std::vector<KeyframeMeasurements> keyframes;
  std::map<int64_t, Eigen::Isometry3d> truth;
  EstimatorOptions options;
  std::map<int, Eigen::Isometry3d> tags;  // every tag placed (known or not)
};

inline Eigen::Isometry3d CameraInBase() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, -1, 0);  // optical x = -base y
  R.col(1) = Eigen::Vector3d(0, 0, -1);  // optical y = -base z
  R.col(2) = Eigen::Vector3d(1, 0, 0);   // optical z = base x
  T.linear() = R;
  T.translation() = Eigen::Vector3d(0.1, 0.0, 0.3);
  return T;
}

inline Vector6d SampleTangent(std::mt19937& rng, const Vector6d& sigma) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector6d d;
  for (int i = 0; i < 6; ++i) d(i) = sigma(i) * n(rng);
  return d;
}

inline Matrix6d InformationOf(const Vector6d& sigma) {
  return sigma.cwiseAbs2().cwiseInverse().asDiagonal();
}

struct SyntheticConfig {
  int num_keyframes = 40;
  double radius_m = 4.0;
  double loops = 1.0;
  uint32_t seed = 1;
  Vector6d odometry_sigma = (Vector6d() << 0.01, 0.01, 0.002, 0.002, 0.002, 0.01).finished();
  Vector6d tag_sigma = (Vector6d() << 0.01, 0.01, 0.02, 0.01, 0.01, 0.01).finished();
  bool with_icp = false;
  Vector6d icp_sigma = (Vector6d() << 0.01, 0.01, 0.002, 0.002, 0.002, 0.005).finished();
  std::vector<int> tag_keyframes;  // a tag is placed ahead of each of these keyframes
  bool tags_known = true;          // in the landmark map, else unknown landmarks
  double view_range_m = 3.0;
};

inline SyntheticRun MakeCircleRun(const SyntheticConfig& c) {
  SyntheticRun run;
  std::mt19937 rng(c.seed);
  run.options.T_base_cam = CameraInBase();
  run.options.has_initial_pose = true;
  const int n = c.num_keyframes;
  std::vector<Eigen::Isometry3d> T(n);
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * c.loops * i / n;
    T[i] = Se2ToSe3(c.radius_m * std::sin(a), c.radius_m * (1.0 - std::cos(a)), a);
  }
  run.options.T_world_base_initial = T[0];
  int tag_id = 0;
  for (int k : c.tag_keyframes) {
    Eigen::Isometry3d T_wt = Eigen::Isometry3d::Identity();
    // 1.5 m ahead of keyframe k, 0.3 m up, facing the robot (tag z towards the robot).
    T_wt.translation() = T[k] * Eigen::Vector3d(1.5, 0.0, 0.3);
    Eigen::Matrix3d R;
    const Eigen::Vector3d back = -T[k].linear().col(0);
    R.col(2) = back;
    R.col(1) = Eigen::Vector3d(0, 0, -1);
    R.col(0) = R.col(1).cross(R.col(2));
    T_wt.linear() = R;
    run.tags[tag_id] = T_wt;
    if (c.tags_known) {
      Landmark l;
      l.id = tag_id;
      l.T_world_tag = T_wt;
      run.options.landmarks.tags[tag_id] = l;
    }
    ++tag_id;
  }
  for (int i = 0; i < n; ++i) {
    KeyframeMeasurements m;
    m.keyframe_id = 100 + i;
    m.stamp = 0.5 * i;
    run.truth[m.keyframe_id] = T[i];
    if (i > 0) {
      const Eigen::Isometry3d rel = T[i - 1].inverse() * T[i];
      m.odometry.emplace();
      m.odometry->T_a_b = rel * ExpSE3(SampleTangent(rng, c.odometry_sigma));
      m.odometry->information = InformationOf(c.odometry_sigma);
      if (c.with_icp) {
        m.icp.emplace();
        m.icp->T_a_b = rel * ExpSE3(SampleTangent(rng, c.icp_sigma));
        m.icp->information = InformationOf(c.icp_sigma);
      }
    }
    for (const auto& [id, T_wt] : run.tags) {
      const Eigen::Isometry3d T_ct = (T[i] * run.options.T_base_cam).inverse() * T_wt;
      const Eigen::Vector3d p = T_ct.translation();
      if (p.z() < 0.3 || p.norm() > c.view_range_m || std::abs(std::atan2(p.x(), p.z())) > 0.6)
        continue;
      LandmarkObservation o;
      o.tag_id = id;
      o.T_cam_tag = T_ct * ExpSE3(SampleTangent(rng, c.tag_sigma));
      o.information = InformationOf(c.tag_sigma);
      m.landmarks.push_back(o);
    }
    run.keyframes.push_back(m);
  }
  return run;
}

// Position RMSE against the truth (no alignment: the world frame is fixed by the initial pose and
// the tags).
inline double PositionRmse(const std::map<int64_t, Eigen::Isometry3d>& est,
                           const std::map<int64_t, Eigen::Isometry3d>& truth) {
  double sum = 0.0;
  int count = 0;
  for (const auto& [id, T] : truth) {
    auto it = est.find(id);
    if (it == est.end()) continue;
    sum += (it->second.translation() - T.translation()).squaredNorm();
    ++count;
  }
  return count > 0 ? std::sqrt(sum / count) : 1e9;
}

inline std::map<int64_t, Eigen::Isometry3d> RunEstimator(const std::string& mode,
                                                         const SyntheticRun& run) {
  auto est = CreateEstimator(mode, run.options);
  for (const auto& m : run.keyframes) est->AddKeyframe(m);
  est->Finish();
  return est->Poses();
}

}  // namespace tofslam::backend::testing
