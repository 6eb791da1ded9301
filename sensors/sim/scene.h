// The simulated world: textured planar quads (walls, floor, ceiling, box faces, tags, boards).
// A quad is origin + s * edge_u + t * edge_v for s, t in [0, 1]; it is seen from both sides.
// Texture coordinates are metres along the edges (s * |edge_u|, t * |edge_v|), so a brick is the
// same size on every wall.
//
// Tag frame (the one AprilTag's estimate_tag_pose returns as T_cam_tag, used in landmarks.yaml):
// origin at the tag centre, x to the right and y DOWN as the tag appears to a viewer in front of
// it, z INTO the tag (away from that viewer). size_m is the edge of the black square (8 of the 10
// cells of a tag36h11 bitmap); the white outer border ring is extra, so the rendered quad is
// size_m * 10 / 8 wide.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace tofslam::sim {

enum class TextureType { kPlain, kNoise, kBricks, kStripes, kPoster, kChecker, kTiles, kTag };

struct Material {
  TextureType texture = TextureType::kPlain;
  Eigen::Vector3f color_a{0.8f, 0.8f, 0.8f};  // linear RGB in [0, 1]
  Eigen::Vector3f color_b{0.3f, 0.3f, 0.3f};  // second colour (mortar, stripes, dark squares)
  double scale_m = 0.25;                      // brick / stripe / noise / square size
  double nir_reflectivity = -1.0;             // ToF reflectivity; < 0: from the colour's luminance
  // Chessboard: squares across s and t, and a white margin (metres) around them.
  int checker_cols = 0;
  int checker_rows = 0;
  double checker_margin_m = 0.0;
  int tag_id = -1;                  // kTag: tag36h11 id rendered
  std::vector<uint8_t> tag_bitmap;  // kTag: tag_bitmap_size^2 grey values, row 0 at the top
  int tag_bitmap_size = 0;
  uint64_t layout_seed = 0;  // per-object texture layout (posters, noise); from the world seed
};

struct Quad {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d edge_u = Eigen::Vector3d::UnitX();
  Eigen::Vector3d edge_v = Eigen::Vector3d::UnitY();
  int material = 0;  // index into Scene::materials
  int mover = -1;    // >= 0: the quad is given in that mover's frame
  // Texture coordinates start here (metres), so a wall split around a door keeps its pattern.
  double u_offset_m = 0.0;
  double v_offset_m = 0.0;
};

// A rigid object moved along key poses (a chessboard held in front of the robot).
struct Mover {
  std::vector<double> key_stamps_s;
  std::vector<Eigen::Isometry3d> T_world_object;  // one per key stamp
  Eigen::Isometry3d PoseAt(double t) const;
};

// A tag placed in the world: the id in landmarks.yaml, the id actually printed (they differ only
// for the mis-identified-tag fault), the true pose and the one the survey wrote down.
struct SceneTag {
  int id = 0;
  int rendered_id = 0;
  double size_m = 0.16;
  Eigen::Isometry3d T_world_tag = Eigen::Isometry3d::Identity();         // where it really is
  Eigen::Isometry3d T_world_tag_mapped = Eigen::Isometry3d::Identity();  // landmarks.yaml
};

struct Scene {
  std::vector<Material> materials;
  std::vector<Quad> quads;
  std::vector<Mover> movers;
  std::vector<SceneTag> tags;
  // Chessboard corner layout for the calibration scenario (board frame, metres), if any.
  int chessboard_mover = -1;
  std::vector<Eigen::Vector3d> chessboard_corners_board;

  int AddMaterial(const Material& m);
  // Adds the quad of a tag (and its material) for tags[index], offset 2 mm towards the viewer.
  void AddTagQuad(size_t index);
  // Quads at time t in the world frame (movers applied).
  std::vector<Quad> QuadsAt(double t) const;
};

// A ray hit: distance along the unit ray, the quad, texture coordinates s, t in [0, 1].
struct RayHit {
  bool hit = false;
  double range_m = 0.0;
  int quad = -1;
  double s = 0.0, t = 0.0;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // unit, facing the ray origin
};

// Exact ray/quad intersection against every quad (for tests and single rays; rendering uses the
// rasterizer, which gives the same answer per ray).
RayHit Raycast(const std::vector<Quad>& quads, const Eigen::Vector3d& origin,
               const Eigen::Vector3d& direction_unit, double min_range_m = 1e-6);

// The quad of a tag (bitmap including the white border ring) in the world frame.
Quad TagQuad(const Eigen::Isometry3d& T_world_tag, double size_m, double offset_m);

}  // namespace tofslam::sim
