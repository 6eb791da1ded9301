#include "sensors/io/tum_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "sensors/atomic_file.h"
#include "sensors/geometry.h"
#include "sensors/input_error.h"
#include "sensors/text_table.h"

namespace tofslam {

Eigen::Isometry3d PoseAtStamp(const std::vector<StampedPose>& trajectory, double t) {
  const auto b = std::lower_bound(trajectory.begin(), trajectory.end(), t,
                                  [](const StampedPose& p, double s) { return p.stamp < s; });
  if (b == trajectory.begin()) return b->pose;
  if (b == trajectory.end()) return trajectory.back().pose;
  const StampedPose& a = *(b - 1);
  return InterpolatePoseAt(a.stamp, a.pose, b->stamp, b->pose, t);
}

StampedPose ParseTumFields(const std::vector<std::string>& fields, const std::string& file,
                           int line) {
  static const char* kNames[8] = {"stamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  if (fields.size() != 8) {
    throw InputError(file, line,
                     "expected 'stamp tx ty tz qx qy qz qw' but found " +
                         std::to_string(fields.size()) + " fields");
  }
  double v[8];
  for (int i = 0; i < 8; ++i) v[i] = ParseDouble(file, line, kNames[i], fields[i]);
  Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
  const double n = q.norm();
  if (std::abs(n - 1.0) > 1e-3) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), "quaternion (qx qy qz qw) has norm %.6f, expected 1", n);
    throw InputError(file, line, buf);
  }
  q.normalize();
  StampedPose sp;
  sp.stamp = v[0];
  sp.pose.setIdentity();
  sp.pose.linear() = q.toRotationMatrix();
  sp.pose.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
  return sp;
}

StampedPose ParseTumLine(const std::string& text, const std::string& file, int line) {
  std::istringstream ss(text);
  std::vector<std::string> fields;
  std::string f;
  while (ss >> f) fields.push_back(f);
  return ParseTumFields(fields, file, line);
}

std::string FormatTumLine(double stamp, const Eigen::Isometry3d& pose) {
  Eigen::Quaterniond q(pose.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;  // one canonical sign
  const Eigen::Vector3d& t = pose.translation();
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%.6f %.9f %.9f %.9f %.9f %.9f %.9f %.9f", stamp, t.x(), t.y(),
                t.z(), q.x(), q.y(), q.z(), q.w());
  return buf;
}

std::vector<StampedPose> ReadTumFile(const std::string& path) {
  std::vector<StampedPose> out;
  for (const TextRow& row : ReadTextTable(path)) {
    StampedPose sp = ParseTumFields(row.fields, path, row.line);
    if (!out.empty() && sp.stamp <= out.back().stamp) {
      throw InputError(path, row.line,
                       "stamp " + FormatStamp(sp.stamp) + " does not increase (previous " +
                           FormatStamp(out.back().stamp) + ")");
    }
    out.push_back(sp);
  }
  return out;
}

void WriteTumFile(const std::string& path, const std::vector<StampedPose>& poses,
                  const std::string& header_comment) {
  std::string content;
  if (!header_comment.empty()) content += "# " + header_comment + "\n";
  content += "# stamp tx ty tz qx qy qz qw\n";
  for (const StampedPose& p : poses) content += FormatTumLine(p.stamp, p.pose) + "\n";
  WriteFileAtomic(path, content);
}

}  // namespace tofslam
