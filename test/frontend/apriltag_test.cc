// AprilTag detection: the upstream reference photos (47 detections, corners within 0.5 px), the
// tag-frame convention and pose accuracy on rendered tags (with distortion), amplitude-image
// detection at 64x48 with upsampling, and bad inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "frontend/apriltag_detector.h"
#include "frontend/keyframe_frontend.h"
#include "frontend/tag_search_region.h"
#include "sensors/geometry.h"
#include "sensors/io/image_io.h"
#include "tag_render.h"

namespace tofslam::frontend {
namespace {

using testing::LookAt;
using testing::RenderScene;
using testing::Scene;

std::vector<std::array<Eigen::Vector2d, 4>> ReadExpected(const std::string& path) {
  std::vector<std::array<Eigen::Vector2d, 4>> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    for (char& c : line) {
      if (c == ',' || c == '(' || c == ')') c = ' ';
    }
    std::istringstream ss(line);
    int id;
    std::array<Eigen::Vector2d, 4> c;
    ss >> id;
    // The references are in libapriltag's convention (pixel centres at +0.5); ours are at 0.
    for (auto& p : c) {
      ss >> p.x() >> p.y();
      p -= Eigen::Vector2d(0.5, 0.5);
    }
    if (ss) out.push_back(c);
  }
  return out;
}

TEST(AprilTagDetector, UpstreamReferencePhotos) {
  const std::string dir = std::string(TOFSLAM_SHARED_DATA) + "/apriltag_test_images";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no " << dir;
  TagDetectorConfig cfg;  // the settings the references were made with
  cfg.decimate = 1.0;
  cfg.refine_edges = false;
  cfg.sigma_px = 0.0;
  cfg.max_hamming = 2;
  const AprilTagDetector detector(cfg);
  size_t total_expected = 0, total_matched = 0;
  double worst = 0.0;
  for (const char* name :
       {"33369213973_9d9bb4cc96_c", "34085369442_304b6bafd9_c", "34139872896_defdb2f8d9_c"}) {
    const auto expected = ReadExpected(dir + "/" + name + ".txt");
    const ImageRgb8 img = ReadColorImage(dir + "/" + name + ".jpg");
    const auto dets = detector.Detect(img);
    EXPECT_EQ(dets.size(), expected.size()) << name;
    total_expected += expected.size();
    std::vector<bool> used(dets.size(), false);
    for (const auto& e : expected) {
      // Match by centre, then compare the four corners in the detector's order.
      const Eigen::Vector2d ce = (e[0] + e[1] + e[2] + e[3]) / 4.0;
      int best = -1;
      double best_d = 1e9;
      for (size_t j = 0; j < dets.size(); ++j) {
        const Eigen::Vector2d cd = (dets[j].corners_px[0] + dets[j].corners_px[1] +
                                    dets[j].corners_px[2] + dets[j].corners_px[3]) /
                                   4.0;
        if (!used[j] && (cd - ce).norm() < best_d) {
          best_d = (cd - ce).norm();
          best = static_cast<int>(j);
        }
      }
      ASSERT_GE(best, 0) << name;
      used[best] = true;
      EXPECT_EQ(dets[best].id, 0);
      double err = 0.0;
      for (int k = 0; k < 4; ++k) err = std::max(err, (dets[best].corners_px[k] - e[k]).norm());
      worst = std::max(worst, err);
      if (err < 0.5) ++total_matched;
      EXPECT_LT(err, 0.5) << name;
    }
  }
  EXPECT_EQ(total_expected, 47u);
  EXPECT_EQ(total_matched, 47u);
  std::printf("reference photos: %zu / %zu matched, worst corner difference %.3f px\n",
              total_matched, total_expected, worst);
}

Scene OneTagScene(double size_m, const Eigen::Isometry3d& T_world_tag,
                  const std::string& family = "tag36h11") {
  Scene s;
  s.wall_normal_world = T_world_tag.linear().col(2);
  s.wall_offset_m = s.wall_normal_world.dot(T_world_tag.translation());
  testing::RenderTag t;
  t.id = 7;
  t.size_m = size_m;
  t.T_world_tag = T_world_tag;
  t.family = family;
  s.tags.push_back(t);
  s.Prepare();
  return s;
}

Eigen::Isometry3d TagPose(double x, double y, double z, double yaw_deg, double tilt_deg) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(tilt_deg * M_PI / 180, Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

TEST(AprilTagDetector, FrameConventionAndPoseAtTwoMetres) {
  std::mt19937 rng(5);
  for (const bool distorted : {false, true}) {
    CameraIntrinsics k = testing::RgbIntrinsics();
    if (distorted) k.distortion = {-0.25, 0.08, 0.001, -0.0005, 0.0};
    const Eigen::Isometry3d T_world_tag = TagPose(0.3, -0.2, 2.0, 25, -15);
    const Scene s = OneTagScene(0.16, T_world_tag);
    std::vector<double> v, d;
    RenderScene(s, k, Eigen::Isometry3d::Identity(), 3, &v, &d);
    const ImageRgb8 img = testing::ToRgb(k, v, &rng);
    const AprilTagDetector detector;
    const auto dets = detector.Detect(img);
    ASSERT_EQ(dets.size(), 1u);
    EXPECT_EQ(dets[0].id, 7);
    // Corner i of the detection is TagCornerInTag(i) seen through the camera.
    for (int i = 0; i < 4; ++i) {
      Eigen::Vector2d px;
      ASSERT_TRUE(ProjectPoint(k, T_world_tag * TagCornerInTag(i, 0.16), &px));
      EXPECT_LT((px - dets[0].corners_px[i]).norm(), 0.5)
          << "corner " << i << " diff " << (dets[0].corners_px[i] - px).transpose();
    }
    const TagPoseEstimate pose = EstimateTagPose(dets[0], k, 0.16);
    ASSERT_TRUE(pose.ok) << pose.reason;
    const double dt = (pose.T_cam_tag.translation() - T_world_tag.translation()).norm();
    const double dr = RotationAngle(pose.T_cam_tag.inverse() * T_world_tag) * 180 / M_PI;
    std::printf(
        "colour 640x480 f=525 at 2.0 m, 25/-15 deg view (distortion %d): %.2f mm, %.3f deg\n",
        distorted, dt * 1e3, dr);
    EXPECT_LT(dt, 0.01);
    EXPECT_LT(dr, 1.0);
  }
}

// The pipeline's detector skips tiles of under 15 grey levels of contrast in a well-exposed image
// (black and white bands at its sides): a dim tag, 20 levels from black to white with a little
// sensor noise, is still found at its pose, and a floor above its contrast loses it (the field
// reaches the library). In an underexposed image (the whole image within 20 levels) the floor drops
// to the library's 5 and the tag is found again.
TEST(AprilTagDetector, ContrastFloorKeepsDimTags) {
  const CameraIntrinsics k = testing::RgbIntrinsics();
  const Eigen::Isometry3d T_world_tag = TagPose(-0.2, 0.1, 1.8, -20, 10);
  std::vector<double> v, d;
  RenderScene(OneTagScene(0.16, T_world_tag), k, Eigen::Isometry3d::Identity(), 3, &v, &d);
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  const double black = *lo, white = *hi;
  ASSERT_GT(white - black, 100.0);
  auto dimmed = [&](double base, bool bands) {
    std::vector<double> out(v.size());
    for (size_t i = 0; i < v.size(); ++i) {
      const int u = static_cast<int>(i % k.width_px);
      out[i] = base + 20.0 * (v[i] - black) / (white - black);
      if (bands && u < 40) out[i] = 0.0;
      if (bands && u >= k.width_px - 40) out[i] = 255.0;
    }
    std::mt19937 rng(3);
    return testing::ToRgb(k, out, &rng, 0.5);
  };
  auto expect_tag_at_pose = [&](const std::vector<TagDetection>& dets) {
    ASSERT_EQ(dets.size(), 1u);
    EXPECT_EQ(dets[0].id, 7);
    for (int i = 0; i < 4; ++i) {
      Eigen::Vector2d px;
      ASSERT_TRUE(ProjectPoint(k, T_world_tag * TagCornerInTag(i, 0.16), &px));
      EXPECT_LT((px - dets[0].corners_px[i]).norm(), 0.7) << "corner " << i;
    }
  };
  ASSERT_EQ(DefaultTagConfig().min_white_black_diff, 15);
  const ImageRgb8 exposed = dimmed(100.0, true);
  expect_tag_at_pose(AprilTagDetector(DefaultTagConfig()).Detect(exposed));
  TagDetectorConfig strict = DefaultTagConfig();
  strict.min_white_black_diff = 60;  // an eighth of the bright end 255: 31, over the tag's 20
  EXPECT_TRUE(AprilTagDetector(strict).Detect(exposed).empty());
  expect_tag_at_pose(AprilTagDetector(strict).Detect(dimmed(5.0, false)));
  strict.min_white_black_diff = 256;
  EXPECT_NE(strict.Validate().find("min_white_black_diff"), std::string::npos);
}

TEST(AprilTagDetector, AmplitudeImageNeedsUpsampling) {
  // 64x48 ToF amplitude (f = 88 px), tag of 0.20 m from 1.0 m (18 px) to 2.4 m (7 px): count
  // detections over a few poses for each upsampling factor.
  const TofParameters tof = testing::TofParams();
  std::mt19937 rng(9);
  int found[4] = {0, 0, 0, 0};
  const int factors[4] = {1, 2, 4, 6};
  const int n_poses = 8;
  for (int p = 0; p < n_poses; ++p) {
    const double dist = 1.0 + 0.2 * p;
    const Eigen::Isometry3d T_world_tag =
        TagPose(0.05 * (p % 3) - 0.05, 0.03 * (p % 2), dist, 12.0 * (p % 4) - 18, 8);
    const Scene s = OneTagScene(0.20, T_world_tag);
    std::vector<double> v, d;
    RenderScene(s, tof.intrinsics, Eigen::Isometry3d::Identity(), 8, &v, &d);
    ImageU16 amp, depth;
    testing::ToTof(tof, v, d, &rng, 0.01, &amp, &depth);
    for (int f = 0; f < 4; ++f) {
      TagDetectorConfig cfg;
      cfg.amplitude_upsample = factors[f];
      const AprilTagDetector detector(cfg);
      const auto dets = detector.Detect(amp);
      if (dets.size() == 1 && dets[0].id == 7) {
        ++found[f];
        if (factors[f] == 4 && dist <= 1.6) {
          for (int i = 0; i < 4; ++i) {
            Eigen::Vector2d px;
            ASSERT_TRUE(ProjectPoint(tof.intrinsics, T_world_tag * TagCornerInTag(i, 0.20), &px));
            EXPECT_LT((px - dets[0].corners_px[i]).norm(), 0.5) << "corner " << i;
          }
        }
      }
    }
  }
  std::printf(
      "amplitude 64x48, 0.20 m tag at 1.0..2.4 m: detected %d/%d %d/%d %d/%d %d/%d for upsample 1 "
      "2 4 6\n",
      found[0], n_poses, found[1], n_poses, found[2], n_poses, found[3], n_poses);
  EXPECT_GE(found[2], 4);  // at least up to ~1.6 m (11 px)
  EXPECT_GE(found[2], found[0]);
}

TEST(AprilTagDetector, BadInputsNeverCrash) {
  TagDetectorConfig bad;
  bad.family = "tag99h99";
  EXPECT_THROW(AprilTagDetector{bad}, std::invalid_argument);
  EXPECT_FALSE(IsSupportedTagFamily("tag99h99"));
  const AprilTagDetector detector;
  EXPECT_TRUE(detector.Detect(ImageRgb8()).empty());
  EXPECT_TRUE(detector.Detect(ImageU16()).empty());
  ImageRgb8 wrong_size(10, 10);
  wrong_size.data.resize(7);
  EXPECT_TRUE(detector.Detect(wrong_size).empty());
  // A tag of another family is not detected by a tag36h11 detector.
  std::mt19937 rng(1);
  const CameraIntrinsics k = testing::RgbIntrinsics();
  const Scene s = OneTagScene(0.16, TagPose(0, 0, 1.0, 0, 0), "tag16h5");
  std::vector<double> v, d;
  RenderScene(s, k, Eigen::Isometry3d::Identity(), 1, &v, &d);
  const ImageRgb8 img = testing::ToRgb(k, v, &rng);
  EXPECT_TRUE(detector.Detect(img).empty());
  TagDetectorConfig c16;
  c16.family = "tag16h5";
  c16.max_hamming = 0;  // tag16h5 has so few codes that error correction finds false positives
  const auto d16 = AprilTagDetector(c16).Detect(img);
  EXPECT_TRUE(std::any_of(d16.begin(), d16.end(), [](const TagDetection& d) { return d.id == 7; }));
  // Pose estimation with bad arguments returns a reason.
  TagDetection bogus;
  EXPECT_FALSE(EstimateTagPose(bogus, k, 0.0).ok);
}

}  // namespace
}  // namespace tofslam::frontend

