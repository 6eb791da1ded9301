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

// Throws InputError naming file, line and field (duplicate ids, bad size, bad pose).
LandmarkMap LoadLandmarkMap(const std::string& path);
std::string LandmarkMapToYaml(const LandmarkMap& map);
void SaveLandmarkMap(const std::string& path, const LandmarkMap& map);

}  // namespace tofslam
