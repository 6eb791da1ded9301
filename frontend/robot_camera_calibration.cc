#include "frontend/robot_camera_calibration.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>

#include "frontend/depth_to_cloud.h"
#include "frontend/landmark_observer.h"

namespace tofslam::frontend {

std::string RobotCameraCalibrationConfig::Validate() const {
  if (frame_step < 1) return "frame_step must be >= 1";
  if (!(max_floor_angle_deg > 0 && max_floor_angle_deg < 90))
    return "max_floor_angle_deg in (0, 90)";
  const std::string e = ransac.Validate();
  if (!e.empty()) return "ransac: " + e;
  return "";
}

RobotCameraCalibrationResult CalibrateRobotCamera(const RunReader& run,
                                                  const RobotCameraCalibrationConfig& config) {
  RobotCameraCalibrationResult r;
  const std::string err = config.Validate();
  if (!err.empty()) {
    r.reason = err;
    return r;
  }
  const RunConfig& rc = run.config();
  // The nominal base z in the camera frame decides which plane is the floor.
  const Eigen::Vector3d z_nominal = rc.T_base_cam.linear().transpose() * Eigen::Vector3d::UnitZ();
  const double cos_max = std::cos(config.max_floor_angle_deg * M_PI / 180.0);
  std::unique_ptr<LandmarkObserver> observer;
  if (run.landmarks()) {
    LandmarkObserverConfig oc;
    observer = std::make_unique<LandmarkObserver>(rc, *run.landmarks(), TagDetectorConfig{}, oc);
  }
  std::map<int, std::vector<Eigen::Vector3d>> tracks;
  Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> normals;
  double rms_sum = 0.0;
  DepthToCloudConfig dc;
  dc.compute_normals = false;
  for (size_t i = 0; i < run.depth().size(); i += config.frame_step) {
    const DepthFrame frame = run.LoadDepthFrame(i);
    const PointCloud cloud = DepthToCloud(frame, rc.tof, dc);
    std::vector<Eigen::Vector3d> pts;
    pts.reserve(cloud.size());
    for (const auto& p : cloud.points) pts.push_back(p.cast<double>());
    for (int attempt = 0; attempt < 3 && static_cast<int>(pts.size()) >= config.min_floor_inliers;
         ++attempt) {
      const PlaneFit f = FitPlaneRansac(pts, config.ransac);
      if (!f.ok || static_cast<int>(f.inliers.size()) < config.min_floor_inliers) break;
      Eigen::Vector3d n = f.normal;
      if (n.dot(z_nominal) < 0) n = -n;
      if (n.dot(z_nominal) >= cos_max) {
        normals.push_back(n);
        normal_sum += n;
        rms_sum += f.rms_m;
        break;
      }
      // Not the floor (a wall, the box): remove its points and look again.
      std::vector<bool> in(pts.size(), false);
      for (int k : f.inliers) in[k] = true;
      std::vector<Eigen::Vector3d> rest;
      for (size_t k = 0; k < pts.size(); ++k) {
        if (!in[k]) rest.push_back(pts[k]);
      }
      pts.swap(rest);
    }
    if (observer) {
      // The colour image nearest in time (the robot moves slowly; no motion compensation here).
      const ColorImage* rgb_ptr = nullptr;
      ColorImage rgb;
      if (rc.has_rgb && !run.rgb().empty()) {
        auto it = std::lower_bound(run.rgb().begin(), run.rgb().end(), frame.stamp,
                                   [](const ImageEntry& e, double t) { return e.stamp < t; });
        size_t j = static_cast<size_t>(it - run.rgb().begin());
        if (j == run.rgb().size() || (j > 0 && std::abs(run.rgb()[j - 1].stamp - frame.stamp) <
                                                   std::abs(it->stamp - frame.stamp))) {
          --j;
        }
        rgb = run.LoadColor(j);
        rgb_ptr = &rgb;
      }
      for (const auto& o :
           observer->Observe(frame, &cloud, rgb_ptr, Eigen::Isometry3d::Identity())) {
        tracks[o.tag_id].push_back(o.T_cam_tag.translation());
      }
    }
  }
  r.floor_frames = static_cast<int>(normals.size());
  if (normals.empty()) {
    r.reason = "no floor plane found (check the nominal T_base_cam and the scene)";
    return r;
  }
  const Eigen::Vector3d z = normal_sum.normalized();
  r.z_base_in_cam = z;
  r.floor_rms_m = rms_sum / normals.size();
  double ang2 = 0;
  for (const auto& n : normals) ang2 += std::pow(std::acos(std::clamp(n.dot(z), -1.0, 1.0)), 2);
  r.floor_normal_spread_deg = std::sqrt(ang2 / normals.size()) * 180.0 / M_PI;
  // The longest tag track gives the direction of motion.
  const std::vector<Eigen::Vector3d>* track = nullptr;
  for (const auto& [id, t] : tracks) {
    if (!track || t.size() > track->size()) track = &t;
  }
  if (!track || track->size() < 3) {
    r.reason = "no fixed landmark tracked during the drive";
    return r;
  }
  r.track_points = static_cast<int>(track->size());
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : *track) c += p;
  c /= track->size();
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const auto& p : *track) S += (p - c) * (p - c).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
  Eigen::Vector3d dir = es.eigenvectors().col(2);
  const Eigen::Vector3d span = track->back() - track->front();
  if (dir.dot(span) < 0) dir = -dir;
  r.track_length_m = span.norm();
  r.track_line_rms_m =
      std::sqrt(std::max(0.0, es.eigenvalues()(0) + es.eigenvalues()(1)) / track->size());
  if (r.track_length_m < config.min_track_length_m) {
    r.reason = "landmark track too short";
    return r;
  }
  // A fixed object moves by -motion in the camera frame.
  const Eigen::Vector3d x_meas = -dir;
  r.x_base_in_cam = x_meas;
  r.x_z_angle_deg = std::acos(std::clamp(x_meas.dot(z), -1.0, 1.0)) * 180.0 / M_PI;
  // Eq. (2)-(3): the floor normal is the more precise direction; x is made orthogonal to it.
  const Eigen::Vector3d x = (x_meas - x_meas.dot(z) * z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R_cam_base;
  R_cam_base << x, y, z;
  r.T_base_cam = Eigen::Isometry3d::Identity();
  r.T_base_cam.linear() = R_cam_base.transpose();
  r.T_base_cam.translation() = rc.T_base_cam.translation();  // mechanical measurement
  r.ok = true;
  return r;
}

}  // namespace tofslam::frontend
