#include "backend/mrclam_dataset.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "backend/measurement_models.h"
#include "sensors/geometry.h"
#include "sensors/input_error.h"

namespace tofslam::backend {
namespace {

// Rows of numbers; '#' comments and blank lines skipped; each row must have `n` numbers.
std::vector<std::pair<int, std::vector<double>>> ReadRows(const std::string& path, int n,
                                                          bool time_series = true) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open");
  std::vector<std::pair<int, std::vector<double>>> rows;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream s(line);
    std::vector<double> v(n);
    for (int k = 0; k < n; ++k)
      if (!(s >> v[k]) || !std::isfinite(v[k]))
        throw InputError(path, line_no, "expected " + std::to_string(n) + " numbers");
    // Every file is a time series: a stamp that goes back is a corrupt or concatenated file.
    if (time_series && !rows.empty() && v[0] < rows.back().second[0]) {
      throw InputError(path, line_no,
                       "time " + std::to_string(v[0]) + " s goes back from " +
                           std::to_string(rows.back().second[0]) + " s");
    }
    rows.push_back({line_no, v});
  }
  return rows;
}

// An id column (subject or barcode number) as an int; InputError when it is not a small integer.
int IdOf(const std::string& path, int line, double v) {
  if (!(v >= 0 && v <= 1e6) || v != std::floor(v)) {
    throw InputError(path, line, "id " + std::to_string(v) + " is not an integer in 0..1000000");
  }
  return static_cast<int>(v);
}

}  // namespace

MrclamData LoadMrclam(const std::string& dir, int robot) {
  MrclamData d;
  const std::string r = dir + "/Robot" + std::to_string(robot) + "_";
  std::map<int, int> barcode_to_subject;
  const std::string barcodes = dir + "/Barcodes.dat", landmarks = dir + "/Landmark_Groundtruth.dat";
  for (const auto& [ln, v] : ReadRows(barcodes, 2, false))
    barcode_to_subject[IdOf(barcodes, ln, v[1])] = IdOf(barcodes, ln, v[0]);
  for (const auto& [ln, v] : ReadRows(landmarks, 5, false))
    d.landmarks[IdOf(landmarks, ln, v[0])] = {v[1], v[2]};
  for (const auto& [ln, v] : ReadRows(r + "Odometry.dat", 3))
    d.odometry.push_back({v[0], v[1], v[2]});
  for (const auto& [ln, v] : ReadRows(r + "Groundtruth.dat", 4))
    d.groundtruth.push_back({v[0], {v[1], v[2], v[3]}});
  for (const auto& [ln, v] : ReadRows(r + "Measurement.dat", 4)) {
    auto it = barcode_to_subject.find(IdOf(r + "Measurement.dat", ln, v[1]));
    if (it == barcode_to_subject.end() || !d.landmarks.count(it->second)) {
      ++d.skipped_sightings;
      continue;
    }
    d.sightings.push_back({v[0], it->second, v[2], v[3]});
  }
  auto by_stamp = [](const auto& a, const auto& b) { return a.stamp < b.stamp; };
  std::stable_sort(d.odometry.begin(), d.odometry.end(), by_stamp);
  std::stable_sort(d.sightings.begin(), d.sightings.end(), by_stamp);
  std::stable_sort(d.groundtruth.begin(), d.groundtruth.end(), by_stamp);
  if (d.odometry.empty()) throw InputError(r + "Odometry.dat", 0, "no odometry rows");
  if (d.groundtruth.size() < 2) throw InputError(r + "Groundtruth.dat", 0, "fewer than 2 rows");
  return d;
}

bool MrclamTruthAt(const MrclamData& d, double stamp, Eigen::Vector3d* out) {
  const auto& g = d.groundtruth;
  if (stamp < g.front().stamp || stamp > g.back().stamp) return false;
  auto it = std::lower_bound(g.begin(), g.end(), stamp,
                             [](const MrclamData::Truth& t, double s) { return t.stamp < s; });
  if (it == g.begin()) {
    *out = it->xy_yaw;
    return true;
  }
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double alpha = b.stamp > a.stamp ? (stamp - a.stamp) / (b.stamp - a.stamp) : 0.0;
  out->head<2>() = (1 - alpha) * a.xy_yaw.head<2>() + alpha * b.xy_yaw.head<2>();
  out->z() = WrapAngle(a.xy_yaw.z() + alpha * WrapAngle(b.xy_yaw.z() - a.xy_yaw.z()));
  return true;
}

namespace {

// Keyframe stamps: every sighting stamp, plus fillers so that no gap exceeds the interval.
std::vector<double> KeyframeStamps(const MrclamData& d, double t_begin, double t_end,
                                   double max_interval_s) {
  std::vector<double> stamps = {t_begin};
  for (const auto& s : d.sightings) {
    if (s.stamp <= t_begin || s.stamp > t_end) continue;
    while (s.stamp - stamps.back() > max_interval_s)
      stamps.push_back(stamps.back() + max_interval_s);
    if (s.stamp - stamps.back() > 1e-6) stamps.push_back(s.stamp);
  }
  while (t_end - stamps.back() > max_interval_s) stamps.push_back(stamps.back() + max_interval_s);
  return stamps;
}

// The piecewise-constant (v, ω) commands integrated keyframe to keyframe, with the covariance of
// (x, y, yaw) in the previous keyframe's frame propagated step by step.
class CommandIntegrator {
 public:
  CommandIntegrator(const MrclamData& d, const MrclamNoise& noise, double t_begin)
      : d_(d), noise_(noise), t_(t_begin) {
    // The command in force at time t is the last one logged at or before t.
    while (oi_ + 1 < d_.odometry.size() && d_.odometry[oi_ + 1].stamp <= t_) ++oi_;
  }

