#include "sensors/io/rosbag/rosbag_export.h"

#include <stdexcept>

#ifndef TOFSLAM_HAVE_ROSBAG

namespace tofslam {

void WriteRosbagExport(const std::string& path, const RosbagExportInput&) {
  throw std::runtime_error(path +
                           ": built without ROS bag support (install librosbag-dev and rebuild)");
}

}  // namespace tofslam

#else

#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2_msgs/TFMessage.h>
#include <unistd.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <cstring>
#include <filesystem>

namespace tofslam {
namespace {

namespace fs = std::filesystem;

// librosbag refuses record time 0 (runs that start at 0 s): the earliest valid time instead.
ros::Time RecordTime(double stamp) {
  const ros::Time t = ros::Time(std::max(stamp, 0.0));
  return t < ros::TIME_MIN ? ros::TIME_MIN : t;
}

geometry_msgs::Pose ToPose(const Eigen::Isometry3d& T) {
  geometry_msgs::Pose p;
  const Eigen::Quaterniond q(T.linear());
  p.position.x = T.translation().x(), p.position.y = T.translation().y(),
  p.position.z = T.translation().z();
  p.orientation.x = q.x(), p.orientation.y = q.y(), p.orientation.z = q.z(),
  p.orientation.w = q.w();
  return p;
}

void WriteFrames(rosbag::Bag& bag, const RosbagExportInput& in) {
  for (const StampedPose& f : in.frames) {
    nav_msgs::Odometry odom;
    odom.header.stamp = ros::Time(std::max(f.stamp, 0.0));
    odom.header.frame_id = in.world_frame;
    odom.child_frame_id = in.base_frame;
    odom.pose.pose = ToPose(f.pose);
    bag.write("/tofslam/odometry", RecordTime(f.stamp), odom);
    geometry_msgs::TransformStamped t;
    t.header = odom.header;
    t.child_frame_id = in.base_frame;
    const geometry_msgs::Pose p = odom.pose.pose;
    t.transform.translation.x = p.position.x, t.transform.translation.y = p.position.y;
    t.transform.translation.z = p.position.z, t.transform.rotation = p.orientation;
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(t);
    bag.write("/tf", RecordTime(f.stamp), tf);
  }
}

sensor_msgs::PointCloud2 MapCloud(const RosbagExportInput& in, const std_msgs::Header& header) {
  sensor_msgs::PointCloud2 cloud;
  cloud.header = header;
  sensor_msgs::PointCloud2Modifier modifier(cloud);
  modifier.setPointCloud2FieldsByString(2, "xyz", "rgb");
  modifier.resize(in.voxels.size());
  sensor_msgs::PointCloud2Iterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z");
  sensor_msgs::PointCloud2Iterator<uint8_t> r(cloud, "r"), g(cloud, "g"), b(cloud, "b");
  for (const ColoredVoxel& v : in.voxels) {
    *x = static_cast<float>(v.center_m.x()), *y = static_cast<float>(v.center_m.y());
    *z = static_cast<float>(v.center_m.z());
    *r = v.rgb[0], *g = v.rgb[1], *b = v.rgb[2];
    ++x, ++y, ++z, ++r, ++g, ++b;
  }
  return cloud;
}

visualization_msgs::MarkerArray MapMarkers(const RosbagExportInput& in,
                                           const std_msgs::Header& header) {
  visualization_msgs::Marker m;
  m.header = header;
  m.ns = "tofslam_map";
  m.type = visualization_msgs::Marker::CUBE_LIST;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = in.voxel_size_m;
  m.color.a = 1.0;
  for (const ColoredVoxel& v : in.voxels) {
    geometry_msgs::Point p;
    p.x = v.center_m.x(), p.y = v.center_m.y(), p.z = v.center_m.z();
    m.points.push_back(p);
    std_msgs::ColorRGBA c;
    c.r = v.rgb[0] / 255.0f, c.g = v.rgb[1] / 255.0f, c.b = v.rgb[2] / 255.0f, c.a = 1.0f;
    m.colors.push_back(c);
  }
  visualization_msgs::MarkerArray array;
  array.markers.push_back(m);
  return array;
}

}  // namespace

void WriteRosbagExport(const std::string& path, const RosbagExportInput& in) {
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid()) + ".bag";
  try {
    rosbag::Bag bag(tmp, rosbag::bagmode::Write);
    WriteFrames(bag, in);
    const double last = in.frames.empty() ? 0.0 : in.frames.back().stamp;
    std_msgs::Header header;
    header.stamp = ros::Time(std::max(last, 0.0));
    header.frame_id = in.world_frame;
    nav_msgs::Path trajectory;
    trajectory.header = header;
    for (const StampedPose& k : in.keyframes) {
      geometry_msgs::PoseStamped ps;
      ps.header.stamp = ros::Time(std::max(k.stamp, 0.0));
      ps.header.frame_id = in.world_frame;
      ps.pose = ToPose(k.pose);
      trajectory.poses.push_back(ps);
    }
    bag.write("/tofslam/path", RecordTime(last), trajectory);
    bag.write("/tofslam/map_cloud", RecordTime(last), MapCloud(in, header));
    bag.write("/tofslam/map_markers", RecordTime(last), MapMarkers(in, header));
    bag.close();
    fs::rename(tmp, path);
  } catch (const std::exception& e) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw std::runtime_error(path + ": cannot write the bag: " + e.what());
  }
}

}  // namespace tofslam

#endif  // TOFSLAM_HAVE_ROSBAG
