// The transforms of a bag's /tf_static and /tf as a tree of frames, for the fixed mounts a run
// needs (T_base_cam, T_cam_rgb): every /tf_static transform, and the first /tf transform of each
// child frame that /tf_static does not have. Frame names are compared without a leading '/'.
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <string>
#include <utility>

namespace rosbag {
class Bag;
}

namespace tofslam {

// A tf frame name without its leading '/' (ROS 1 used both spellings).
std::string TfFrameName(const std::string& frame);

class RosbagTfTree {
 public:
  // Keeps the first transform given for a child frame (a frame has one parent).
  void Add(const std::string& parent, const std::string& child,
           const Eigen::Isometry3d& T_parent_child);
  // T_a_b (maps points of frame b into frame a) when both frames are in one tree.
  std::optional<Eigen::Isometry3d> Lookup(const std::string& a, const std::string& b) const;

 private:
  // The root of frame's tree and T_root_frame.
  std::pair<std::string, Eigen::Isometry3d> ToRoot(const std::string& frame) const;
  std::map<std::string, std::pair<std::string, Eigen::Isometry3d>>
      parent_of_;  // child -> (parent, T_parent_child)
};

// Reads /tf_static first, then /tf (topics of type tf2_msgs/TFMessage or tf/tfMessage).
RosbagTfTree ReadTfTree(const rosbag::Bag& bag, const std::map<std::string, std::string>& topics);

}  // namespace tofslam
