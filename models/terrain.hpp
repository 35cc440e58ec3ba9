#pragma once
/// Terrain: a flat ground plane plus solid boxes (axis-aligned, optionally rotated about the world z axis), with one
/// Coulomb friction coefficient. The planner (terrain constraints, motion selector) and the simulator (contacts) read
/// the same description, so a plan and its simulation see the same world.
///
/// YAML section (every field optional; the defaults are an infinite flat floor at z = 0 with μ = 0.8):
///
///   terrain:
///     ground_height: 0.0                # m, world z of the floor
///     friction: 0.8                     # Coulomb μ of every surface
///     boxes:
///       - {center: [1.0, 0.0, 0.15], size: [0.6, 1.2, 0.3], yaw: 0.0}   # m, full side lengths, rad about world z
///
/// Geometry is the union of the half-space z ≤ ground_height and the boxes. signed_distance is that union's signed
/// distance (negative inside a solid) with the outward normal of the nearest surface.
#include <string>
#include <vector>

#include "models/spatial.hpp"

namespace aakd {

class YamlMap;

struct TerrainBox {
  Vec3d center_W = Vec3d::Zero();  ///< m, world
  Vec3d size = Vec3d::Ones();      ///< m, full side lengths along the box's own x, y, z axes (all > 0)
  double yaw = 0;                  ///< rad, rotation of the box about the world z axis
};

/// Signed distance of a point to the terrain and the surface's outward unit normal there (world frame).
struct TerrainDistance {
  double distance = 0;              ///< m, > 0 outside every solid, < 0 inside (penetration depth)
  Vec3d normal_W = Vec3d::UnitZ();  ///< outward normal of the nearest surface
};

struct Terrain {
  double ground_height = 0;         ///< m, world z of the floor
  std::vector<TerrainBox> boxes;
  double friction = 0.8;            ///< Coulomb μ (rubber sole on a floor); same on every surface

  /// Height of the highest surface under (x, y): the floor or the top of a box whose footprint holds (x, y).
  double height_at(double x, double y) const;
  /// Outward normal of the top surface under (x, y) (always +z: floors and box tops are horizontal).
  Vec3d surface_normal_at(double x, double y) const;
  /// Signed distance of the world point p_W and the normal of the nearest surface.
  TerrainDistance signed_distance(const Vec3d& p_W) const;
};

/// Signed distance of p_W to one box, with the outward normal of the nearest face (edges and corners: the
/// direction from the nearest point on the box).
TerrainDistance box_signed_distance(const TerrainBox& box, const Vec3d& p_W);

/// Reads a `terrain:` section; throws InputError naming file, line and field (a box with a non-positive size, a
/// centre that is not 3 numbers, a negative friction, unknown keys).
Terrain parse_terrain(YamlMap& section);

}  // namespace aakd
