// ToF physics of the simulator: exact depth on known planes (noise off), the phase wrap beyond
// c / (2 f_mod), amplitude ~ reflectivity * cos(incidence) / d^2, invalid pixels below the
// amplitude threshold, flying pixels at depth edges, and the rasterizer agreeing with Raycast().
#include <gtest/gtest.h>

#include <cmath>

#include "sensors/sim/rasterizer.h"
#include "sensors/sim/scenario.h"
#include "sensors/sim/scene_builder.h"
#include "sensors/sim/tof_renderer.h"

namespace tofslam::sim {
namespace {

// A camera at the origin looking along world +x (optical z = world x).
Eigen::Isometry3d CameraAtOrigin() { return CameraMount(Eigen::Vector3d::Zero(), 0.0, 0.0, 0.0); }

// A plain plane x = d (big quad), reflectivity nir.
Scene PlaneScene(double d, double nir) {
  Scene s;
  Material m;
  m.nir_reflectivity = nir;
  const int mat = s.AddMaterial(m);
  Quad q;
  q.origin = Eigen::Vector3d(d, -50, -50);
  q.edge_u = Eigen::Vector3d(0, 100, 0);
  q.edge_v = Eigen::Vector3d(0, 0, 100);
  q.material = mat;
  s.quads.push_back(q);
  return s;
}

TofParameters Tof() {
  TofParameters p;
  p.intrinsics = IntrinsicsFromFov(64, 48, 40.0 * M_PI / 180.0);
  p.amplitude_threshold = 0.0;
  p.max_range_m = 100.0;  // let the wrap test see every range
  p.min_range_m = 0.0;
  return p;
}

TofSimConfig Exact() {
  TofSimConfig c;
  c.noise = false;
  c.supersample = 1;
  return c;
}

// Expected depth value of pixel (u, v) for a fronto-parallel plane at optical depth z: the
// camera measures the radial range r, wrapped to [0, U), and reports z of that range.
double ExpectedDepthM(const TofParameters& p, int u, int v, double z) {
  const double x = (u - p.intrinsics.cx_px) / p.intrinsics.fx_px;
  const double y = (v - p.intrinsics.cy_px) / p.intrinsics.fy_px;
  const double ray = std::sqrt(x * x + y * y + 1.0);
  const double r = std::fmod(z * ray, p.UnambiguousRangeM());
  return r / ray;
}

TEST(SimRender, DepthEqualsAnalyticPlaneDistance) {
  const TofParameters p = Tof();
  const TofRenderer tof(p, Exact());
  for (double d : {0.5, 1.3, 3.7, 6.9}) {
    const Scene s = PlaneScene(d, 0.8);
    const DepthFrame f = tof.Render(s.quads, s.materials, CameraAtOrigin(), 0.0, 1, 0);
    for (int v = 0; v < 48; v += 7) {
      for (int u = 0; u < 64; u += 9) {
        EXPECT_NEAR(f.depth.at(u, v) / p.depth_scale_per_m, ExpectedDepthM(p, u, v, d), 0.0006)
            << "d=" << d << " u=" << u << " v=" << v;
      }
    }
  }
}

TEST(SimRender, TiltedPlaneMatchesRayPlaneIntersection) {
  // A plane through (2, 0, 0) with normal (1, 0.5, 0.2): per pixel, the analytic intersection.
  Scene s;
  s.AddMaterial(Material());
  const Eigen::Vector3d n = Eigen::Vector3d(1, 0.5, 0.2).normalized();
  const Eigen::Vector3d a = n.cross(Eigen::Vector3d::UnitZ()).normalized(), b = n.cross(a);
  Quad q;
  q.origin = Eigen::Vector3d(2, 0, 0) - 20 * a - 20 * b;
  q.edge_u = 40 * a;
  q.edge_v = 40 * b;
  s.quads.push_back(q);
  const TofParameters p = Tof();
  const Eigen::Isometry3d T = CameraAtOrigin();
  const DepthFrame f = TofRenderer(p, Exact()).Render(s.quads, s.materials, T, 0.0, 1, 0);
  for (int v = 0; v < 48; v += 5) {
    for (int u = 0; u < 64; u += 5) {
      const Eigen::Vector3d ray_cam((u - p.intrinsics.cx_px) / p.intrinsics.fx_px,
                                    (v - p.intrinsics.cy_px) / p.intrinsics.fy_px, 1.0);
      const Eigen::Vector3d ray_w = T.linear() * ray_cam;
      const double z = n.dot(Eigen::Vector3d(2, 0, 0)) / n.dot(ray_w);  // optical depth
      EXPECT_NEAR(f.depth.at(u, v) / 1000.0, z, 0.0006);
      const RayHit hit = Raycast(s.quads, Eigen::Vector3d::Zero(), ray_w.normalized());
      ASSERT_TRUE(hit.hit);
      EXPECT_NEAR(hit.range_m, z * ray_cam.norm(), 1e-9);
    }
  }
}

TEST(SimRender, PhaseWrapAppearsExactlyBeyondUnambiguousRange) {
  const TofParameters p = Tof();
  const double U = p.UnambiguousRangeM();
  EXPECT_NEAR(U, kSpeedOfLight / (2 * 20e6), 1e-9);
  const TofRenderer tof(p, Exact());
  // Centre-most pixel: range ~ z. Surfaces just inside and just beyond U.
  const int u = 32, v = 24;
  const double x = (u - p.intrinsics.cx_px) / p.intrinsics.fx_px;
  const double y = (v - p.intrinsics.cy_px) / p.intrinsics.fy_px;
  const double ray = std::sqrt(x * x + y * y + 1.0);
  for (double r : {U - 0.05, U + 0.05, U + 1.0, 1.5 * U}) {
    const Scene s = PlaneScene(r / ray, 1.0);
    const DepthFrame f = tof.Render(s.quads, s.materials, CameraAtOrigin(), 0.0, 1, 0);
    const double measured_range = f.depth.at(u, v) / 1000.0 * ray;
    const double expected = r < U ? r : r - U;
    EXPECT_NEAR(measured_range, expected, 0.001) << "true range " << r;
  }
}

TEST(SimRender, AmplitudeFallsWithSquaredDistanceAndCosine) {
  TofSimConfig c = Exact();
  c.amplitude_at_1m = 4000.0;
  const TofParameters p = Tof();
  const TofRenderer tof(p, c);
  auto centre_amplitude = [&](double d, double nir) {
    const Scene s = PlaneScene(d, nir);
    return tof.Render(s.quads, s.materials, CameraAtOrigin(), 0.0, 1, 0).amplitude.at(32, 24);
  };
  const double a1 = centre_amplitude(1.0, 0.5), a2 = centre_amplitude(2.0, 0.5);
  const double a3 = centre_amplitude(3.0, 0.5), a1w = centre_amplitude(1.0, 1.0);
  EXPECT_NEAR(a1, 4000.0 * 0.5, 0.01 * 2000);
  EXPECT_NEAR(a1 / a2, 4.0, 0.02);
  EXPECT_NEAR(a1 / a3, 9.0, 0.1);
  EXPECT_NEAR(a1w / a1, 2.0, 0.01);
  // Incidence: the same plane rotated by 60 degrees about the vertical axis, at the same
  // distance along the centre ray, reflects cos(60) = half.
  Scene s;
  Material m;
  m.nir_reflectivity = 0.5;
  s.AddMaterial(m);
  const Eigen::Vector3d n(std::cos(M_PI / 3), std::sin(M_PI / 3), 0);
  const Eigen::Vector3d a = n.cross(Eigen::Vector3d::UnitZ()).normalized(), b = n.cross(a);
  Quad q;
  q.origin = Eigen::Vector3d(1, 0, 0) - 5 * a - 5 * b;
  q.edge_u = 10 * a;
  q.edge_v = 10 * b;
  s.quads.push_back(q);
  // Pixel (32, 24) is not exactly on the axis; use the ratio to the head-on reading.
  const double tilted =
      tof.Render(s.quads, s.materials, CameraAtOrigin(), 0.0, 1, 0).amplitude.at(32, 24);
  EXPECT_NEAR(tilted / a1, 0.5, 0.03);
}

TEST(SimRender, BelowThresholdIsInvalidAndNoiseGrowsWithDistance) {
  TofParameters p = Tof();
  p.amplitude_threshold = 100.0;
  TofSimConfig c;
  c.supersample = 1;
  c.amplitude_at_1m = 2000.0;
  const TofRenderer tof(p, c);
  // nir 0.5: amplitude 1000 / d^2, so 100 is reached at d = 3.16 m.
  const Scene near = PlaneScene(1.0, 0.5), far = PlaneScene(5.0, 0.5);
  int valid_far = 0;
  double sq_near = 0, sq_far = 0;
  int n_near = 0;
  for (int k = 0; k < 4; ++k) {
    const DepthFrame fn = tof.Render(near.quads, near.materials, CameraAtOrigin(), 0.0, 7, k);
    const DepthFrame ff = tof.Render(far.quads, far.materials, CameraAtOrigin(), 0.0, 7, k);
    for (int v = 0; v < 48; ++v) {
      for (int u = 0; u < 64; ++u) {
        valid_far += ff.depth.at(u, v) != 0;
        const double e = fn.depth.at(u, v) / 1000.0 - ExpectedDepthM(p, u, v, 1.0);
        sq_near += e * e;
        ++n_near;
      }
    }
  }
  EXPECT_EQ(valid_far, 0);
  const double sigma_near = std::sqrt(sq_near / n_near);
  EXPECT_GT(sigma_near, 0.001);  // millimetres close
  EXPECT_LT(sigma_near, 0.01);
  // At 3 m (amplitude 111, just valid) sigma is centimetres.
  const Scene mid = PlaneScene(3.0, 0.5);
  const DepthFrame fm = tof.Render(mid.quads, mid.materials, CameraAtOrigin(), 0.0, 7, 9);
  for (int v = 0; v < 48; ++v) {
    for (int u = 0; u < 64; ++u) {
      if (fm.depth.at(u, v) == 0) continue;
      const double e = fm.depth.at(u, v) / 1000.0 - ExpectedDepthM(p, u, v, 3.0);
      sq_far += e * e;
      ++valid_far;
    }
  }
  ASSERT_GT(valid_far, 1000);
  EXPECT_GT(std::sqrt(sq_far / valid_far), 3.0 * sigma_near);
}

TEST(SimRender, FlyingPixelsAtDepthEdges) {
  // A board at 1 m covering the left half of the view in front of a wall at 3 m: with
  // supersampling, pixels on the edge read ranges between the two surfaces.
  Scene s = PlaneScene(3.0, 0.8);
  Quad q;
  q.origin = Eigen::Vector3d(1.0, 0.0205, -5);  // world +y is image left; edge at u = 29.7
  q.edge_u = Eigen::Vector3d(0, 5, 0);
  q.edge_v = Eigen::Vector3d(0, 0, 10);
  q.material = 0;
  s.quads.push_back(q);
  TofSimConfig c = Exact();
  c.supersample = 4;
  const DepthFrame f =
      TofRenderer(Tof(), c).Render(s.quads, s.materials, CameraAtOrigin(), 0, 1, 0);
  int mixed = 0;
  for (int u = 0; u < 64; ++u) {
    const double z = f.depth.at(u, 24) / 1000.0;
    if (z > 1.05 && z < 2.9) ++mixed;
  }
  EXPECT_GE(mixed, 1);
  EXPECT_LE(mixed, 2);
}

TEST(SimRender, RasterizerAgreesWithRaycastOnABox) {
  Scene s;
  s.AddMaterial(Material());
  AddBox(&s, Eigen::Vector3d(1.5, -0.4, -0.3), Eigen::Vector3d(2.2, 0.3, 0.5), 0.4, 0);
  AddWall(&s, Eigen::Vector2d(4, 3), Eigen::Vector2d(4, -3), -1.0, 1.5, 0,
          {WallOpening{2.0, 0.9, 1.6, 0.0, 0.3, 0}});
  CameraIntrinsics k = IntrinsicsFromFov(64, 48, 40.0 * M_PI / 180.0);
  k.distortion = {-0.2, 0.05, 0.001, -0.001, 0.0};  // the distorted path too
  for (bool distorted : {false, true}) {
    CameraIntrinsics kk = k;
    if (!distorted) kk.distortion = {0, 0, 0, 0, 0};
    const RayGrid grid = RayGrid::FromIntrinsics(kk, 2);
    const Eigen::Isometry3d T = CameraMount(Eigen::Vector3d(0, 0.1, 0.05), 0.1, 0.05, 0.02);
    GBuffer gb;
    Rasterize(s.quads, T, grid, 0.02, &gb);
    for (size_t i = 0; i < gb.size(); i += 13) {
      const Eigen::Vector3d ray(grid.xy[i].x(), grid.xy[i].y(), 1.0);
      const RayHit hit = Raycast(s.quads, T.translation(), (T.linear() * ray).normalized());
      ASSERT_EQ(hit.hit, gb.quad[i] >= 0);
      if (hit.hit) {
        EXPECT_NEAR(hit.range_m, gb.z[i] * ray.norm(), 1e-9);
      }
    }
  }
}

}  // namespace
}  // namespace tofslam::sim
