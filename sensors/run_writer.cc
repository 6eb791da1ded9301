#include "sensors/run_writer.h"

#include <algorithm>
#include <filesystem>

#include "sensors/atomic_file.h"
#include "sensors/image_io.h"
#include "sensors/run_config_io.h"
#include "sensors/text_table.h"

namespace tofslam {

namespace fs = std::filesystem;

RunWriter::RunWriter(const std::string& dir, const RunConfig& config)
    : dir_(dir), config_(config) {
  EnsureDirectory(dir_);
  EnsureDirectory((fs::path(dir_) / "depth").string());
}

void RunWriter::AddEncoder(const EncoderSample& s) {
  odometry_ += FormatStamp(s.stamp) + " " + std::to_string(s.left_ticks) + " " +
               std::to_string(s.right_ticks);
  if (s.has_steering) odometry_ += " " + FormatDouble(s.steering_rad);
  odometry_ += "\n";
}

void RunWriter::AddDepth(const DepthFrame& frame) {
  const std::string stamp = FormatStamp(frame.stamp);
  const std::string rel = "depth/" + stamp + ".png";
  WritePng16((fs::path(dir_) / rel).string(), frame.depth);
  depth_ += stamp + " " + rel + "\n";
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
    amplitude_ += stamp + " " + arel + "\n";
  }
}

void RunWriter::AddColor(const ColorImage& image, bool jpeg) {
  if (rgb_.empty()) EnsureDirectory((fs::path(dir_) / "rgb").string());
  const std::string stamp = FormatStamp(image.stamp);
  const std::string rel = "rgb/" + stamp + (jpeg ? ".jpg" : ".png");
  WriteColorImage((fs::path(dir_) / rel).string(), image.image);
  rgb_ += stamp + " " + rel + "\n";
}

void RunWriter::AddColorFile(double stamp, const std::string& src_path) {
  if (rgb_.empty()) EnsureDirectory((fs::path(dir_) / "rgb").string());
  const std::string s = FormatStamp(stamp);
  const std::string rel = "rgb/" + s + fs::path(src_path).extension().string();
  const std::string dst = (fs::path(dir_) / rel).string();
  WriteAtomicWith(dst, [&](const std::string& tmp) {
    std::error_code ec;
    fs::copy_file(src_path, tmp, fs::copy_options::overwrite_existing, ec);
    return !ec;
  });
  rgb_ += s + " " + rel + "\n";
}

void RunWriter::AddGroundTruth(double stamp, const Eigen::Isometry3d& T) {
  groundtruth_.push_back({stamp, T});
}

void RunWriter::Close() {
  const fs::path root(dir_);
  SaveRunConfig((root / "run.yaml").string(), config_);
  if (landmarks_) SaveLandmarkMap((root / "landmarks.yaml").string(), *landmarks_);
  if (!depth_.empty()) WriteFileAtomic((root / "depth.txt").string(), "# stamp path\n" + depth_);
  if (!amplitude_.empty()) {
    WriteFileAtomic((root / "amplitude.txt").string(), "# stamp path\n" + amplitude_);
  }
  if (!rgb_.empty()) WriteFileAtomic((root / "rgb.txt").string(), "# stamp path\n" + rgb_);
  if (!odometry_.empty()) {
    WriteFileAtomic((root / "odometry.txt").string(),
                    "# stamp left_ticks right_ticks [steering_rad]\n" + odometry_);
  }
  if (!groundtruth_.empty()) {
    WriteTumFile((root / "groundtruth.txt").string(), groundtruth_,
                 config_.groundtruth_frame == GroundTruthFrame::kBase ? "ground truth T_world_base"
                                                                      : "ground truth T_world_cam");
  }
}

}  // namespace tofslam
