// Building blocks for scenes: walls with door recesses, boxes, horizontal rectangles, tags and a
// chessboard. Walls run from `from` to `to` (world x, y) between two heights; their front side is
// on the LEFT of the from->to direction, and recesses go into the wall, away from the front.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "sensors/sim/scene.h"

namespace tofslam::sim {

struct WallOpening {
  double at_m = 0.0;  // distance from `from` to the opening's first edge
  double width_m = 0.9;
  double height_m = 2.0;
  double sill_m = 0.0;    // bottom of the opening above the wall's bottom (0: a door)
  double depth_m = 0.15;  // recess depth; 0: a hole with nothing behind
  int material = 0;       // the recess back (the door leaf)
};

void AddWall(Scene* scene, const Eigen::Vector2d& from, const Eigen::Vector2d& to, double z0,
             double z1, int material, std::vector<WallOpening> openings);
// Axis-aligned box rotated by yaw about its vertical centre line; all six faces.
void AddBox(Scene* scene, const Eigen::Vector3d& min_m, const Eigen::Vector3d& max_m,
            double yaw_rad, int material);
// Horizontal rectangle (floor, ceiling, table top).
void AddHorizontal(Scene* scene, const Eigen::Vector2d& min_m, const Eigen::Vector2d& max_m,
                   double z_m, int material);

// Rotation of a vertical tag (or board) facing direction yaw (its visible side's outward normal
// is (cos yaw, sin yaw, 0)), in the tag frame convention of scene.h (x right, y down, z into it).
Eigen::Matrix3d FacingRotation(double facing_yaw_rad);

// A chessboard mover: cols x rows INNER corners, square edge, white margin. Board frame: origin at
// the board's top-left outer corner, x right, y down, z into the board. Adds the quad (with a
// new checker material) and fills scene->chessboard_corners_board (row-major, OpenCV order).
int AddChessboardMover(Scene* scene, int inner_cols, int inner_rows, double square_m,
                       double margin_m, const Mover& mover);

}  // namespace tofslam::sim