namespace tofslam::frontend {
namespace {

LandmarkMap OneTagMap(const Eigen::Isometry3d& T_world_tag, double size_m) {
  LandmarkMap map;
  Landmark lm;
  lm.id = 7;
  lm.size_m = size_m;
  lm.T_world_tag = T_world_tag;
  map.tags[7] = lm;
  return map;
}

TEST(TagSearchRegion, PredictedRegionFindsTheTagAsTheWholeImageDoes) {
  std::mt19937 rng(9);
  const CameraIntrinsics k = testing::RgbIntrinsics();
  const Eigen::Isometry3d T_world_tag = TagPose(0.3, -0.2, 2.0, 25, -15);
  const Scene s = OneTagScene(0.16, T_world_tag);
  std::vector<double> v, d;
  RenderScene(s, k, Eigen::Isometry3d::Identity(), 3, &v, &d);
  const ImageRgb8 img = testing::ToRgb(k, v, &rng);
  cv::Mat gray;
  cv::cvtColor(cv::Mat(img.height, img.width, CV_8UC3, const_cast<uint8_t*>(img.data.data())), gray,
               cv::COLOR_RGB2GRAY);
  const AprilTagDetector detector(DefaultTagConfig());
  const auto whole = detector.DetectGray(gray.cols, gray.rows, gray.ptr<uint8_t>());
  ASSERT_EQ(whole.size(), 1u);
  // The camera is the world frame; the tracker 2 cm / 0.5 deg uncertain.
  const PixelRegion r = TagSearchRegion(k, Eigen::Isometry3d::Identity(),
                                        OneTagMap(T_world_tag, 0.16), 6.0, 0.02, 0.009, {});
  ASSERT_FALSE(r.empty());
  EXPECT_LT(r.width() * r.height(), 0.5 * k.width_px * k.height_px);
  for (const auto& c : whole[0].corners_px) {
    EXPECT_GT(c.x(), r.x0);
    EXPECT_LT(c.x(), r.x1);
    EXPECT_GT(c.y(), r.y0);
    EXPECT_LT(c.y(), r.y1);
  }
  const auto found = detector.DetectGrayRegion(gray.cols, gray.rows, gray.ptr<uint8_t>(), r.x0,
                                               r.y0, r.width(), r.height());
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].id, 7);
  for (int i = 0; i < 4; ++i) {  // whole-image coordinates, the same corners
    EXPECT_LT((found[0].corners_px[i] - whole[0].corners_px[i]).norm(), 0.05) << i;
  }
  EXPECT_LT((found[0].center_px - whole[0].center_px).norm(), 0.05);
  const Eigen::Vector3d centre_h = found[0].H * Eigen::Vector3d(0, 0, 1);
  EXPECT_LT((centre_h.hnormalized() - found[0].center_px).norm(), 0.05);
  // A region beside the tag finds nothing; one reaching past the image is clamped.
  EXPECT_TRUE(
      detector.DetectGrayRegion(gray.cols, gray.rows, gray.ptr<uint8_t>(), 0, 0, 80, 80).empty());
  EXPECT_EQ(
      detector.DetectGrayRegion(gray.cols, gray.rows, gray.ptr<uint8_t>(), -100, -100, 10000, 10000)
          .size(),
      1u);
}

