// Colouring: points on a textured wall take the texture's colour (with motion compensation and
// distortion), points hidden from the colour camera by a nearer plate are rejected by the depth
// test.
#include "frontend/cloud_colorizer.h"

#include <gtest/gtest.h>

#include <optional>

#include "frontend/camera_projection.h"
#include "tag_render.h"

namespace tofslam::frontend {
namespace {

// World: wall z = 2 with a 0.25 m red/blue checker; optional green plate z = 1, |x - px| < 0.1,
// |y| < 0.1.
struct World {
  bool plate = false;
  double plate_x = 0.0;
  std::optional<std::pair<Eigen::Vector3d, std::array<uint8_t, 3>>> Hit(
      const Eigen::Vector3d& o, const Eigen::Vector3d& r) const {
    if (plate && r.z() > 0) {
      const double l = (1.0 - o.z()) / r.z();
      const Eigen::Vector3d p = o + l * r;
      if (l > 0 && std::abs(p.x() - plate_x) < 0.1 && std::abs(p.y()) < 0.1) {
        return std::make_pair(p, std::array<uint8_t, 3>{0, 255, 0});
      }
    }
    if (!(r.z() > 0)) return std::nullopt;
    const double l = (2.0 - o.z()) / r.z();
    const Eigen::Vector3d p = o + l * r;
    return std::make_pair(p, Texture(p));
  }
  static std::array<uint8_t, 3> Texture(const Eigen::Vector3d& p) {
    const int cx = static_cast<int>(std::floor(p.x() / 0.25)),
              cy = static_cast<int>(std::floor(p.y() / 0.25));
    return ((cx + cy) % 2 == 0) ? std::array<uint8_t, 3>{220, 30, 30}
                                : std::array<uint8_t, 3>{30, 30, 220};
  }
  static double DistToEdge(const Eigen::Vector3d& p) {
    const double fx = p.x() / 0.25 - std::floor(p.x() / 0.25),
                 fy = p.y() / 0.25 - std::floor(p.y() / 0.25);
    return 0.25 * std::min({fx, 1 - fx, fy, 1 - fy});
  }
};

ImageRgb8 RenderRgb(const World& w, const CameraIntrinsics& k,
                    const Eigen::Isometry3d& T_world_rgb) {
  ImageRgb8 im(k.width_px, k.height_px);
  for (int y = 0; y < k.height_px; ++y) {
    for (int x = 0; x < k.width_px; ++x) {
      const Eigen::Vector2d xy = UndistortPixel(k, Eigen::Vector2d(x, y));
      const auto h = w.Hit(T_world_rgb.translation(),
                           T_world_rgb.linear() * Eigen::Vector3d(xy.x(), xy.y(), 1));
      if (h) {
        for (int c = 0; c < 3; ++c) im.px(x, y)[c] = h->second[c];
      }
    }
  }
  return im;
}

// Organized ToF cloud (camera at the world origin) of what the ToF sees.
PointCloud TofCloud(const World& w, const CameraIntrinsics& k, std::vector<bool>* on_plate) {
  PointCloud c;
  c.width = k.width_px;
  c.height = k.height_px;
  for (int y = 0; y < k.height_px; ++y) {
    for (int x = 0; x < k.width_px; ++x) {
      const Eigen::Vector2d xy = UndistortPixel(k, Eigen::Vector2d(x, y));
      const auto h = w.Hit(Eigen::Vector3d::Zero(), Eigen::Vector3d(xy.x(), xy.y(), 1));
      if (!h) continue;
      c.points.push_back(h->first.cast<float>());
      c.pixel_index.push_back(y * k.width_px + x);
      on_plate->push_back(h->second[1] == 255);
    }
  }
  return c;
}

TEST(CloudColorizer, TextureColoursWithMotionCompensationAndDistortion) {
  CameraIntrinsics k = testing::RgbIntrinsics();
  k.distortion = {-0.2, 0.05, 0.0, 0.0, 0.0};
  const CameraIntrinsics tof = testing::TofParams().intrinsics;
  const World w;
  std::vector<bool> on_plate;
  PointCloud cloud = TofCloud(w, tof, &on_plate);
  Eigen::Isometry3d T_cam_rgb = Eigen::Isometry3d::Identity();
  T_cam_rgb.translation() = Eigen::Vector3d(0.05, 0.02, 0.0);
  // The colour image was taken after the robot moved 12 cm sideways and turned 2 degrees.
  Eigen::Isometry3d T_camdepth_camrgbstamp = Eigen::Isometry3d::Identity();
  T_camdepth_camrgbstamp.translation() = Eigen::Vector3d(0.12, 0.0, 0.03);
  T_camdepth_camrgbstamp.linear() =
      Eigen::AngleAxisd(0.035, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const ImageRgb8 rgb = RenderRgb(w, k, T_camdepth_camrgbstamp * T_cam_rgb);

  auto score = [&](const PointCloud& c) {
    int good = 0, checked = 0;
    for (size_t i = 0; i < c.size(); ++i) {
      const Eigen::Vector3d p = c.points[i].cast<double>();
      if (World::DistToEdge(p) < 0.03) continue;
      ++checked;
      const auto want = World::Texture(p);
      int err = 0;
      for (int ch = 0; ch < 3; ++ch) err = std::max(err, std::abs(c.colors[i][ch] - want[ch]));
      good += err <= 10;
    }
    return std::make_pair(good, checked);
  };
  PointCloud compensated = cloud;
  const ColorizeStats st = ColorizeCloud(rgb, k, T_cam_rgb, T_camdepth_camrgbstamp, &compensated);
  ASSERT_TRUE(compensated.has_colors());
  EXPECT_EQ(st.occluded, 0u);
  EXPECT_EQ(st.colored + st.outside, cloud.size());
  EXPECT_GT(st.colored, cloud.size() * 8 / 10);
  const auto [good, checked] = score(compensated);
  // Points outside the colour image keep the neutral colour and count as wrong here.
  EXPECT_GE(good, static_cast<int>(st.colored) - static_cast<int>(cloud.size() - checked) - 5);
  PointCloud uncompensated = cloud;
  ColorizeCloud(rgb, k, T_cam_rgb, Eigen::Isometry3d::Identity(), &uncompensated);
  const auto [bad_good, bad_checked] = score(uncompensated);
  std::printf("texture colour correct: %d / %d with motion compensation, %d / %d without\n", good,
              checked, bad_good, bad_checked);
  EXPECT_LT(bad_good, good - checked / 10);
}

TEST(CloudColorizer, OccludedPointsRejectedByDepthTest) {
  const CameraIntrinsics k = testing::RgbIntrinsics();
  const CameraIntrinsics tof = testing::TofParams().intrinsics;
  World w;
  w.plate = true;
  w.plate_x = 0.15;
  std::vector<bool> on_plate;
  PointCloud cloud = TofCloud(w, tof, &on_plate);
  // Colour camera 0.3 m to the right: the plate hides a part of the wall the ToF sees.
  Eigen::Isometry3d T_cam_rgb = Eigen::Isometry3d::Identity();
  T_cam_rgb.translation() = Eigen::Vector3d(0.3, 0.0, 0.0);
  const ImageRgb8 rgb = RenderRgb(w, k, T_cam_rgb);
  const ColorizeStats st = ColorizeCloud(rgb, k, T_cam_rgb, Eigen::Isometry3d::Identity(), &cloud);
  int hidden = 0, hidden_rejected = 0, plate_green = 0, plate_n = 0, wrong_green_on_wall = 0;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.points[i].cast<double>();
    if (on_plate[i]) {
      ++plate_n;
      plate_green += cloud.colors[i][1] > 200 && cloud.colors[i][0] < 60;
      continue;
    }
    // Is this wall point hidden from the colour camera by the plate?
    const Eigen::Vector3d o = T_cam_rgb.translation();
    const Eigen::Vector3d r = p - o;
    const double l = (1.0 - o.z()) / r.z();
    const Eigen::Vector3d q = o + l * r;
    const bool is_hidden = std::abs(q.x() - w.plate_x) < 0.1 && std::abs(q.y()) < 0.1;
    if (is_hidden) {
      ++hidden;
      hidden_rejected += cloud.colors[i] == ColorizeConfig{}.uncolored;
    } else if (cloud.colors[i][1] > 200 && cloud.colors[i][0] < 60) {
      ++wrong_green_on_wall;
    }
  }
  std::printf(
      "occlusion: %d wall points hidden from the colour camera, %d rejected; %zu occluded in all; "
      "plate %d/%d green; %d wall points wrongly green\n",
      hidden, hidden_rejected, st.occluded, plate_green, plate_n, wrong_green_on_wall);
  ASSERT_GT(hidden, 20);
  EXPECT_GE(hidden_rejected, hidden * 9 / 10);
  EXPECT_GE(plate_green, plate_n * 9 / 10);
  EXPECT_LE(wrong_green_on_wall, hidden / 5);
}

TEST(CloudColorizer, BadInputsNeverCrash) {
  const CameraIntrinsics k = testing::RgbIntrinsics();
  PointCloud c;
  c.points = {Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(0, 0, -1),
              Eigen::Vector3f(std::nanf(""), 0, 1)};
  const ColorizeStats empty = ColorizeCloud(ImageRgb8(), k, Eigen::Isometry3d::Identity(),
                                            Eigen::Isometry3d::Identity(), &c);
  EXPECT_EQ(empty.outside, 3u);
  EXPECT_EQ(c.colors.size(), 3u);
  ImageRgb8 im(640, 480);
  const ColorizeStats s =
      ColorizeCloud(im, k, Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity(), &c);
  EXPECT_EQ(s.colored, 1u);
  EXPECT_EQ(s.outside, 2u);
  ColorizeCloud(im, k, Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity(), nullptr);
}

}  // namespace
}  // namespace tofslam::frontend
