#include "sensors/io/import_7scenes.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <regex>
#include <stdexcept>
#include <vector>

#include "sensors/input_error.h"
#include "sensors/io/image_io.h"
#include "sensors/io/run_writer.h"
#include "sensors/io/staging_dir.h"
#include "sensors/text_table.h"

namespace tofslam {

namespace fs = std::filesystem;

namespace {

Eigen::Isometry3d ReadPoseMatrix(const std::string& path) {
  const std::vector<TextRow> rows = ReadTextTable(path);
  if (rows.size() != 4) throw InputError(path, 0, "expected a 4x4 matrix (4 lines)");
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    RequireFieldCount(path, rows[r], 4, 4, "m0 m1 m2 m3");
    for (int c = 0; c < 4; ++c) {
      M(r, c) = ParseDouble(path, rows[r].line, "m" + std::to_string(r) + std::to_string(c),
                            rows[r].fields[c]);
    }
  }
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-2 || R.determinant() < 0.9) {
    throw InputError(path, 1, "rotation part is not a rotation matrix");
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

}  // namespace

size_t Import7Scenes(const std::string& src_dir, const std::string& dst_dir,
                     const Import7ScenesOptions& options) {
  if (!fs::is_directory(src_dir)) throw InputError(src_dir, 0, "source directory does not exist");
  std::vector<int> frames;
  const std::regex re("frame-(\\d{6})\\.depth\\.png");
  for (const auto& entry : fs::directory_iterator(src_dir)) {
    std::smatch m;
    const std::string name = entry.path().filename().string();
    if (std::regex_match(name, m, re)) frames.push_back(std::stoi(m[1]));
  }
  std::sort(frames.begin(), frames.end());
  if (frames.empty()) throw InputError(src_dir, 0, "no frame-NNNNNN.depth.png files found");

  RunConfig config;
  config.name = fs::path(src_dir).filename().string();
  config.groundtruth_frame = GroundTruthFrame::kCamera;
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx_px = k.fy_px = 585.0;
  k.cx_px = 320.0;
  k.cy_px = 240.0;
  const std::string kpath = (fs::path(src_dir) / "camera-intrinsics.txt").string();
  if (!fs::exists(kpath) && !options.default_intrinsics) {
    throw InputError(kpath, 0,
                     "missing (7-Scenes folders ship it; allow the nominal 585 px calibration "
                     "explicitly with --default-intrinsics)");
  }
  if (!(options.rate_hz > 0) || !std::isfinite(options.rate_hz)) {
    throw std::invalid_argument("rate_hz must be positive");
  }
  if (fs::exists(kpath)) {
    const std::vector<TextRow> rows = ReadTextTable(kpath);
    if (rows.size() != 3 || rows[0].fields.size() != 3 || rows[1].fields.size() != 3) {
      throw InputError(kpath, 0, "expected a 3x3 matrix");
    }
    k.fx_px = ParseDouble(kpath, rows[0].line, "fx", rows[0].fields[0]);
    k.cx_px = ParseDouble(kpath, rows[0].line, "cx", rows[0].fields[2]);
    k.fy_px = ParseDouble(kpath, rows[1].line, "fy", rows[1].fields[1]);
    k.cy_px = ParseDouble(kpath, rows[1].line, "cy", rows[1].fields[2]);
    if (const std::string e = k.Validate(); !e.empty()) throw InputError(kpath, rows[0].line, e);
  }
  config.tof.intrinsics = k;
  config.tof.depth_scale_per_m = 1000.0;
  config.tof.min_range_m = 0.3;
  config.tof.max_range_m = 6.0;
  config.tof.rate_hz = options.rate_hz;
  config.tof.modulation_frequency_hz = 1e6;  // structured light: no phase wrap in range
  config.has_rgb = true;
  config.rgb.intrinsics = k;  // 7-Scenes' nominal calibration; depth is not registered to colour
  config.rgb.rate_hz = options.rate_hz;

  StagingDir staging(dst_dir, StagingDir::Existing::kRefuse);
  RunWriter writer(staging.path(), config);
  size_t done = 0;
  bool with_poses = false;
  for (int n : frames) {
    char stem[32];
    std::snprintf(stem, sizeof(stem), "frame-%06d", n);
    const fs::path base = fs::path(src_dir) / stem;
    const double stamp = n / options.rate_hz;
    DepthFrame f;
    f.stamp = stamp;
    f.depth = ReadDepthPng(base.string() + ".depth.png");
    for (uint16_t& v : f.depth.data) {
      if (v == 65535) v = 0;  // 7-Scenes marks invalid depth with 0 or 65535
    }
    writer.AddDepth(f);
    const std::string color = base.string() + ".color.jpg";
    if (fs::exists(color)) {
      ReadColorImage(color);              // validates before copying
      writer.AddColorFile(stamp, color);  // byte copy: no re-encoding loss
    }
    const std::string pose = base.string() + ".pose.txt";
    if (done == 0) with_poses = fs::exists(pose);
    if (fs::exists(pose) != with_poses) {
      throw InputError(pose, 0,
                       with_poses ? "missing (the first frame has a pose file)"
                                  : "exists although the first frame has none");
    }
    if (with_poses) writer.AddGroundTruth(stamp, ReadPoseMatrix(pose));
    ++done;
    if (options.progress) options.progress(done, frames.size());
  }
  writer.Close();
  staging.Commit();
  return done;
}

}  // namespace tofslam
