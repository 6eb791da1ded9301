// The kidnap fault: at start_s the robot is lifted, carried distance_m along its own path
// (negative: backwards) during duration_s, and put down; then it drives on from there. While it
// is carried the wheels do not turn (no encoder samples, and the tick counts resume unchanged)
// and the cameras are off, but the ground truth stays continuous. KidnappedPath maps simulation
// time onto the path: t -> path time tau(t), with tau frozen and the pose interpolated along the
// path during a carry, and shifted by the carry afterwards.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "sensors/sim/trajectory.h"

namespace tofslam::sim {

struct Kidnap {
  double start_s = 0.0;
  double duration_s = 0.0;
  double distance_m = 0.0;  // along the path, from where the robot was lifted
  std::string Validate() const;
};

class KidnappedPath {
 public:
  // Throws std::invalid_argument for an invalid or overlapping kidnap.
  KidnappedPath(const Trajectory& path, std::vector<Kidnap> kidnaps);

  bool Carried(double t) const;
  // The end of the carry that t is in (t when not carried).
  double CarryEnd(double t) const;
  PathState At(double t) const;
  Eigen::Isometry3d T_world_base(double t) const;

 private:
  struct Piece {
    Kidnap kidnap;
    double s_from = 0.0, s_to = 0.0;  // arc length lifted and put down
    double tau_offset_after = 0.0;    // path time = t + offset after this carry
  };
  double PathTime(double t) const;  // not during a carry
  double TimeAtArcLength(double s) const;

  const Trajectory& path_;
  std::vector<Piece> pieces_;  // in time order
};

}  // namespace tofslam::sim
