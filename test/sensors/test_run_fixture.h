// A tiny valid run written with RunWriter into a fresh temporary folder, for the reader tests.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "sensors/io/run_writer.h"
#include "test/temp_dir.h"

namespace tofslam::testing {

inline RunConfig SmallConfig() {
  RunConfig c;
  c.name = "tiny";
  c.tof.intrinsics.width_px = 8;
  c.tof.intrinsics.height_px = 6;
  c.tof.intrinsics.fx_px = 10;
  c.tof.intrinsics.fy_px = 10;
  c.tof.intrinsics.cx_px = 3.5;
  c.tof.intrinsics.cy_px = 2.5;
  c.tof.rate_hz = 10;
  c.has_rgb = true;
  c.rgb.intrinsics = c.tof.intrinsics;
  c.rgb.rate_hz = 10;
  c.has_wheels = true;
  c.wheels.rate_hz = 100;
  c.T_base_cam.translation() = Eigen::Vector3d(0.1, 0.2, 0.3);
  return c;
}

// Writes a 1 s run: 10 depth+amplitude frames, 10 colour images, 100 encoder samples, 101 gt poses.
inline std::string WriteTinyRun(const std::string& tag) {
  const std::string dir = MakeTempDir(tag);
  RunConfig c = SmallConfig();
  RunWriter w(dir, c);
  for (int i = 0; i < 100; ++i) w.AddEncoder({i * 0.01, i * 10, i * 11, false, 0.0});
  for (int i = 0; i < 10; ++i) {
    DepthFrame f;
    f.stamp = 0.005 + i * 0.1;
    f.depth = ImageU16(8, 6, static_cast<uint16_t>(1000 + i));
    f.amplitude = ImageU16(8, 6, 100);
    w.AddDepth(f);
    ColorImage img;
    img.stamp = 0.007 + i * 0.1;
    img.image = ImageRgb8(8, 6);
    w.AddColor(img);
  }
  for (int i = 0; i <= 100; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation().x() = 0.01 * i;
    w.AddGroundTruth(i * 0.01, T);
  }
  LandmarkMap lm;
  Landmark landmark;
  landmark.id = 3;
  landmark.size_m = 0.2;
  landmark.T_world_tag.translation() = Eigen::Vector3d(1, 2, 0.5);
  lm.tags[3] = landmark;
  w.SetLandmarks(lm);
  w.Close();
  return dir;
}

inline std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void WriteAll(const std::string& path, const std::string& s) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << s;
}

}  // namespace tofslam::testing
