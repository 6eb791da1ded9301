// Known fiducial landmarks (landmarks.yaml): tag family, and per tag its id, edge size and pose.
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <string>

namespace tofslam {

struct Landmark {
  int id = 0;
  double size_m = 0.16;  // edge length of the black square (AprilTag convention)
  Eigen::Isometry3d T_world_tag = Eigen::Isometry3d::Identity();
};

struct LandmarkMap {
  std::string family = "tag36h11";
  std::map<int, Landmark> tags;

  const Landmark* Find(int id) const {
    auto it = tags.find(id);
    return it == tags.end() ? nullptr : &it->second;
  }
};

// Eq. (6) of the paper: the base pose that makes an observed tag coincide with its map pose,
// T_world_base = T_world_tag * (T_base_cam * T_cam_tag)^-1.
inline Eigen::Isometry3d BasePoseFromTag(const Eigen::Isometry3d& T_world_tag,
                                         const Eigen::Isometry3d& T_base_cam,
                                         const Eigen::Isometry3d& T_cam_tag) {
  return T_world_tag * (T_base_cam * T_cam_tag).inverse();
}

// The tag families libapriltag 3.3 provides (checked when landmarks.yaml is read, so that a
// misspelt family fails there instead of silently detecting nothing).
inline constexpr const char* kAprilTagFamilies[] = {
    "tag16h5",        "tag25h9",        "tag36h10",         "tag36h11",        "tagCircle21h7",
    "tagCircle49h12", "tagCustom48h12", "tagStandard41h12", "tagStandard52h13"};
bool IsAprilTagFamilyName(const std::string& name);

// Throws InputError naming file, line and field (unknown family, negative or duplicate ids, bad
// size, bad pose).
LandmarkMap LoadLandmarkMap(const std::string& path);
std::string LandmarkMapToYaml(const LandmarkMap& map);
void SaveLandmarkMap(const std::string& path, const LandmarkMap& map);

}  // namespace tofslam
