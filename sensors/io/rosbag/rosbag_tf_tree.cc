#include "sensors/io/rosbag/rosbag_tf_tree.h"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tf2_msgs/TFMessage.h>

#include <cmath>
#include <string>
#include <vector>

#include "sensors/input_error.h"
#include "sensors/io/rosbag/rosbag_message_check.h"

namespace tofslam {
std::string TfFrameName(const std::string& frame) {
  return !frame.empty() && frame[0] == '/' ? frame.substr(1) : frame;
}

void RosbagTfTree::Add(const std::string& parent, const std::string& child,
                       const Eigen::Isometry3d& T_parent_child) {
  parent_of_.emplace(TfFrameName(child), std::make_pair(TfFrameName(parent), T_parent_child));
}

std::pair<std::string, Eigen::Isometry3d> RosbagTfTree::ToRoot(const std::string& frame) const {
  std::string f = TfFrameName(frame);
  Eigen::Isometry3d T_root_frame = Eigen::Isometry3d::Identity();
  for (size_t hops = 0; hops <= parent_of_.size(); ++hops) {  // bounded: a cycle ends the walk
    const auto it = parent_of_.find(f);
    if (it == parent_of_.end()) break;
    T_root_frame = it->second.second * T_root_frame;
    f = it->second.first;
  }
  return {f, T_root_frame};
}

std::optional<Eigen::Isometry3d> RosbagTfTree::Lookup(const std::string& a,
                                                      const std::string& b) const {
  if (a.empty() || b.empty()) return std::nullopt;
  const auto [root_a, T_root_a] = ToRoot(a);
  const auto [root_b, T_root_b] = ToRoot(b);
  if (root_a != root_b) return std::nullopt;
  return T_root_a.inverse() * T_root_b;
}

RosbagTfTree ReadTfTree(const rosbag::Bag& bag, const std::map<std::string, std::string>& topics) {
  RosbagTfTree tree;
  for (const char* name : {"/tf_static", "/tf"}) {
    const auto it = topics.find(name);
    if (it == topics.end()) continue;
    rosbag::View view(bag, rosbag::TopicQuery(std::string(name)), ros::Time(0, 0), ros::TIME_MAX);
    size_t index = 0;
    for (const rosbag::MessageInstance& m : view) {
      std::string error;
      const auto msg = DecodeChecked<tf2_msgs::TFMessage>(m, &error);
      if (!error.empty()) {
        throw InputError(
            bag.getFileName(), 0,
            std::string("topic ") + name + " message " + std::to_string(index) + ": " + error);
      }
      ++index;
      if (!msg) continue;
      for (const auto& t : msg->transforms) {
        const auto& r = t.transform.rotation;
        const auto& p = t.transform.translation;
        Eigen::Quaterniond q(r.w, r.x, r.y, r.z);
        if (!(q.norm() > 0.5) || !q.coeffs().allFinite() || !std::isfinite(p.x + p.y + p.z))
          continue;
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.linear() = q.normalized().toRotationMatrix();
        T.translation() = Eigen::Vector3d(p.x, p.y, p.z);
        tree.Add(t.header.frame_id, t.child_frame_id, T);
      }
    }
  }
  return tree;
}

}  // namespace tofslam
