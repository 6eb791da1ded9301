#include "sensors/io/odometry_increments.h"

#include <cmath>
#include <cstdio>

#include "sensors/input_error.h"
#include "sensors/text_table.h"

namespace tofslam {

namespace {

constexpr const char* kPoseNames[8] = {"stamp", "dx", "dy", "dz", "qx", "qy", "qz", "qw"};
constexpr const char* kVarianceNames[6] = {"var_x",    "var_y",     "var_z",
                                           "var_roll", "var_pitch", "var_yaw"};

// %.17g: a double read back is the same double (the increments compose, so no rounding here).
std::string Exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

}  // namespace

std::string FormatOdometryIncrementLine(double stamp, const Eigen::Isometry3d& T_prev_curr,
                                        const Matrix6d& increment_covariance) {
  Eigen::Quaterniond q(T_prev_curr.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;
  const Eigen::Vector3d& t = T_prev_curr.translation();
  std::string line = FormatStamp(stamp);
  for (double v : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) line += " " + Exact(v);
  if (!increment_covariance.diagonal().isZero(0.0)) {
    for (int i = 0; i < 6; ++i) line += " " + Exact(increment_covariance(i, i));
  }
  return line;
}

std::vector<OdometryPoseSample> ReadOdometryIncrements(const std::string& path) {
  const std::vector<TextRow> rows = ReadTextTable(path);
  if (rows.empty()) {
    throw InputError(path, 1, "lists no odometry increments (remove the file if there are none)");
  }
  std::vector<OdometryPoseSample> out;
  out.reserve(rows.size());
  Eigen::Isometry3d T_odom_base = Eigen::Isometry3d::Identity();
  for (const TextRow& row : rows) {
    if (row.fields.size() != 8 && row.fields.size() != 14) {
      throw InputError(path, row.line,
                       "expected 'stamp dx dy dz qx qy qz qw [var_x var_y var_z var_roll "
                       "var_pitch var_yaw]' but found " +
                           std::to_string(row.fields.size()) + " fields");
    }
    double v[8];
    for (int i = 0; i < 8; ++i) v[i] = ParseDouble(path, row.line, kPoseNames[i], row.fields[i]);
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3) {
      throw InputError(
          path, row.line,
          "quaternion (qx qy qz qw) has norm " + FormatDouble(q.norm()) + ", expected 1");
    }
    Eigen::Isometry3d increment = Eigen::Isometry3d::Identity();
    increment.linear() = q.normalized().toRotationMatrix();
    increment.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    OdometryPoseSample s;
    s.stamp = v[0];
    if (!out.empty() && s.stamp <= out.back().stamp) {
      throw InputError(path, row.line,
                       "stamp " + FormatStamp(s.stamp) + " does not increase (previous " +
                           FormatStamp(out.back().stamp) + ")");
    }
    for (int i = 0; row.fields.size() == 14 && i < 6; ++i) {
      const double v = ParseDouble(path, row.line, kVarianceNames[i], row.fields[8 + i]);
      if (!(v >= 0.0) || !std::isfinite(v)) {
        throw InputError(path, row.line,
                         std::string(kVarianceNames[i]) + " must be >= 0 and finite");
      }
      s.increment_covariance(i, i) = v;
    }
    T_odom_base = out.empty() ? increment : T_odom_base * increment;
    s.T_odom_base = T_odom_base;
    out.push_back(s);
  }
  return out;
}

}  // namespace tofslam
