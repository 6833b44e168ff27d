// The ground and the things on it, as a scene describes them ([[terrain.patch]],
// [[terrain.slab]], [[obstacle]]; docs/scenes.md). Read once, validated, shared by the Box2D
// back-end and the views.
#pragma once

#include <span>
#include <vector>

#include "panservo/core/params.hpp"
#include "panservo/core/types.hpp"

namespace panservo {

struct TerrainPatch {
  std::vector<Vec2> polygon;  // convex, counter-clockwise [m]
  double friction = 0.8;      // mu against the robot's feet
};

// A loose sheet lying on the ground or on another sheet: a body of its own the robot can push.
struct TerrainSlab {
  std::vector<Vec2> polygon;     // convex, counter-clockwise, in world at t = 0 [m]
  double friction = 0.8;         // mu between the robot and the slab
  double ground_friction = 0.1;  // mu between the slab and what it lies on
  double mass = 2.0;             // [kg]
  int on = -1;                   // index of the slab it lies on (an earlier one), -1: the ground
};

struct Obstacle {
  std::vector<Vec2> polygon;  // convex, counter-clockwise [m]
};

struct Terrain {
  double default_friction = 0.8;   // mu where no patch lies
  double slab_friction_scale = 1;  // multiplies every slab's ground_friction (a sweep's axis)
  double slab_jitter = 0;          // each slab placed up to this far off its polygon [m], per seed
  std::vector<TerrainPatch> patches;
  std::vector<TerrainSlab> slabs;
  std::vector<Obstacle> obstacles;
};

// Area centroid of a polygon (its vertices' mean when its area is zero).
Vec2 polygon_centroid(const std::vector<Vec2>& poly);
// A point p of a movable body at pose q = (x, y, angle): R(angle) p + (x, y), the convention of
// RobotBackend::movable_pose.
Vec2 body_to_world(const Vec3& q, const Vec2& p);
// How far a slab's area centroid moved from pose `start` to pose `now` [m].
double slab_moved(const TerrainSlab& slab, const Vec3& start, const Vec3& now);

// The terrain's entries of the parameter table (section "terrain").
std::span<const Param<Terrain>> terrain_params();

}  // namespace panservo
