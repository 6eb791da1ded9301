// Rendered tags are real tags: libapriltag detects them in simulated colour images at the pixel
// positions where the true tag corners project, and estimate_tag_pose returns the true T_cam_tag
// (which pins down the tag frame convention of sensors/sim/scene.h: x right, y down, z into the
// tag, size_m = black square edge).
#include <apriltag/apriltag.h>
#include <apriltag/apriltag_pose.h>
#include <apriltag/tag36h11.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "sensors/geometry.h"
#include "sensors/sim/color_renderer.h"
#include "sensors/sim/scenario.h"
#include "sensors/sim/scene_builder.h"

namespace tofslam::sim {
namespace {

struct Detection {
  int id;
  double corners[4][2];
  Eigen::Isometry3d T_cam_tag;
};

std::vector<Detection> Detect(const ImageRgb8& img, const CameraIntrinsics& k, double size_m) {
  apriltag_family_t* tf = tag36h11_create();
  apriltag_detector_t* td = apriltag_detector_create();
  apriltag_detector_add_family(td, tf);
  td->quad_decimate = 1.0;
  td->nthreads = 1;
  std::vector<uint8_t> grey(static_cast<size_t>(img.width) * img.height);
  for (size_t i = 0; i < grey.size(); ++i) {
    const uint8_t* p = &img.data[i * 3];
    grey[i] = static_cast<uint8_t>((299 * p[0] + 587 * p[1] + 114 * p[2]) / 1000);
  }
  image_u8_t im{img.width, img.height, img.width, grey.data()};
  zarray_t* dets = apriltag_detector_detect(td, &im);
  std::vector<Detection> out;
  for (int i = 0; i < zarray_size(dets); ++i) {
    apriltag_detection_t* det;
    zarray_get(dets, i, &det);
    Detection d;
    d.id = det->id;
    for (int c = 0; c < 4; ++c) {
      d.corners[c][0] = det->p[c][0];
      d.corners[c][1] = det->p[c][1];
    }
    apriltag_detection_info_t info{det, size_m, k.fx_px, k.fy_px, k.cx_px, k.cy_px};
    apriltag_pose_t pose;
    estimate_tag_pose(&info, &pose);
    d.T_cam_tag.setIdentity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) d.T_cam_tag.linear()(r, c) = pose.R->data[r * 3 + c];
      d.T_cam_tag.translation()[r] = pose.t->data[r];
    }
    free(pose.R);  // matd_t is one malloc block (TOOLCHAIN.md)
    free(pose.t);
    out.push_back(d);
  }
  apriltag_detections_destroy(dets);
  apriltag_detector_destroy(td);
  tag36h11_destroy(tf);
  return out;
}

Scene WallWithTags(std::vector<SceneTag> tags) {
  Scene s;
  Material wall;
  wall.texture = TextureType::kNoise;
  wall.color_a = Eigen::Vector3f(0.8f, 0.78f, 0.72f);
  wall.color_b = Eigen::Vector3f(0.65f, 0.63f, 0.6f);
  wall.scale_m = 0.3;
  const int m = s.AddMaterial(wall);
  AddWall(&s, Eigen::Vector2d(3, 2), Eigen::Vector2d(-3, 2), 0.0, 2.5, m, {});  // faces -y
  s.tags = std::move(tags);
  for (size_t i = 0; i < s.tags.size(); ++i) s.AddTagQuad(i);
  return s;
}

SceneTag Tag(int id, double x, double z, double size) {
  SceneTag t;
  t.id = t.rendered_id = id;
  t.size_m = size;
  t.T_world_tag.setIdentity();
  t.T_world_tag.linear() = FacingRotation(-M_PI / 2);
  t.T_world_tag.translation() = Eigen::Vector3d(x, 2.0, z);
  t.T_world_tag_mapped = t.T_world_tag;
  return t;
}

TEST(SimTags, DetectedAtProjectedCornersWithTruePose) {
  const Scene s = WallWithTags({Tag(3, -0.25, 1.0, 0.16), Tag(17, 0.3, 1.1, 0.16)});
  const CameraIntrinsics k = IntrinsicsFromFov(640, 480, 60 * M_PI / 180);
  const ColorRenderer renderer(k, ColorSimConfig());
  // Camera 1.1 m from the wall, looking at it (+y) a little obliquely.
  for (double yaw_deg : {90.0, 75.0, 105.0}) {
    const Eigen::Isometry3d T_world_cam =
        CameraMount(Eigen::Vector3d(0, 0.9, 1.0), yaw_deg * M_PI / 180, 0.05, 0.03);
    const ImageRgb8 img = renderer.Render(s.quads, s.materials, T_world_cam, 1, 0);
    const std::vector<Detection> dets = Detect(img, k, 0.16);
    int matched = 0;
    for (const SceneTag& tag : s.tags) {
      const Eigen::Isometry3d T_cam_tag = T_world_cam.inverse() * tag.T_world_tag;
      const Detection* det = nullptr;
      for (const Detection& d : dets) {
        if (d.id == tag.id) det = &d;
      }
      const Eigen::Vector3d c = T_cam_tag.translation();
      const double u = k.fx_px * c.x() / c.z() + k.cx_px;
      if (u < 60 || u > 580) continue;  // not (fully) in view at this yaw
      ASSERT_NE(det, nullptr) << "tag " << tag.id << " at yaw " << yaw_deg;
      ++matched;
      // Corner order of estimate_tag_pose's object points: (-s/2, s/2), (s/2, s/2),
      // (s/2, -s/2), (-s/2, -s/2) in the tag frame.
      const double h = 0.5 * tag.size_m;
      const Eigen::Vector3d obj[4] = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
      for (int i = 0; i < 4; ++i) {
        const Eigen::Vector3d p = T_cam_tag * obj[i];
        const double pu = k.fx_px * p.x() / p.z() + k.cx_px, pv = k.fy_px * p.y() / p.z() + k.cy_px;
        // AprilTag's pixel centres are at +0.5 relative to OpenCV's (integer) convention.
        EXPECT_NEAR(det->corners[i][0] - 0.5, pu, 1.0) << "tag " << tag.id << " corner " << i;
        EXPECT_NEAR(det->corners[i][1] - 0.5, pv, 1.0) << "tag " << tag.id << " corner " << i;
      }
      const Eigen::Isometry3d err = T_cam_tag.inverse() * det->T_cam_tag;
      EXPECT_LT(err.translation().norm(), 0.02) << "tag " << tag.id;
      EXPECT_LT(RotationAngle(err), 3.0 * M_PI / 180) << "tag " << tag.id;
    }
    EXPECT_GE(matched, 1);
  }
}

TEST(SimTags, MisidentifiedTagRendersTheOtherId) {
  SceneTag t = Tag(5, 0.0, 1.0, 0.16);
  t.rendered_id = 9;
  const Scene s = WallWithTags({t});
  const CameraIntrinsics k = IntrinsicsFromFov(640, 480, 60 * M_PI / 180);
  const ImageRgb8 img =
      ColorRenderer(k, ColorSimConfig())
          .Render(s.quads, s.materials, CameraMount(Eigen::Vector3d(0, 1.0, 1.0), M_PI / 2, 0, 0),
                  1, 0);
  const std::vector<Detection> dets = Detect(img, k, 0.16);
  ASSERT_EQ(dets.size(), 1u);
  EXPECT_EQ(dets[0].id, 9);
}

}  // namespace
}  // namespace tofslam::sim
