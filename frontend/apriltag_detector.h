// AprilTag detection (libapriltag 3.3) in colour images and in the 64x48 ToF amplitude image, and
// the tag pose from the library's estimate_tag_pose (homography + orthogonal iteration).
//
// Tag frame: exactly the frame estimate_tag_pose returns -- origin at the tag centre, x to the
// right and y down as the tag image is seen (rows of the tag bitmap run along +y), z into the tag
// (away from a camera that sees it). The tag size is AprilTag's tagsize: the edge of the black
// border square. Corners are in the library's order, i.e. the ideal-tag points
// (-1,+1), (+1,+1), (+1,-1), (-1,-1) in tag units of size/2, so corner i is at
// T_cam_tag * (s/2 * (cx_i, cy_i, 0)).
//
// Amplitude images: the 16-bit amplitude is stretched to 8 bits between robust percentiles, then
// upsampled by `amplitude_upsample` (bicubic) before detection; corners are mapped back to
// original pixel coordinates (pixel centres at integers).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "sensors/calibration.h"
#include "sensors/image.h"

namespace tofslam::frontend {

struct TagDetectorConfig {
  std::string family = "tag36h11";
  double decimate = 1.0;  // quad_decimate (1: full resolution)
  double sigma_px = 0.0;  // quad_sigma, Gaussian blur before quad detection
  bool refine_edges = true;
  double decode_sharpening = 0.25;
  // quad_thresh's min_white_black_diff, grey levels: image tiles (with their neighbours) of less
  // contrast hold no tag edge and are not segmented. The library's default 5 lets sensor noise on
  // plain walls through, whose many small segments cost most of the search. In a dim image the
  // floor drops to an eighth of its 99th-percentile grey level, never below the library's 5.
  int min_white_black_diff = 5;
  int threads = 1;
  int max_hamming = 1;                    // bits the library may correct (0..2)
  double min_decision_margin = 20;        // applied by LandmarkObserver ("low_margin")
  int amplitude_upsample = 4;             // 1 = detect on the raw 64x48 image
  double amplitude_low_percentile = 1.0;  // stretch range of the 16-bit amplitude
  double amplitude_high_percentile = 99.0;
  std::string Validate() const;
};

// One detection, in the pixel coordinates of the image given to Detect, with pixel centres at
// integer coordinates (OpenCV's convention; libapriltag's own output is shifted by -0.5 px).
struct TagDetection {
  int id = -1;
  std::array<Eigen::Vector2d, 4> corners_px;
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();
  double decision_margin = 0.0;
  int hamming = 0;
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();  // ideal tag (+-1) -> pixels
  // Shortest edge of the quad, pixels (at the original resolution).
  double MinSidePx() const;
};

// True when `name` is a family this libapriltag build provides.
bool IsSupportedTagFamily(const std::string& name);

class AprilTagDetector {
 public:
  // Throws std::invalid_argument when the config is invalid (an unknown family included):
  // configuration errors are caught at start-up, never per frame.
  explicit AprilTagDetector(const TagDetectorConfig& config = {});
  ~AprilTagDetector();
  AprilTagDetector(const AprilTagDetector&) = delete;
  AprilTagDetector& operator=(const AprilTagDetector&) = delete;

  std::vector<TagDetection> Detect(const ImageRgb8& rgb) const;
  std::vector<TagDetection> Detect(const ImageU16& amplitude) const;
  // 8-bit grey, row-major, stride = width.
  std::vector<TagDetection> DetectGray(int width, int height, const uint8_t* data) const;
  // Only in the region [x0, x0 + region_width) x [y0, y0 + region_height) of that image (clamped
  // to it); the detections in the whole image's pixel coordinates.
  std::vector<TagDetection> DetectGrayRegion(int width, int height, const uint8_t* data, int x0,
                                             int y0, int region_width, int region_height) const;

  const TagDetectorConfig& config() const { return config_; }

 private:
  struct Impl;
  TagDetectorConfig config_;
  std::unique_ptr<Impl> impl_;
};

// The amplitude image as 8-bit grey (percentile stretch), the same image Detect(ImageU16) uses
// before upsampling. Returns width*height bytes.
std::vector<uint8_t> AmplitudeToGray8(const ImageU16& amplitude, double low_percentile,
                                      double high_percentile);

struct TagPoseEstimate {
  bool ok = false;
  std::string reason;
  Eigen::Isometry3d T_cam_tag = Eigen::Isometry3d::Identity();
  double object_space_error = 0.0;  // estimate_tag_pose's error (m^2)
};

// estimate_tag_pose on a detection. Distortion is removed first (corners undistorted, the
// homography rebuilt from them), since the library assumes a pinhole camera.
TagPoseEstimate EstimateTagPose(const TagDetection& detection, const CameraIntrinsics& intrinsics,
                                double tag_size_m);

// Corner i of a tag of edge `tag_size_m` in the tag frame (see the header comment).
Eigen::Vector3d TagCornerInTag(int i, double tag_size_m);

}  // namespace tofslam::frontend
