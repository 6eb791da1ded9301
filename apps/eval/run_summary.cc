#include "apps/eval/run_summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace tofslam {

namespace {

StreamSummary Summarize(const std::string& name, const std::vector<double>& stamps,
                        double nominal_rate_hz) {
  StreamSummary s;
  s.name = name;
  s.count = stamps.size();
  s.nominal_rate_hz = nominal_rate_hz;
  if (stamps.empty()) return s;
  s.first_stamp = stamps.front();
  s.last_stamp = stamps.back();
  const double duration = s.last_stamp - s.first_stamp;
  if (stamps.size() > 1 && duration > 0) s.rate_hz = (stamps.size() - 1) / duration;
  const double rate = nominal_rate_hz > 0 ? nominal_rate_hz : s.rate_hz;
  if (rate > 0) {
    const double limit = 2.0 / rate;
    for (size_t i = 1; i < stamps.size(); ++i) {
      const double dt = stamps[i] - stamps[i - 1];
      if (dt > limit) s.gaps.push_back({stamps[i - 1], dt});
    }
  }
  return s;
}

template <typename T, typename F>
std::vector<double> Stamps(const std::vector<T>& v, F f) {
  std::vector<double> out;
  out.reserve(v.size());
  for (const T& e : v) out.push_back(f(e));
  return out;
}

std::string Fmt(const char* f, double a) {
  char buf[128];
  std::snprintf(buf, sizeof(buf), f, a);
  return buf;
}

std::string PoseSummary(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d t = T.translation();
  const Eigen::Matrix3d& R = T.linear();
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const double pitch = -std::asin(std::max(-1.0, std::min(1.0, R(2, 0))));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  char buf[192];
  std::snprintf(buf, sizeof(buf), "t = [%.4f %.4f %.4f] m, rpy = [%.3f %.3f %.3f] deg", t.x(),
                t.y(), t.z(), roll * 180.0 / M_PI, pitch * 180.0 / M_PI, yaw * 180.0 / M_PI);
  return buf;
}

}  // namespace

RunSummary SummarizeRun(const RunReader& run) {
  RunSummary s;
  const RunConfig& c = run.config();
  s.name = c.name;
  s.duration_s = run.EndStamp() - run.StartStamp();
  auto stamp_of_image = [](const ImageEntry& e) { return e.stamp; };
  s.streams.push_back(Summarize("depth", Stamps(run.depth(), stamp_of_image), c.tof.rate_hz));
  if (!run.amplitude().empty()) {
    s.streams.push_back(
        Summarize("amplitude", Stamps(run.amplitude(), stamp_of_image), c.tof.rate_hz));
  }
  if (!run.rgb().empty()) {
    s.streams.push_back(
        Summarize("rgb", Stamps(run.rgb(), stamp_of_image), c.has_rgb ? c.rgb.rate_hz : 0.0));
  }
  if (!run.encoders().empty()) {
    s.streams.push_back(Summarize(
        "odometry", Stamps(run.encoders(), [](const EncoderSample& e) { return e.stamp; }),
        c.has_wheels ? c.wheels.rate_hz : 0.0));
  }
  if (!run.odometry_poses().empty()) {
    s.streams.push_back(Summarize(
        "odometry_increments",
        Stamps(run.odometry_poses(), [](const OdometryPoseSample& e) { return e.stamp; }), 0.0));
  }
  if (!run.groundtruth().empty()) {
    s.streams.push_back(
        Summarize("groundtruth",
                  Stamps(run.groundtruth(), [](const StampedPose& p) { return p.stamp; }), 0.0));
    const auto& gt = run.groundtruth();
    for (size_t i = 1; i < gt.size(); ++i) {
      s.groundtruth_path_length_m +=
          (gt[i].pose.translation() - gt[i - 1].pose.translation()).norm();
    }
  }
  if (run.landmarks()) s.landmark_count = run.landmarks()->tags.size();
  return s;
}

