// TUM trajectory lines: "stamp tx ty tz qx qy qz qw" <-> stamped Eigen::Isometry3d.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace tofslam {

struct StampedPose {
  double stamp = 0.0;  // seconds
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

// The pose of a time-ordered, non-empty trajectory at stamp t: interpolated between the two
// neighbouring poses (sensors/geometry.h InterpolatePoseAt), the nearest end outside them.
Eigen::Isometry3d PoseAtStamp(const std::vector<StampedPose>& trajectory, double t);

// Parses the 8 fields of a TUM line. The quaternion must be finite and of unit norm within 1e-3
// (it is normalized afterwards). Throws InputError(file, line, ...) naming the bad field.
StampedPose ParseTumFields(const std::vector<std::string>& fields, const std::string& file,
                           int line);
// Parses a whole line (for tests and tools).
StampedPose ParseTumLine(const std::string& text, const std::string& file = "<string>",
                         int line = 1);
// "stamp tx ty tz qx qy qz qw" with enough digits for sub-micrometre round trips.
std::string FormatTumLine(double stamp, const Eigen::Isometry3d& pose);

// Reads a TUM file; stamps must increase strictly. Throws InputError.
std::vector<StampedPose> ReadTumFile(const std::string& path);
// Writes atomically (temporary name, then rename).
void WriteTumFile(const std::string& path, const std::vector<StampedPose>& poses,
                  const std::string& header_comment = "");

}  // namespace tofslam
