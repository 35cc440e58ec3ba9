#pragma once
// Models for the simulator tests: a rigid block built in code (no files), the MIT Humanoid from the shipped files.
#include <string>

#include "models/actuators.hpp"
#include "models/model.hpp"
#include "models/urdf_loader.hpp"

namespace aakd::testing {

/// A floating rigid block (no joints) of the given mass and full side lengths, with a collision point at each of its
/// 8 corners. Its inertia is the solid box's.
inline Model block_model(double mass, const Vec3d& size) {
  Model m;
  m.name = "block";
  m.n_joints = 0;
  m.n_bodies = 1;
  m.nq = 7;
  m.nv = 6;
  m.body_names = {"block"};
  m.parent = {-1};
  m.X_tree = {Transform<double>()};
  m.axis = {Vec3d::Zero()};
  const Vec3d s2 = size.cwiseProduct(size);
  const Mat3d I = (mass / 12.0) * Vec3d(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y()).asDiagonal();
  m.inertia = {Inertia<double>::from_com(mass, Vec3d::Zero(), I)};
  m.rotor_inertia = {Inertia<double>()};
  for (int k = 0; k < 8; ++k) {
    ContactPoint c;
    c.name = "corner" + std::to_string(k) + "_contact";
    c.body = 0;
    c.p_B = 0.5 * Vec3d((k & 1) ? 1 : -1, (k & 2) ? 1 : -1, (k & 4) ? 1 : -1).cwiseProduct(size);
    c.role = ContactRole::Collision;
    m.contacts.push_back(c);
  }
  return m;
}

inline std::string humanoid_urdf() { return std::string(AAKD_SOURCE_DIR) + "/models/robots/mit_humanoid.urdf"; }

inline const Model& humanoid() {
  static const Model model = load_model(humanoid_urdf());
  return model;
}

inline const ActuatorSet& humanoid_actuators() {
  static const ActuatorSet set = load_actuator_file(default_actuator_file(humanoid_urdf()));
  return set;
}

}  // namespace aakd::testing