TEST(TagSearchRegion, WholeImageOrNothingWhereThePredictionCannotHelp) {
  const CameraIntrinsics k = testing::RgbIntrinsics();
  const PixelRegion whole{0, 0, k.width_px, k.height_px};
  auto same = [](const PixelRegion& a, const PixelRegion& b) {
    return a.x0 == b.x0 && a.y0 == b.y0 && a.x1 == b.x1 && a.y1 == b.y1;
  };
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  // Behind the camera, beyond the range, outside the view: no tag predicted.
  EXPECT_TRUE(
      TagSearchRegion(k, I, OneTagMap(TagPose(0, 0, -2, 0, 0), 0.16), 6, 0.02, 0.01, {}).empty());
  EXPECT_TRUE(
      TagSearchRegion(k, I, OneTagMap(TagPose(0, 0, 9, 0, 0), 0.16), 6, 0.02, 0.01, {}).empty());
  EXPECT_TRUE(
      TagSearchRegion(k, I, OneTagMap(TagPose(8, 0, 2, 0, 0), 0.16), 6, 0.02, 0.01, {}).empty());
  // Straddling the image plane, very uncertain, or switched off: the whole image.
  EXPECT_TRUE(same(
      TagSearchRegion(k, I, OneTagMap(TagPose(0, 0, 0.0, 90, 0), 0.5), 6, 0.02, 0.01, {}), whole));
  EXPECT_TRUE(
      same(TagSearchRegion(k, I, OneTagMap(TagPose(0, 0, 2, 0, 0), 0.16), 6, 0.5, 0.2, {}), whole));
  TagSearchRegionConfig off;
  off.enabled = false;
  EXPECT_TRUE(same(
      TagSearchRegion(k, I, OneTagMap(TagPose(0, 0, 2, 0, 0), 0.16), 6, 0.02, 0.01, off), whole));
  TagSearchRegionConfig bad;
  bad.max_area_fraction = 0;
  EXPECT_FALSE(bad.Validate().empty());
}

}  // namespace
}  // namespace tofslam::frontend
