#include "models/terrain.hpp"

#include <cmath>

#include "models/yaml.hpp"

namespace aakd {

namespace {

/// Rotation about world z by yaw (box frame → world).
Mat3d yaw_rotation(double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Mat3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

double sign_of(double x) { return x < 0 ? -1.0 : 1.0; }

Vec3d read_vec3(YamlMap& map, const std::string& key, const Vec3d& fallback) {
  const auto values = map.optional<std::vector<double>>(key);
  if (!values) return fallback;
  if (values->size() != 3) {
    throw InputError(map.where(key) + "expected 3 numbers [x, y, z], got " + std::to_string(values->size()));
  }
  return Vec3d((*values)[0], (*values)[1], (*values)[2]);
}

}  // namespace

TerrainDistance box_signed_distance(const TerrainBox& box, const Vec3d& p_W) {
  const Mat3d R_WL = yaw_rotation(box.yaw);
  const Vec3d p_L = R_WL.transpose() * (p_W - box.center_W);
  const Vec3d half = 0.5 * box.size;
  const Vec3d q = p_L.cwiseAbs() - half;  // > 0 along an axis where the point lies beyond that face pair
  TerrainDistance out;
  if ((q.array() > 0).any()) {
    Vec3d outside = q.cwiseMax(0.0);
    for (int k = 0; k < 3; ++k) outside[k] *= sign_of(p_L[k]);
    out.distance = outside.norm();
    out.normal_W = R_WL * (outside / out.distance);
  } else {
    int axis = 0;
    out.distance = q.maxCoeff(&axis);  // ≤ 0: depth below the nearest face
    Vec3d n_L = Vec3d::Zero();
    n_L[axis] = sign_of(p_L[axis]);
    out.normal_W = R_WL * n_L;
  }
  return out;
}

double Terrain::height_at(double x, double y) const {
  double height = ground_height;
  for (const TerrainBox& box : boxes) {
    const Vec3d p_L = yaw_rotation(box.yaw).transpose() * (Vec3d(x, y, box.center_W.z()) - box.center_W);
    if (std::abs(p_L.x()) <= 0.5 * box.size.x() && std::abs(p_L.y()) <= 0.5 * box.size.y()) {
      height = std::max(height, box.center_W.z() + 0.5 * box.size.z());
    }
  }
  return height;
}

Vec3d Terrain::surface_normal_at(double /*x*/, double /*y*/) const { return Vec3d::UnitZ(); }

TerrainDistance Terrain::signed_distance(const Vec3d& p_W) const {
  TerrainDistance nearest{p_W.z() - ground_height, Vec3d::UnitZ()};
  for (const TerrainBox& box : boxes) {
    const TerrainDistance d = box_signed_distance(box, p_W);
    if (d.distance < nearest.distance) nearest = d;
  }
  return nearest;
}

Terrain parse_terrain(YamlMap& section) {
  Terrain terrain;
  terrain.ground_height = section.get("ground_height", terrain.ground_height);
  terrain.friction = section.get("friction", terrain.friction);
  if (!(terrain.friction >= 0) || !std::isfinite(terrain.friction)) {
    throw InputError(section.where("friction") + "expected a friction coefficient >= 0, got " +
                     std::to_string(terrain.friction));
  }
  if (section.has("boxes")) {
    const YAML::Node list = section.node("boxes");
    if (!list.IsSequence()) throw InputError(section.where("boxes") + "expected a list of boxes");
    for (std::size_t i = 0; i < list.size(); ++i) {
      YamlMap entry(list[i], section.file(), section.child_context("boxes") + "[" + std::to_string(i) + "]");
      TerrainBox box;
      box.center_W = read_vec3(entry, "center", box.center_W);
      if (!entry.has("size")) throw InputError(entry.where() + "missing required field 'size'");
      box.size = read_vec3(entry, "size", box.size);
      if ((box.size.array() <= 0).any() || !box.size.allFinite()) {
        throw InputError(entry.where("size") + "expected 3 side lengths > 0 (m)");
      }
      box.yaw = entry.get("yaw", 0.0);
      entry.finish();
      terrain.boxes.push_back(box);
    }
  }
  section.finish();
  return terrain;
}

}  // namespace aakd
