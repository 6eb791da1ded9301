// Import speed of run_import --format rosbag (issue 17 target: >= 50 MB of bag per second on one
// core): writes a synthetic bag of 640x480 RGB-D frames at 30 Hz (16UC1 depth, rgb8 colour,
// CameraInfo, /tf_static, 100 Hz JointState; >= 200 MB by default), then times ImportRosbag.
//   rosbag_import_bench [--frames N] [--compression none|lz4|bz2]
#include <geometry_msgs/TransformStamped.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2_msgs/TFMessage.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "sensors/io/rosbag/rosbag_import.h"

namespace {

namespace fs = std::filesystem;

sensor_msgs::Image SyntheticImage(const std::string& encoding, int step_bytes, double t, int k) {
  sensor_msgs::Image img;
  img.header.stamp = ros::Time(t);
  img.header.frame_id = encoding == "16UC1" ? "camera_depth" : "camera_rgb";
  img.width = 640, img.height = 480, img.encoding = encoding;
  img.step = static_cast<uint32_t>(640 * step_bytes);
  img.data.resize(static_cast<size_t>(img.step) * 480);
  for (int y = 0; y < 480; ++y) {  // a smooth ramp with some texture: realistic PNG work
    for (int x = 0; x < 640 * step_bytes; ++x) {
      img.data[static_cast<size_t>(y) * img.step + x] =
          static_cast<uint8_t>((x / step_bytes + y + 3 * k + ((x * 7 + y * 13) % 5)) & 0xff);
    }
  }
  if (encoding == "16UC1") {  // depth 0.5 .. 4 m in millimetres
    for (size_t i = 0; i + 1 < img.data.size(); i += 2) {
      const uint16_t mm = static_cast<uint16_t>(500 + (i / 2 % 640) * 5 + k);
      img.data[i] = static_cast<uint8_t>(mm & 0xff),
      img.data[i + 1] = static_cast<uint8_t>(mm >> 8);
    }
  }
  return img;
}

sensor_msgs::CameraInfo Info(const std::string& frame, double t) {
  sensor_msgs::CameraInfo info;
  info.header.stamp = ros::Time(t);
  info.header.frame_id = frame;
  info.width = 640, info.height = 480;
  info.K = {525.0, 0, 319.5, 0, 525.0, 239.5, 0, 0, 1};
  return info;
}

void WriteBag(const std::string& path, int frames,
              rosbag::compression::CompressionType compression) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  bag.setCompression(compression);
  const double t0 = 1.0;
  tf2_msgs::TFMessage tf;
  geometry_msgs::TransformStamped mount;
  mount.header.frame_id = "base_link", mount.child_frame_id = "camera_depth";
  mount.transform.rotation.w = 1.0, mount.transform.translation.z = 0.5;
  tf.transforms.push_back(mount);
  bag.write("/tf_static", ros::Time(t0), tf);
  for (int k = 0; k < frames; ++k) {
    const double t = t0 + k / 30.0;
    bag.write("/camera/depth/image", ros::Time(t), SyntheticImage("16UC1", 2, t, k));
    bag.write("/camera/depth/camera_info", ros::Time(t), Info("camera_depth", t));
    bag.write("/camera/rgb/image_color", ros::Time(t), SyntheticImage("rgb8", 3, t, k));
    bag.write("/camera/rgb/camera_info", ros::Time(t), Info("camera_rgb", t));
  }
  bag.close();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ROS bag import speed"};
  int frames = 140;
  std::string compression = "none";
  app.add_option("--frames", frames, "RGB-D frames in the generated bag (1.5 MB each)")
      ->check(CLI::PositiveNumber);
  app.add_option("--compression", compression, "bag compression")
      ->check(CLI::IsMember({"none", "lz4", "bz2"}));
  CLI11_PARSE(app, argc, argv);
  const fs::path dir = fs::temp_directory_path() / ("rosbag-bench-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string bag = (dir / "bench.bag").string();
  std::fprintf(stderr, "rosbag_import_bench: writing %d frames into %s\n", frames, bag.c_str());
  WriteBag(bag, frames,
           compression == "lz4"   ? rosbag::compression::LZ4
           : compression == "bz2" ? rosbag::compression::BZ2
                                  : rosbag::compression::Uncompressed);
  const double mb = fs::file_size(bag) / 1e6;
  tofslam::RosbagImportOptions o;
  const auto start = std::chrono::steady_clock::now();
  const tofslam::RosbagImportResult r = tofslam::ImportRosbag(bag, (dir / "run").string(), o);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "bag %.1f MB (%s), %zu depth + %zu colour frames imported in %.2f s: %.1f MB/s "
      "(target >= 50 MB/s)\n",
      mb, compression.c_str(), r.depth_frames, r.color_images, s, mb / s);
  fs::remove_all(dir);
  return 0;
}
