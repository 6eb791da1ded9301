// Converts a ROS 1 bag (what robots with a depth camera and wheels log) into a run directory:
// depth, amplitude and colour images, CameraInfo intrinsics, T_base_cam from /tf_static (or
// /tf), wheel ticks from sensor_msgs/JointState or reported odometry from nav_msgs/Odometry
// (odometry_increments.txt), ground truth from a PoseStamped or Odometry topic or from /tf. Topics
// are found by message type (flags choose when there are several); the TUM RGB-D layout needs no
// flags. Built on Debian's librosbag (uncompressed, bz2 and lz4 bags); a build without it keeps the
// API and reports "built without ROS bag support".
#pragma once

#include <array>
#include <functional>
#include <string>

namespace tofslam {

struct RosbagImportOptions {
  // Empty: found by type (depth: 16UC1 / 32FC1 Image; amplitude: a 16-bit Image whose topic
  // names amplitude, intensity or ir; colour: rgb8 / bgr8 / mono8 Image or CompressedImage).
  std::string depth_topic, amplitude_topic, color_topic;
  std::string joint_state_topic;  // wheel positions (rad) -> ticks
  // nav_msgs/Odometry -> odometry_increments.txt (its twist covariance, read as the velocity's
  // variance over one second, gives the increments' variances: var = var_twist * dt / 1 s; an
  // all-zero covariance leaves the pipeline's noise model). Empty: the one Odometry topic that is
  // not the ground truth, when the bag has no JointState.
  std::string odometry_topic;
  std::string groundtruth_topic;  // PoseStamped or Odometry; empty: the one PoseStamped topic
  // "PARENT:CHILD": ground truth from the /tf transforms PARENT -> CHILD (a motion-capture
  // frame, e.g. world:kinect), instead of a topic. One direct transform, not a chain.
  std::string groundtruth_tf;
  bool groundtruth_is_camera = false;  // the poses are of the depth camera, not of base_frame
  std::string base_frame = "base_link";
  // Joint names of the left and right (encoder) wheels and, for Ackermann robots, the steering
  // joint; empty: the JointState names containing "left", "right" and "steer".
  std::array<std::string, 3> wheel_joints;
  // run.yaml whose calibration covers what a bag does not carry (wheel geometry, ToF range and
  // modulation, colour rate); intrinsics and mounts found in the bag replace its values.
  std::string calibration_yaml;
  std::string landmarks_yaml;  // copied into the run when given
  // Depth PNG value per metre: 0 keeps 16UC1 millimetres as they are (or the template's scale)
  // and stores 32FC1 metres at 5000 per metre (TUM's 0.2 mm).
  double depth_scale_per_m = 0.0;
  std::function<void(size_t done, size_t total)> progress;  // messages read, for a progress line
};

struct RosbagImportResult {
  size_t depth_frames = 0, amplitude_frames = 0, color_images = 0, encoder_samples = 0;
  size_t odometry_poses = 0;
  size_t groundtruth_poses = 0;
  std::string depth_topic, color_topic, odometry_topic;  // the topics used
};

// False when this build has no ROS bag support (then ImportRosbag throws).
bool RosbagSupported();

// Writes dst (which must not exist, or be an empty folder) all at once: into a staging folder
// that is renamed at the end, so an error leaves nothing behind. Throws InputError
// "BAG:0: topic T message N: what is wrong" for bad content (a truncated bag, no depth topic --
// the message lists the topics --, an unknown encoding, NaN, non-increasing stamps).
RosbagImportResult ImportRosbag(const std::string& bag_path, const std::string& dst_dir,
                                const RosbagImportOptions& options = {});

}  // namespace tofslam
