#include "sensors/sim/kidnap.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sensors/geometry.h"

namespace tofslam::sim {

std::string Kidnap::Validate() const {
  if (!(start_s >= 0) || !std::isfinite(start_s)) return "start_s: must be >= 0";
  if (!(duration_s > 0) || !std::isfinite(duration_s)) return "duration_s: must be positive";
  if (!std::isfinite(distance_m)) return "distance_m: must be finite";
  return "";
}

KidnappedPath::KidnappedPath(const Trajectory& path, std::vector<Kidnap> kidnaps) : path_(path) {
  std::sort(kidnaps.begin(), kidnaps.end(),
            [](const Kidnap& a, const Kidnap& b) { return a.start_s < b.start_s; });
  for (const Kidnap& k : kidnaps) {
    const std::string e = k.Validate();
    if (!e.empty()) throw std::invalid_argument("kidnap: " + e);
    if (!pieces_.empty()) {
      const Kidnap& p = pieces_.back().kidnap;
      if (k.start_s < p.start_s + p.duration_s)
        throw std::invalid_argument("kidnap: overlapping kidnaps");
    }
    Piece piece;
    piece.kidnap = k;
    piece.s_from = path_.ArcLengthAt(PathTime(k.start_s));
    piece.s_to = std::clamp(piece.s_from + k.distance_m, 0.0, path_.length_m());
    // Driving on from the put-down point: path time there, minus the time the carry took.
    piece.tau_offset_after = TimeAtArcLength(piece.s_to) - (k.start_s + k.duration_s);
    pieces_.push_back(piece);
  }
}

double KidnappedPath::PathTime(double t) const {
  double offset = 0.0;
  for (const Piece& p : pieces_) {
    if (t >= p.kidnap.start_s + p.kidnap.duration_s) offset = p.tau_offset_after;
  }
  return t + offset;
}

// The first path time at which the arc length reaches s (bisection: arc length never decreases).
double KidnappedPath::TimeAtArcLength(double s) const {
  double lo = 0.0, hi = path_.duration_s();
  if (path_.ArcLengthAt(lo) >= s) return lo;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (path_.ArcLengthAt(mid) < s) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return hi;
}

bool KidnappedPath::Carried(double t) const { return CarryEnd(t) != t; }

double KidnappedPath::CarryEnd(double t) const {
  for (const Piece& p : pieces_) {
    const double end = p.kidnap.start_s + p.kidnap.duration_s;
    if (t >= p.kidnap.start_s && t < end) return end;
  }
  return t;
}

PathState KidnappedPath::At(double t) const {
  for (const Piece& p : pieces_) {
    const Kidnap& k = p.kidnap;
    if (t >= k.start_s && t < k.start_s + k.duration_s) {
      const double f = (t - k.start_s) / k.duration_s;
      PathState st = path_.StateAtArcLength(p.s_from + f * (p.s_to - p.s_from));
      st.speed_mps = (p.s_to - p.s_from) / k.duration_s;
      return st;
    }
  }
  return path_.At(PathTime(t));
}

Eigen::Isometry3d KidnappedPath::T_world_base(double t) const {
  const PathState st = At(t);
  return Se2ToSe3(st.position_m.x(), st.position_m.y(), st.yaw_rad);
}

}  // namespace tofslam::sim