  // The motion from the previous stamp to `stamp` as an odometry measurement (6x6 information;
  // z, roll and pitch held tight).
  RelativePoseMeasurement IntegrateTo(double stamp) {
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
    while (t_ < stamp - 1e-9) {
      while (oi_ + 1 < d_.odometry.size() && d_.odometry[oi_ + 1].stamp <= t_) ++oi_;
      double t_next = stamp;
      if (oi_ + 1 < d_.odometry.size()) t_next = std::min(t_next, d_.odometry[oi_ + 1].stamp);
      Step(t_next - t_, &x, &P);
      t_ = t_next;
    }
    return Measurement(x, P);
  }

 private:
  // One step of the command in force over dt: the exact arc (midpoint heading) in the body frame
  // of the current state, and the covariance propagated through it.
  void Step(double dt, Eigen::Vector3d* x, Eigen::Matrix3d* P) const {
    const double v = d_.odometry[oi_].v_mps, w = d_.odometry[oi_].omega_radps;
    const double ds = v * dt, dth = w * dt;
    const Eigen::Vector3d u(ds * std::cos(0.5 * dth), ds * std::sin(0.5 * dth), dth);
    Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
    const double c = std::cos(x->z()), s = std::sin(x->z());
    F(0, 2) = -s * u.x() - c * u.y();
    F(1, 2) = c * u.x() - s * u.y();
    Eigen::Matrix3d G = Eigen::Matrix3d::Identity();
    G.topLeftCorner<2, 2>() << c, -s, s, c;
    const double a = std::abs(ds);
    const Eigen::Vector3d q(
        std::pow(noise_.alpha_forward * a, 2) + noise_.rate_m * noise_.rate_m * dt,
        std::pow(noise_.alpha_lateral * a, 2) + noise_.rate_m * noise_.rate_m * dt,
        std::pow(noise_.alpha_turn * dth, 2) + std::pow(noise_.alpha_turn_per_m * a, 2) +
            noise_.rate_rad * noise_.rate_rad * dt);
    *P = F * *P * F.transpose() + G * q.asDiagonal() * G.transpose();
    *x = PlanarCompose(*x, u);
  }

  // Covariance in the current keyframe's tangent (right perturbation): rotate xy by -yaw.
  static RelativePoseMeasurement Measurement(const Eigen::Vector3d& x, const Eigen::Matrix3d& P) {
    Eigen::Matrix3d Rb = Eigen::Matrix3d::Identity();
    Rb.topLeftCorner<2, 2>() = Eigen::Rotation2Dd(-x.z()).toRotationMatrix();
    const Eigen::Matrix3d Pb = Rb * P * Rb.transpose() + 1e-10 * Eigen::Matrix3d::Identity();
    Matrix6d cov = Matrix6d::Zero();
    const int idx[3] = {0, 1, 5};
    for (int r = 0; r < 3; ++r)
      for (int cc = 0; cc < 3; ++cc) cov(idx[r], idx[cc]) = Pb(r, cc);
    cov(2, 2) = cov(3, 3) = cov(4, 4) = 1e-6;  // planar robot: z, roll, pitch do not move
    RelativePoseMeasurement m;
    m.T_a_b = Se2ToSe3(x);
    m.information = cov.inverse();
    return m;
  }

  const MrclamData& d_;
  const MrclamNoise& noise_;
  size_t oi_ = 0;
  double t_;
};

// Sightings at a keyframe's stamp (keyframes sit exactly on sighting stamps); *si moves past the
// earlier ones.
std::vector<RangeBearingObservation> SightingsAt(const MrclamData& d, const MrclamNoise& noise,
                                                 double stamp, size_t* si) {
  std::vector<RangeBearingObservation> out;
  while (*si < d.sightings.size() && d.sightings[*si].stamp < stamp - 1e-6) ++*si;
  for (size_t j = *si; j < d.sightings.size() && d.sightings[j].stamp <= stamp + 1e-6; ++j) {
    RangeBearingObservation o;
    o.landmark_id = d.sightings[j].subject;
    o.range_m = d.sightings[j].range_m;
    o.bearing_rad = d.sightings[j].bearing_rad;
    o.sigma_range_m = noise.sigma_range_m;
    o.sigma_bearing_rad = noise.sigma_bearing_rad;
    out.push_back(o);
  }
  return out;
}

}  // namespace

std::vector<KeyframeMeasurements> MrclamKeyframes(const MrclamData& d, const MrclamNoise& noise) {
  const double t_begin = std::max(d.odometry.front().stamp, d.groundtruth.front().stamp);
  const double t_end = std::min(d.odometry.back().stamp, d.groundtruth.back().stamp);
  const std::vector<double> stamps =
      KeyframeStamps(d, t_begin, t_end, noise.max_keyframe_interval_s);
  CommandIntegrator odometry(d, noise, t_begin);
  std::vector<KeyframeMeasurements> out;
  size_t si = 0;
  for (size_t k = 0; k < stamps.size(); ++k) {
    KeyframeMeasurements m;
    m.keyframe_id = static_cast<int64_t>(k);
    m.stamp = stamps[k];
    if (k > 0) m.odometry = odometry.IntegrateTo(m.stamp);
    m.range_bearing = SightingsAt(d, noise, m.stamp, &si);
    out.push_back(m);
  }
  return out;
}

}  // namespace tofslam::backend
