#include "sensors/sim/scene_builder.h"

#include <algorithm>
#include <cmath>

namespace tofslam::sim {

namespace {

Quad MakeQuad(const Eigen::Vector3d& o, const Eigen::Vector3d& eu, const Eigen::Vector3d& ev,
              int material, double u_off = 0.0, double v_off = 0.0) {
  Quad q;
  q.origin = o;
  q.edge_u = eu;
  q.edge_v = ev;
  q.material = material;
  q.u_offset_m = u_off;
  q.v_offset_m = v_off;
  return q;
}

}  // namespace

void AddWall(Scene* scene, const Eigen::Vector2d& from, const Eigen::Vector2d& to, double z0,
             double z1, int material, std::vector<WallOpening> openings) {
  const Eigen::Vector2d d2 = to - from;
  const double length = d2.norm();
  if (length <= 0 || z1 <= z0) return;
  const Eigen::Vector3d d(d2.x() / length, d2.y() / length, 0.0);
  const Eigen::Vector3d back(d.y(), -d.x(), 0.0);  // away from the front (left) side
  const Eigen::Vector3d up(0, 0, 1);
  const Eigen::Vector3d start(from.x(), from.y(), 0.0);
  auto P = [&](double u, double z) -> Eigen::Vector3d { return start + u * d + z * up; };
  auto piece = [&](double u0, double u1, double za, double zb) {
    if (u1 - u0 > 1e-9 && zb - za > 1e-9) {
      scene->quads.push_back(
          MakeQuad(P(u0, za), (u1 - u0) * d, (zb - za) * up, material, u0, za - z0));
    }
  };
  std::sort(openings.begin(), openings.end(),
            [](const WallOpening& a, const WallOpening& b) { return a.at_m < b.at_m; });
  double u = 0.0;
  for (const WallOpening& o : openings) {
    const double a = std::clamp(o.at_m, u, length), b = std::clamp(o.at_m + o.width_m, a, length);
    const double zs = std::min(z1, z0 + o.sill_m), zt = std::min(z1, zs + o.height_m);
    piece(u, a, z0, z1);
    piece(a, b, zt, z1);  // above the opening
    piece(a, b, z0, zs);  // below (windows)
    u = b;
    if (o.depth_m <= 0 || b - a <= 0 || zt - zs <= 0) continue;
    const Eigen::Vector3d dep = o.depth_m * back;
    scene->quads.push_back(MakeQuad(P(a, zs) + dep, (b - a) * d, (zt - zs) * up, o.material));
    scene->quads.push_back(MakeQuad(P(a, zs), dep, (zt - zs) * up, material));  // jambs
    scene->quads.push_back(MakeQuad(P(b, zs), dep, (zt - zs) * up, material));
    scene->quads.push_back(MakeQuad(P(a, zt), (b - a) * d, dep, material));  // lintel
    if (zs > z0) scene->quads.push_back(MakeQuad(P(a, zs), (b - a) * d, dep, material));
  }
  piece(u, length, z0, z1);
}

void AddBox(Scene* scene, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double yaw,
            int material) {
  const Eigen::Vector3d c = 0.5 * (lo + hi);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d e = hi - lo;
  auto corner = [&](double x, double y, double z) {
    return Eigen::Vector3d(c + R * (Eigen::Vector3d(x, y, z) - c));
  };
  const Eigen::Vector3d ex = R * Eigen::Vector3d(e.x(), 0, 0),
                        ey = R * Eigen::Vector3d(0, e.y(), 0);
  const Eigen::Vector3d ez(0, 0, e.z());
  scene->quads.push_back(MakeQuad(corner(lo.x(), lo.y(), lo.z()), ex, ez, material));
  scene->quads.push_back(MakeQuad(corner(lo.x(), hi.y(), lo.z()), ex, ez, material));
  scene->quads.push_back(MakeQuad(corner(lo.x(), lo.y(), lo.z()), ey, ez, material));
  scene->quads.push_back(MakeQuad(corner(hi.x(), lo.y(), lo.z()), ey, ez, material));
  scene->quads.push_back(MakeQuad(corner(lo.x(), lo.y(), hi.z()), ex, ey, material));
  scene->quads.push_back(MakeQuad(corner(lo.x(), lo.y(), lo.z()), ex, ey, material));
}

void AddHorizontal(Scene* scene, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double z,
                   int material) {
  scene->quads.push_back(
      MakeQuad(Eigen::Vector3d(lo.x(), lo.y(), z), Eigen::Vector3d(hi.x() - lo.x(), 0, 0),
               Eigen::Vector3d(0, hi.y() - lo.y(), 0), material, lo.x(), lo.y()));
}

Eigen::Matrix3d FacingRotation(double yaw) {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(-std::sin(yaw), std::cos(yaw), 0);   // x: right for the viewer
  R.col(1) = Eigen::Vector3d(0, 0, -1);                           // y: down
  R.col(2) = Eigen::Vector3d(-std::cos(yaw), -std::sin(yaw), 0);  // z: into the tag
  return R;
}

int AddChessboardMover(Scene* scene, int cols, int rows, double square_m, double margin_m,
                       const Mover& mover) {
  const int index = static_cast<int>(scene->movers.size());
  scene->movers.push_back(mover);
  Material m;
  m.texture = TextureType::kChecker;
  m.color_a = Eigen::Vector3f(0.93f, 0.93f, 0.93f);
  m.color_b = Eigen::Vector3f(0.04f, 0.04f, 0.04f);
  m.scale_m = square_m;
  m.checker_cols = cols + 1;
  m.checker_rows = rows + 1;
  m.checker_margin_m = margin_m;
  Quad q;
  q.origin = Eigen::Vector3d::Zero();
  q.edge_u = Eigen::Vector3d((cols + 1) * square_m + 2 * margin_m, 0, 0);
  q.edge_v = Eigen::Vector3d(0, (rows + 1) * square_m + 2 * margin_m, 0);
  q.material = scene->AddMaterial(m);
  q.mover = index;
  scene->quads.push_back(q);
  scene->chessboard_mover = index;
  scene->chessboard_corners_board.clear();
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < cols; ++i) {
      scene->chessboard_corners_board.emplace_back(margin_m + (i + 1) * square_m,
                                                   margin_m + (j + 1) * square_m, 0.0);
    }
  }
  return index;
}

}  // namespace tofslam::sim
