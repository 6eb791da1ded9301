#include "sensors/io/run_writer.h"

#include <algorithm>
#include <filesystem>

#include "sensors/atomic_file.h"
#include "sensors/io/image_io.h"
#include "sensors/io/odometry_increments.h"
#include "sensors/io/run_config_io.h"
#include "sensors/text_table.h"

namespace tofslam {

namespace fs = std::filesystem;

RunWriter::RunWriter(const std::string& dir, const RunConfig& config, bool streaming)
    : dir_(dir), config_(config), streaming_(streaming) {
  EnsureDirectory(dir_);
  EnsureDirectory((fs::path(dir_) / "depth").string());
  if (streaming_) SaveRunConfig((fs::path(dir_) / "run.yaml").string(), config_);
}

void RunWriter::SetLandmarks(const LandmarkMap& map) {
  landmarks_ = map;
  if (streaming_) SaveLandmarkMap((fs::path(dir_) / "landmarks.yaml").string(), map);
}

RunWriter::~RunWriter() {
  for (Index* i : {&odometry_, &odometry_increments_, &depth_, &amplitude_, &rgb_}) {
    if (i->file) std::fclose(i->file);
  }
}

void RunWriter::Append(Index* index, const std::string& line) {
  if (!streaming_) {
    index->text += line;
    return;
  }
  if (!index->file) {
    const std::string path = (fs::path(dir_) / index->name).string();
    index->file = std::fopen(path.c_str(), "w");
    if (!index->file) throw std::runtime_error(path + ": cannot create the index file");
    std::fputs(index->header.c_str(), index->file);
  }
  // One write per complete line, flushed: a kill leaves whole lines only (or none of this one).
  if (std::fwrite(line.data(), 1, line.size(), index->file) != line.size() ||
      std::fflush(index->file) != 0) {
    throw std::runtime_error((fs::path(dir_) / index->name).string() +
                             ": cannot append to the index file");
  }
}

void RunWriter::WriteIndex(const Index& index) const {
  if (streaming_ || index.text.empty()) return;  // streamed files are complete already
  WriteFileAtomic((fs::path(dir_) / index.name).string(), index.header + index.text);
}

void RunWriter::AddEncoder(const EncoderSample& s) {
  std::string line = FormatStamp(s.stamp) + " " + std::to_string(s.left_ticks) + " " +
                     std::to_string(s.right_ticks);
  if (s.has_steering) line += " " + FormatDouble(s.steering_rad);
  Append(&odometry_, line + "\n");
}

void RunWriter::AddOdometryPose(const OdometryPoseSample& s) {
  const Eigen::Isometry3d T_prev_curr =
      last_T_odom_base_ ? last_T_odom_base_->inverse() * s.T_odom_base : s.T_odom_base;
  last_T_odom_base_ = s.T_odom_base;
  Append(&odometry_increments_,
         FormatOdometryIncrementLine(s.stamp, T_prev_curr, s.increment_covariance) + "\n");
}

void RunWriter::AddDepth(const DepthFrame& frame) {
  const std::string stamp = FormatStamp(frame.stamp);
  const std::string rel = "depth/" + stamp + ".png";
  WritePng16((fs::path(dir_) / rel).string(), frame.depth);
  std::string amplitude_line;
  if (!frame.amplitude.empty()) {
    if (!any_amplitude_) EnsureDirectory((fs::path(dir_) / "amplitude").string());
    any_amplitude_ = true;
    const std::string arel = "amplitude/" + stamp + ".png";
    const bool fits8 = std::all_of(frame.amplitude.data.begin(), frame.amplitude.data.end(),
                                   [](uint16_t v) { return v <= 255; });
    if (fits8) {
      WriteGray8Png((fs::path(dir_) / arel).string(), frame.amplitude);
    } else {
      WritePng16((fs::path(dir_) / arel).string(), frame.amplitude);
    }
    amplitude_line = stamp + " " + arel + "\n";
  }
  // The amplitude line first: a reader requires an amplitude for every listed depth frame.
  if (!amplitude_line.empty()) Append(&amplitude_, amplitude_line);
  Append(&depth_, stamp + " " + rel + "\n");
}

void RunWriter::AddColor(const ColorImage& image, bool jpeg) {
  if (rgb_.text.empty() && !rgb_.file) EnsureDirectory((fs::path(dir_) / "rgb").string());
  const std::string stamp = FormatStamp(image.stamp);
  const std::string rel = "rgb/" + stamp + (jpeg ? ".jpg" : ".png");
  WriteColorImage((fs::path(dir_) / rel).string(), image.image);
  Append(&rgb_, stamp + " " + rel + "\n");
}

void RunWriter::AddColorFile(double stamp, const std::string& src_path) {
  if (rgb_.text.empty() && !rgb_.file) EnsureDirectory((fs::path(dir_) / "rgb").string());
  const std::string s = FormatStamp(stamp);
  const std::string rel = "rgb/" + s + fs::path(src_path).extension().string();
  const std::string dst = (fs::path(dir_) / rel).string();
  WriteAtomicWith(dst, [&](const std::string& tmp) {
    std::error_code ec;
    fs::copy_file(src_path, tmp, fs::copy_options::overwrite_existing, ec);
    return !ec;
  });
  Append(&rgb_, s + " " + rel + "\n");
}

void RunWriter::AddGroundTruth(double stamp, const Eigen::Isometry3d& T) {
  groundtruth_.push_back({stamp, T});
}

void RunWriter::Close() {
  const fs::path root(dir_);
  SaveRunConfig((root / "run.yaml").string(), config_);
  if (landmarks_) SaveLandmarkMap((root / "landmarks.yaml").string(), *landmarks_);
  WriteIndex(depth_);
  WriteIndex(amplitude_);
  WriteIndex(rgb_);
  WriteIndex(odometry_);
  WriteIndex(odometry_increments_);
  if (!groundtruth_.empty()) {
    WriteTumFile((root / "groundtruth.txt").string(), groundtruth_,
                 config_.groundtruth_frame == GroundTruthFrame::kBase ? "ground truth T_world_base"
                                                                      : "ground truth T_world_cam");
  }
}

}  // namespace tofslam