namespace {

void FormatStreams(const RunSummary& s, std::ostringstream& o) {
  for (const StreamSummary& st : s.streams) {
    char buf[256];
    std::snprintf(buf, sizeof(buf), "  %-12s %7zu msgs  %8.2f Hz", st.name.c_str(), st.count,
                  st.rate_hz);
    o << buf;
    if (st.nominal_rate_hz > 0) o << Fmt("  (nominal %.1f Hz)", st.nominal_rate_hz);
    o << "  gaps > 2 periods: " << st.gaps.size() << "\n";
    for (size_t i = 0; i < st.gaps.size() && i < 5; ++i) {
      char g[128];
      std::snprintf(g, sizeof(g), "      gap of %.3f s after %.6f\n", st.gaps[i].second,
                    st.gaps[i].first);
      o << g;
    }
    if (st.gaps.size() > 5) o << "      ... " << st.gaps.size() - 5 << " more\n";
  }
}

void FormatCalibration(const RunConfig& c, std::ostringstream& o) {
  const CameraIntrinsics& k = c.tof.intrinsics;
  char buf[320];
  std::snprintf(buf, sizeof(buf),
                "  tof:        %dx%d px, fx %.2f fy %.2f cx %.2f cy %.2f, fov %.1fx%.1f deg, "
                "f_mod %.1f MHz (unambiguous %.3f m), depth scale %.0f/m, range %.2f..%.2f m\n",
                k.width_px, k.height_px, k.fx_px, k.fy_px, k.cx_px, k.cy_px,
                k.HorizontalFovRad() * 180 / M_PI, k.VerticalFovRad() * 180 / M_PI,
                c.tof.modulation_frequency_hz / 1e6, c.tof.UnambiguousRangeM(),
                c.tof.depth_scale_per_m, c.tof.min_range_m, c.tof.max_range_m);
  o << buf;
  if (c.has_rgb) {
    const CameraIntrinsics& r = c.rgb.intrinsics;
    std::snprintf(buf, sizeof(buf), "  rgb:        %dx%d px, fx %.2f fy %.2f, fov %.1f deg\n",
                  r.width_px, r.height_px, r.fx_px, r.fy_px, r.HorizontalFovRad() * 180 / M_PI);
    o << buf;
    o << "  T_cam_rgb:  " << PoseSummary(c.T_cam_rgb) << "\n";
  }
  o << "  T_base_cam: " << PoseSummary(c.T_base_cam) << "\n";
  if (c.has_wheels) {
    const WheelParameters& w = c.wheels;
    std::snprintf(buf, sizeof(buf),
                  "  wheels:     %s, %.0f ticks/rev, radii %.4f/%.4f m, track %.3f m, "
                  "wheelbase %.3f m\n",
                  ToString(w.model).c_str(), w.ticks_per_revolution, w.left_wheel_radius_m,
                  w.right_wheel_radius_m, w.track_width_m, w.wheelbase_m);
    o << buf;
  }
}

}  // namespace

std::string FormatRunSummary(const RunReader& run, const RunSummary& s) {
  const RunConfig& c = run.config();
  std::ostringstream o;
  o << "run:          " << run.dir() << (run.has_run_yaml() ? "" : "  (TUM folder, no run.yaml)")
    << "\n";
  o << "name:         " << s.name << "\n";
  o << "duration:     " << Fmt("%.3f s", s.duration_s) << "  (" << Fmt("%.6f", run.StartStamp())
    << " .. " << Fmt("%.6f", run.EndStamp()) << ")\n";
  o << "streams:\n";
  FormatStreams(s, o);
  o << "calibration:\n";
  FormatCalibration(c, o);
  o << "landmarks:    " << s.landmark_count;
  if (run.landmarks()) o << " (" << run.landmarks()->family << ")";
  o << "\n";
  if (!run.groundtruth().empty()) {
    const auto& gt = run.groundtruth();
    const double closure = (gt.back().pose.translation() - gt.front().pose.translation()).norm();
    o << "ground truth: " << gt.size() << " poses ("
      << (c.groundtruth_frame == GroundTruthFrame::kBase ? "T_world_base" : "T_world_cam")
      << "), path length " << Fmt("%.3f m", s.groundtruth_path_length_m) << ", start-end distance "
      << Fmt("%.3f m", closure) << "\n";
  } else {
    o << "ground truth: none\n";
  }
  return o.str();
}

}  // namespace tofslam
