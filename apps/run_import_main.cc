// run_import --format 7scenes|rosbag SRC DST: converts other layouts into a tofslam run directory.
#include <CLI/CLI.hpp>
#include <array>
#include <cstdio>
#include <iostream>
#include <string>
#include <utility>

#include "sensors/interrupt_cleanup.h"
#include "sensors/io/import_7scenes.h"
#include "sensors/io/rosbag/rosbag_import.h"

namespace {

void Progress(const char* unit, size_t done, size_t total) {
  std::fprintf(stderr, "\rrun_import: %zu/%zu %s", done, total, unit);
  if (done == total) std::fprintf(stderr, "\n");
}

// "LEFT,RIGHT[,STEERING]" -> the three joint names.
std::array<std::string, 3> SplitJoints(const std::string& s) {
  std::array<std::string, 3> names;
  size_t i = 0, start = 0;
  for (size_t k = 0; k <= s.size() && i < 3; ++k) {
    if (k == s.size() || s[k] == ',') names[i++] = s.substr(start, k - start), start = k + 1;
  }
  return names;
}

struct Args {
  std::string format = "7scenes", src, dst, wheel_joints;
  double rate_hz = 30.0;
  bool default_intrinsics = false;
  tofslam::RosbagImportOptions bag;
};

void AddOptions(CLI::App& app, Args* a) {
  tofslam::RosbagImportOptions& bag = a->bag;
  app.add_option("--format", a->format, "source layout: 7scenes (folder) or rosbag (ROS 1 .bag)")
      ->check(CLI::IsMember({"7scenes", "rosbag"}));
  app.add_option("--rate", a->rate_hz, "7scenes: frame rate for stamps (Hz)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--default-intrinsics", a->default_intrinsics,
               "7scenes: without camera-intrinsics.txt, use the nominal 585 px calibration");
  app.add_option("--depth-topic", bag.depth_topic, "rosbag: depth Image topic (default: by type)");
  app.add_option("--amplitude-topic", bag.amplitude_topic, "rosbag: amplitude Image topic");
  app.add_option("--color-topic", bag.color_topic, "rosbag: colour Image or CompressedImage topic");
  app.add_option("--joint-state-topic", bag.joint_state_topic,
                 "rosbag: JointState topic of the wheels");
  app.add_option(
      "--odometry-topic", bag.odometry_topic,
      "rosbag: nav_msgs/Odometry used as the robot's odometry (default: the one Odometry "
      "topic, when the bag has no JointState)");
  app.add_option("--wheel-joints", a->wheel_joints, "rosbag: LEFT,RIGHT[,STEERING] joint names");
  app.add_option("--groundtruth-topic", bag.groundtruth_topic,
                 "rosbag: PoseStamped or Odometry ground truth");
  app.add_option("--groundtruth-tf", bag.groundtruth_tf,
                 "rosbag: PARENT:CHILD, ground truth from the /tf transforms PARENT -> CHILD");
  app.add_flag("--groundtruth-is-camera", bag.groundtruth_is_camera,
               "rosbag: the ground-truth poses are of the depth camera, not the base");
  app.add_option("--base-frame", bag.base_frame, "rosbag: the robot's base frame in /tf");
  app.add_option("--calibration", bag.calibration_yaml,
                 "rosbag: run.yaml for what a bag does not carry (wheels, ToF range)");
  app.add_option("--landmarks", bag.landmarks_yaml, "rosbag: landmarks.yaml to copy into the run");
  app.add_option("--depth-scale", bag.depth_scale_per_m,
                 "rosbag: depth PNG values per metre (0: automatic)");
  app.add_option("SRC", a->src, "source folder (7scenes) or bag file (rosbag)")->required();
  app.add_option("DST", a->dst, "run directory to write")->required();
}

int Run(Args a) {
  if (a.format == "rosbag") {
    if (!a.wheel_joints.empty()) a.bag.wheel_joints = SplitJoints(a.wheel_joints);
    a.bag.progress = [](size_t done, size_t total) { Progress("messages", done, total); };
    const tofslam::RosbagImportResult r = tofslam::ImportRosbag(a.src, a.dst, a.bag);
    std::cout << "imported " << r.depth_frames << " depth frames (" << r.depth_topic << "), "
              << r.color_images << " colour images, " << r.encoder_samples << " wheel samples, "
              << r.odometry_poses << " odometry poses"
              << (r.odometry_topic.empty() ? "" : " (" + r.odometry_topic + ")") << ", "
              << r.groundtruth_poses << " ground-truth poses into " << a.dst << "\n";
    return 0;
  }
  tofslam::Import7ScenesOptions options;
  options.rate_hz = a.rate_hz;
  options.default_intrinsics = a.default_intrinsics;
  options.progress = [](size_t done, size_t total) {
    if (done % 50 == 0 || done == total) Progress("frames", done, total);
  };
  const size_t n = tofslam::Import7Scenes(a.src, a.dst, options);
  std::cout << "imported " << n << " frames into " << a.dst << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  tofslam::InstallInterruptCleanup();  // no orphan temporary files on SIGINT / SIGTERM
  CLI::App app{"Convert a dataset into a tofslam run directory"};
  Args a;
  AddOptions(app, &a);
  CLI11_PARSE(app, argc, argv);
  try {
    return Run(std::move(a));
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
}
