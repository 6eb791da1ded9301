#include "sensors/sim/trajectory.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "sensors/geometry.h"

namespace tofslam::sim {

std::string PathConfig::Validate() const {
  if (waypoints_m.empty()) return "path needs at least one waypoint";
  if (closed && waypoints_m.size() < 3) return "a closed path needs at least 3 waypoints";
  if (laps < 1 || laps > 100) return "laps must be in [1, 100]";
  if (laps > 1 && !closed) return "laps > 1 needs a closed path";
  if (!(corner_radius_m >= 0)) return "corner_radius_m must be >= 0";
  if (!(speed_mps > 0)) return "speed_mps must be positive";
  if (!(accel_mps2 > 0)) return "accel_mps2 must be positive";
  if (!(start_hold_s >= 0) || !(end_hold_s >= 0)) return "hold times must be >= 0";
  return "";
}

namespace {

// Unit direction of edge i -> i+1 (the last edge of a closed path ends at waypoint 0).
Eigen::Vector2d EdgeDirection(const std::vector<Eigen::Vector2d>& w, size_t i) {
  const Eigen::Vector2d d = w[(i + 1) % w.size()] - w[i];
  if (d.norm() < 1e-9) throw std::invalid_argument("repeated waypoint in path");
  return Eigen::Vector2d(d / d.norm());
}

// The fillet at a waypoint with an incoming and an outgoing edge.
struct Corner {
  Eigen::Vector2d in, out;  // tangent points
  double turn = 0.0;        // signed turning angle
};

// Fillets at every waypoint with an incoming and an outgoing edge; throws when two fillets take
// more than their edge.
std::vector<Corner> Fillets(const PathConfig& config) {
  const auto& w = config.waypoints_m;
  const size_t n = w.size();
  const size_t first = config.closed ? 0 : 1, last = config.closed ? n : n - 1;
  std::vector<Corner> corners(n);
  std::vector<double> used(n, 0.0);  // tangent length taken at each end of edge i
  for (size_t i = first; i < last; ++i) {
    const Eigen::Vector2d a = EdgeDirection(w, (i + n - 1) % n), b = EdgeDirection(w, i);
    const double turn = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
    const double tl = config.corner_radius_m * std::tan(0.5 * std::abs(turn));
    corners[i] = {w[i] - a * tl, w[i] + b * tl, turn};
    used[(i + n - 1) % n] += tl;
    used[i] += tl;
  }
  for (size_t i = 0; i < (config.closed ? n : n - 1); ++i) {
    if (used[i] > (w[(i + 1) % n] - w[i]).norm() + 1e-9) {
      throw std::invalid_argument("corner_radius_m too large for path edge " + std::to_string(i));
    }
  }
  return corners;
}

// Appends lines and arcs end to end, keeping the arc length and the unwrapped heading.
class SegmentChain {
 public:
  SegmentChain(double heading, double corner_radius_m)
      : heading_(heading), radius_m_(corner_radius_m) {}
  void Line(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { Add(a, (b - a).norm(), 0.0); }
  void Arc(const Corner& c) {
    if (std::abs(c.turn) < 1e-9 || radius_m_ == 0.0) return;
    Add(c.in, radius_m_ * std::abs(c.turn), (c.turn > 0 ? 1.0 : -1.0) / radius_m_);
  }
  double length_m() const { return s_; }
  std::vector<PathSegment> segments;

 private:
  void Add(const Eigen::Vector2d& p, double len, double curvature) {
    if (len <= 1e-12) return;
    segments.push_back({p, heading_, s_, len, curvature});
    s_ += len;
    heading_ += curvature * len;
  }
  double heading_, radius_m_, s_ = 0.0;
};

// A closed path starts and ends in the middle of its first edge (after `laps` laps); an open one
// runs first to last.
SegmentChain ChainPath(const PathConfig& config, const std::vector<Corner>& corners) {
  const auto& w = config.waypoints_m;
  const size_t n = w.size();
  const Eigen::Vector2d d0 = EdgeDirection(w, 0);
  SegmentChain chain(std::atan2(d0.y(), d0.x()), config.corner_radius_m);
  if (config.closed) {
    const Eigen::Vector2d mid = 0.5 * (w[0] + w[1]);
    chain.Line(mid, corners[1].in);
    for (int lap = 0; lap < config.laps; ++lap) {
      for (size_t k = 1; k <= n; ++k) {
        const size_t i = k % n;
        const bool end = k == n && lap + 1 == config.laps;
        chain.Arc(corners[i]);
        chain.Line(corners[i].out, end ? mid : corners[(i + 1) % n].in);
      }
    }
  } else {
    Eigen::Vector2d p = w[0];
    for (size_t i = 1; i + 1 < n; ++i) {
      chain.Line(p, corners[i].in);
      chain.Arc(corners[i]);
      p = corners[i].out;
    }
    chain.Line(p, w[n - 1]);
  }
  return chain;
}

}  // namespace

Trajectory Trajectory::Build(const PathConfig& config) {
  const std::string err = config.Validate();
  if (!err.empty()) throw std::invalid_argument(err);
  Trajectory tr;
  tr.config_ = config;
  if (config.waypoints_m.size() >= 2) {
    SegmentChain chain = ChainPath(config, Fillets(config));
    tr.segments_ = std::move(chain.segments);
    tr.length_m_ = chain.length_m();
  }
  tr.SetSpeedProfile();
  return tr;
}

// Trapezoidal speed profile over length L (triangular when too short to reach speed_mps).
void Trajectory::SetSpeedProfile() {
  const double L = length_m_, a = config_.accel_mps2;
  v_peak_ = std::min(config_.speed_mps, std::sqrt(a * L));
  t_accel_ = v_peak_ / a;
  t_cruise_ = L > 0 ? (L - v_peak_ * t_accel_) / v_peak_ : 0.0;
  if (L <= 0) t_accel_ = 0.0;
  duration_s_ = config_.start_hold_s + 2.0 * t_accel_ + t_cruise_ + config_.end_hold_s;
}

double Trajectory::ArcLengthAt(double t) const {
  if (length_m_ <= 0) return 0.0;
  const double a = config_.accel_mps2;
  double tm = t - config_.start_hold_s;
  if (tm <= 0) return 0.0;
  if (tm < t_accel_) return 0.5 * a * tm * tm;
  const double s_accel = 0.5 * a * t_accel_ * t_accel_;
  tm -= t_accel_;
  if (tm < t_cruise_) return s_accel + v_peak_ * tm;
  tm -= t_cruise_;
  if (tm < t_accel_) return s_accel + v_peak_ * t_cruise_ + v_peak_ * tm - 0.5 * a * tm * tm;
  return length_m_;
}

double Trajectory::SpeedAt(double t) const {
  if (length_m_ <= 0) return 0.0;
  double tm = t - config_.start_hold_s;
  if (tm <= 0) return 0.0;
  if (tm < t_accel_) return config_.accel_mps2 * tm;
  tm -= t_accel_;
  if (tm < t_cruise_) return v_peak_;
  tm -= t_cruise_;
  if (tm < t_accel_) return v_peak_ - config_.accel_mps2 * tm;
  return 0.0;
}

PathState Trajectory::StateAtArcLength(double s) const {
  PathState st;
  if (segments_.empty()) {
    st.position_m = config_.waypoints_m.front();
    st.yaw_rad = WrapAngle(config_.yaw_rad);
    return st;
  }
  s = std::clamp(s, 0.0, length_m_);
  size_t i = 0;
  while (i + 1 < segments_.size() && s >= segments_[i + 1].start_s) ++i;
  const PathSegment& g = segments_[i];
  const double ds = std::clamp(s - g.start_s, 0.0, g.length);
  const double h = g.start_heading + g.curvature * ds;
  if (g.curvature == 0.0) {
    st.position_m = g.start + ds * Eigen::Vector2d(std::cos(h), std::sin(h));
  } else {
    const double r = 1.0 / g.curvature;
    st.position_m = g.start + r * Eigen::Vector2d(std::sin(h) - std::sin(g.start_heading),
                                                  std::cos(g.start_heading) - std::cos(h));
  }
  st.yaw_rad = WrapAngle(h);
  st.heading_change_rad = h - segments_.front().start_heading;
  st.arc_length_m = s;
  st.curvature_per_m = g.curvature;
  return st;
}

PathState Trajectory::At(double t) const {
  PathState st = StateAtArcLength(ArcLengthAt(t));
  st.speed_mps = SpeedAt(t);
  return st;
}

Eigen::Isometry3d Trajectory::T_world_base(double t) const {
  const PathState st = At(t);
  return Se2ToSe3(st.position_m.x(), st.position_m.y(), st.yaw_rad);
}

}  // namespace tofslam::sim
