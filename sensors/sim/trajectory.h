// The robot's true planar motion: a path through waypoints whose corners are rounded with
// circular arcs (continuous heading), driven with a trapezoidal speed profile (accelerate, cruise,
// brake to a stop at the end), with optional standstill before and after. A closed path starts and
// ends in the middle of its first edge, so the loop closes exactly; it may be driven several laps
// (revisits for loop closing). The base frame (rear axle
// centre for Ackermann, wheel axle centre for differential drive) follows the path with its x axis
// along the tangent; z = 0, no roll or pitch.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace tofslam::sim {

struct PathConfig {
  std::vector<Eigen::Vector2d> waypoints_m;  // one waypoint: the robot stands still there
  bool closed = false;
  int laps = 1;  // times a closed path is driven (> 1 only when closed)
  double corner_radius_m = 1.0;
  double speed_mps = 0.8;
  double accel_mps2 = 0.4;
  double start_hold_s = 0.5;
  double end_hold_s = 0.5;
  double yaw_rad = 0.0;  // heading when standing still (single waypoint)
  std::string Validate() const;
};

struct PathState {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  double yaw_rad = 0.0;             // wrapped to (-pi, pi]
  double heading_change_rad = 0.0;  // unwrapped yaw minus the start yaw
  double arc_length_m = 0.0;
  double curvature_per_m = 0.0;
  double speed_mps = 0.0;
};

// One piece of the path: a line (curvature 0) or a circular arc, parametrized by arc length.
struct PathSegment {
  Eigen::Vector2d start;
  double start_heading = 0.0;  // unwrapped
  double start_s = 0.0;
  double length = 0.0;
  double curvature = 0.0;
};

class Trajectory {
 public:
  // Throws std::invalid_argument when the path cannot be built (corner radius too large for an
  // edge, repeated waypoints, ...).
  static Trajectory Build(const PathConfig& config);

  double duration_s() const { return duration_s_; }
  double length_m() const { return length_m_; }
  double ArcLengthAt(double t) const;
  double SpeedAt(double t) const;
  PathState StateAtArcLength(double s) const;
  PathState At(double t) const;
  Eigen::Isometry3d T_world_base(double t) const;

 private:
  void SetSpeedProfile();

  PathConfig config_;
  std::vector<PathSegment> segments_;
  double length_m_ = 0.0;
  double duration_s_ = 0.0;
  // Speed profile.
  double v_peak_ = 0.0, t_accel_ = 0.0, t_cruise_ = 0.0;
};

}  // namespace tofslam::sim
