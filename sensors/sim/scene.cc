#include "sensors/sim/scene.h"

#include <algorithm>
#include <cmath>

#include "sensors/geometry.h"
#include "sensors/sim/tag_bitmaps.h"

namespace tofslam::sim {

Eigen::Isometry3d Mover::PoseAt(double t) const {
  if (T_world_object.empty()) return Eigen::Isometry3d::Identity();
  if (t <= key_stamps_s.front()) return T_world_object.front();
  if (t >= key_stamps_s.back()) return T_world_object.back();
  const size_t i = static_cast<size_t>(
      std::upper_bound(key_stamps_s.begin(), key_stamps_s.end(), t) - key_stamps_s.begin());
  return InterpolatePoseAt(key_stamps_s[i - 1], T_world_object[i - 1], key_stamps_s[i],
                           T_world_object[i], t);
}

int Scene::AddMaterial(const Material& m) {
  materials.push_back(m);
  return static_cast<int>(materials.size()) - 1;
}

Quad TagQuad(const Eigen::Isometry3d& T_world_tag, double size_m, double offset_m) {
  // The 10x10 bitmap spans [-5/8, 5/8] * size_m in tag x and y; row 0 is at tag y = -5/8 size.
  const double h = 0.5 * size_m * 10.0 / 8.0;
  Quad q;
  q.origin = T_world_tag * Eigen::Vector3d(-h, -h, -offset_m);  // -z: towards the viewer
  q.edge_u = T_world_tag.linear() * Eigen::Vector3d(2 * h, 0, 0);
  q.edge_v = T_world_tag.linear() * Eigen::Vector3d(0, 2 * h, 0);
  return q;
}

void Scene::AddTagQuad(size_t index) {
  const SceneTag& tag = tags[index];
  Material m;
  m.texture = TextureType::kTag;
  m.tag_id = tag.rendered_id;
  m.tag_bitmap = Tag36h11Bitmap(tag.rendered_id);
  m.tag_bitmap_size = Tag36h11BitmapSize();
  m.color_a = Eigen::Vector3f(0.92f, 0.92f, 0.92f);
  m.color_b = Eigen::Vector3f(0.03f, 0.03f, 0.03f);
  Quad q = TagQuad(tag.T_world_tag, tag.size_m, 0.002);
  q.material = AddMaterial(m);
  quads.push_back(q);
}

std::vector<Quad> Scene::QuadsAt(double t) const {
  std::vector<Quad> out = quads;
  std::vector<Eigen::Isometry3d> poses;
  for (const Mover& m : movers) poses.push_back(m.PoseAt(t));
  for (Quad& q : out) {
    if (q.mover < 0) continue;
    const Eigen::Isometry3d& T = poses[static_cast<size_t>(q.mover)];
    q.origin = T * q.origin;
    q.edge_u = T.linear() * q.edge_u;
    q.edge_v = T.linear() * q.edge_v;
    q.mover = -1;
  }
  return out;
}

RayHit Raycast(const std::vector<Quad>& quads, const Eigen::Vector3d& origin,
               const Eigen::Vector3d& dir, double min_range_m) {
  RayHit best;
  for (size_t i = 0; i < quads.size(); ++i) {
    const Quad& q = quads[i];
    const Eigen::Vector3d n = q.edge_u.cross(q.edge_v);
    const double denom = n.dot(dir);
    if (std::abs(denom) < 1e-12 * n.norm()) continue;
    const double r = n.dot(q.origin - origin) / denom;
    if (!(r > min_range_m) || (best.hit && r >= best.range_m)) continue;
    const Eigen::Vector3d d = origin + r * dir - q.origin;
    const double s = d.dot(q.edge_u) / q.edge_u.squaredNorm();
    const double t = d.dot(q.edge_v) / q.edge_v.squaredNorm();
    if (s < 0 || s > 1 || t < 0 || t > 1) continue;
    best.hit = true;
    best.range_m = r;
    best.quad = static_cast<int>(i);
    best.s = s;
    best.t = t;
    best.normal = n.normalized() * (denom > 0 ? -1.0 : 1.0);
  }
  return best;
}

}  // namespace tofslam::sim
