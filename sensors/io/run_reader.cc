#include "sensors/io/run_reader.h"

#include <algorithm>
#include <filesystem>

#include "sensors/encoder_ticks.h"
#include "sensors/input_error.h"
#include "sensors/io/encoder_fields.h"
#include "sensors/io/image_io.h"
#include "sensors/io/odometry_increments.h"
#include "sensors/io/run_config_io.h"
#include "sensors/text_table.h"

namespace tofslam {

namespace fs = std::filesystem;

namespace {

std::vector<ImageEntry> ReadImageList(const std::string& dir, const std::string& name,
                                      bool check_exist) {
  const std::string path = (fs::path(dir) / name).string();
  std::vector<ImageEntry> out;
  const std::vector<TextRow> rows = ReadTextTable(path);
  if (rows.empty())
    throw InputError(path, 1, "lists no images (remove the file if there are none)");
  for (const TextRow& row : rows) {
    RequireFieldCount(path, row, 2, 2, "stamp path");
    ImageEntry e;
    e.stamp = ParseDouble(path, row.line, "stamp", row.fields[0]);
    e.path = (fs::path(dir) / row.fields[1]).string();
    e.list_file = path;
    e.line = row.line;
    if (!out.empty() && e.stamp <= out.back().stamp) {
      throw InputError(path, row.line,
                       "stamp " + FormatStamp(e.stamp) + " does not increase (previous " +
                           FormatStamp(out.back().stamp) + ")");
    }
    if (check_exist && !fs::is_regular_file(e.path)) {
      throw InputError(path, row.line, "listed image '" + row.fields[1] + "' is missing");
    }
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<EncoderSample> ReadOdometry(const std::string& path) {
  std::vector<EncoderSample> out;
  const std::vector<TextRow> rows = ReadTextTable(path);
  if (rows.empty())
    throw InputError(path, 1, "lists no encoder samples (remove the file if there are none)");
  for (const TextRow& row : rows) {
    RequireFieldCount(path, row, 3, 4, "stamp left_ticks right_ticks [steering_rad]");
    EncoderSample s;
    std::string error;
    if (!ParseEncoderFields(row.fields, &s, &error)) throw InputError(path, row.line, error);
    if (!out.empty() && s.stamp <= out.back().stamp) {
      throw InputError(path, row.line,
                       "stamp " + FormatStamp(s.stamp) + " does not increase (previous " +
                           FormatStamp(out.back().stamp) + ")");
    }
    out.push_back(s);
  }
  return out;
}

// Unwraps counters of run.yaml's wheels.counter_bits and drops impossible tick jumps (counted).
std::vector<EncoderSample> UnwrapTicks(const std::vector<EncoderSample>& raw,
                                       const WheelParameters& wheels, EncoderTickStats* stats) {
  EncoderTickUnwrapper unwrapper(wheels);
  std::vector<EncoderSample> out;
  out.reserve(raw.size());
  for (const EncoderSample& s : raw) {
    EncoderSample u;
    if (unwrapper.Accept(s, &u)) out.push_back(u);
  }
  *stats = unwrapper.stats();
  return out;
}

// Rethrows an image error with the list file and line that named the image.
[[noreturn]] void RethrowWithList(const InputError& e, const ImageEntry& entry) {
  throw InputError(entry.list_file, entry.line, e.what());
}

}  // namespace

namespace {

// A TUM RGB-D folder (no run.yaml): depth in 1/5000 m by default, ground truth of the camera.
RunConfig TumFolderConfig(const fs::path& root, const RunOpenOptions& options) {
  RunConfig c;
  c.name = root.filename().string();
  c.groundtruth_frame = GroundTruthFrame::kCamera;
  c.tof.intrinsics = options.intrinsics.value_or(CameraIntrinsics::KinectDefault());
  c.tof.depth_scale_per_m = options.tum_depth_scale_per_m;
  c.tof.min_range_m = 0.3;
  c.tof.max_range_m = 8.0;
  c.tof.rate_hz = 30.0;
  c.tof.modulation_frequency_hz = 1e6;  // structured light: no practical wrap
  c.has_rgb = fs::exists(root / "rgb.txt");
  c.rgb.intrinsics = c.tof.intrinsics;
  c.rgb.rate_hz = 30.0;
  return c;
}

}  // namespace

RunReader RunReader::Open(const std::string& dir, const RunOpenOptions& options) {
  RunReader r;
  r.dir_ = dir;
  if (!fs::is_directory(dir)) throw InputError(dir, 0, "run directory does not exist");
  const fs::path root(dir);
  const std::string run_yaml = (root / "run.yaml").string();
  if (fs::exists(run_yaml)) {
    r.has_run_yaml_ = true;
    r.config_ = LoadRunConfig(run_yaml);
  } else if (fs::exists(root / "depth.txt") && fs::exists(root / "rgb.txt")) {
    r.config_ = TumFolderConfig(root, options);  // only a folder with the TUM layout
  } else {
    throw InputError(run_yaml, 0,
                     "missing: not a run directory (no run.yaml) and not a TUM RGB-D folder "
                     "(no depth.txt and rgb.txt)");
  }
  if (!fs::exists(root / "depth.txt") && !fs::exists(root / "odometry.txt") &&
      !fs::exists(root / "odometry_increments.txt")) {
    throw InputError((root / "depth.txt").string(), 0,
                     "empty run: neither depth.txt nor odometry.txt (nor odometry_increments.txt) "
                     "exists");
  }
  r.ReadImageStreams(options);
  r.ReadOdometryStreams();
  if (fs::exists(root / "groundtruth.txt")) {
    r.groundtruth_ = ReadTumFile((root / "groundtruth.txt").string());
  }
  if (fs::exists(root / "landmarks.yaml")) {
    r.landmarks_ = LoadLandmarkMap((root / "landmarks.yaml").string());
  }
  if (r.depth_.empty() && r.encoders_.empty() && r.odometry_poses_.empty()) {
    throw InputError((root / "depth.txt").string(), 0,
                     "empty run: no depth frames and no odometry");
  }
  r.MergeEvents();
  return r;
}

void RunReader::ReadImageStreams(const RunOpenOptions& options) {
  const fs::path root(dir_);
  if (fs::exists(root / "depth.txt")) {
    depth_ = ReadImageList(dir_, "depth.txt", options.check_images_exist);
  }
  if (fs::exists(root / "amplitude.txt")) {
    const std::string path = (root / "amplitude.txt").string();
    amplitude_ = ReadImageList(dir_, "amplitude.txt", options.check_images_exist);
    if (amplitude_.size() != depth_.size()) {
      throw InputError(path, 0,
                       "has " + std::to_string(amplitude_.size()) + " images but depth.txt has " +
                           std::to_string(depth_.size()) + " (they must share stamps)");
    }
    for (size_t i = 0; i < depth_.size(); ++i) {
      if (std::abs(amplitude_[i].stamp - depth_[i].stamp) > 1e-6) {
        throw InputError(path, amplitude_[i].line,
                         "stamp " + FormatStamp(amplitude_[i].stamp) +
                             " differs from the depth frame's " + FormatStamp(depth_[i].stamp));
      }
    }
  }
  if (fs::exists(root / "rgb.txt")) {
    rgb_ = ReadImageList(dir_, "rgb.txt", options.check_images_exist);
    if (!config_.has_rgb) {
      throw InputError((root / "run.yaml").string(), 0,
                       "rgb.txt exists but run.yaml has no 'rgb' section");
    }
  }
}

void RunReader::ReadOdometryStreams() {
  const fs::path root(dir_);
  if (fs::exists(root / "odometry.txt")) {
    const std::string path = (root / "odometry.txt").string();
    encoders_ = UnwrapTicks(ReadOdometry(path), config_.wheels, &encoder_ticks_);
    if (has_run_yaml_ && !config_.has_wheels && !encoders_.empty()) {
      throw InputError((root / "run.yaml").string(), 0,
                       "odometry.txt exists but run.yaml has no 'wheels' section");
    }
    if (config_.has_wheels && config_.wheels.model == WheelModelType::kAckermann) {
      for (const EncoderSample& s : encoders_) {
        if (!s.has_steering) {
          throw InputError(path, 0,
                           "the ackermann wheel model needs a steering_rad column on every line");
        }
      }
    }
  }
  if (fs::exists(root / "odometry_increments.txt")) {
    odometry_poses_ = ReadOdometryIncrements((root / "odometry_increments.txt").string());
    config_.has_odometry_increments = true;
  }
}

// One event per sample of every stream, in stamp order (ties: encoders, odometry poses, depth,
// colour, so that the odometry up to a frame's stamp is there when the frame is).
void RunReader::MergeEvents() {
  events_.reserve(encoders_.size() + odometry_poses_.size() + depth_.size() + rgb_.size());
  for (size_t i = 0; i < encoders_.size(); ++i)
    events_.push_back({EventType::kEncoder, encoders_[i].stamp, i});
  for (size_t i = 0; i < odometry_poses_.size(); ++i)
    events_.push_back({EventType::kOdometryPose, odometry_poses_[i].stamp, i});
  for (size_t i = 0; i < depth_.size(); ++i)
    events_.push_back({EventType::kDepth, depth_[i].stamp, i});
  for (size_t i = 0; i < rgb_.size(); ++i) events_.push_back({EventType::kColor, rgb_[i].stamp, i});
  std::stable_sort(events_.begin(), events_.end(), [](const RunEvent& a, const RunEvent& b) {
    if (a.stamp != b.stamp) return a.stamp < b.stamp;
    return static_cast<int>(a.type) < static_cast<int>(b.type);
  });
}

double RunReader::StartStamp() const { return events_.empty() ? 0.0 : events_.front().stamp; }
double RunReader::EndStamp() const { return events_.empty() ? 0.0 : events_.back().stamp; }

DepthFrame RunReader::LoadDepthFrame(size_t index) const {
  const ImageEntry& e = depth_.at(index);
  const CameraIntrinsics& k = config_.tof.intrinsics;
  DepthFrame f;
  f.stamp = e.stamp;
  try {
    f.depth = ReadDepthPng(e.path, k.width_px, k.height_px);
  } catch (const InputError& err) {
    RethrowWithList(err, e);
  }
  if (!amplitude_.empty()) {
    const ImageEntry& a = amplitude_.at(index);
    try {
      f.amplitude = ReadGrayImage(a.path, k.width_px, k.height_px);
    } catch (const InputError& err) {
      RethrowWithList(err, a);
    }
  }
  return f;
}

ColorImage RunReader::LoadColor(size_t index) const {
  const ImageEntry& e = rgb_.at(index);
  ColorImage c;
  c.stamp = e.stamp;
  try {
    c.image =
        ReadColorImage(e.path, config_.rgb.intrinsics.width_px, config_.rgb.intrinsics.height_px);
  } catch (const InputError& err) {
    RethrowWithList(err, e);
  }
  return c;
}

std::optional<Eigen::Isometry3d> GroundTruthCameraAt(const RunReader& run, double t) {
  const auto& gt = run.groundtruth();
  if (gt.empty()) return std::nullopt;
  Eigen::Isometry3d T = PoseAtStamp(gt, t);
  if (run.config().groundtruth_frame == GroundTruthFrame::kBase) T = T * run.config().T_base_cam;
  return T;
}

}  // namespace tofslam
