#pragma once
// The MIT Humanoid for the landing tests, and a crouched standing configuration (the shipped motions' landing
// posture: hip pitch −0.5, knee 1.0, ankle −0.5 rad) with every foot point on the ground.
#include <string>

#include "models/actuators.hpp"
#include "models/dynamics.hpp"
#include "models/urdf_loader.hpp"

namespace aakd::testing {

inline std::string landing_humanoid_urdf() { return std::string(AAKD_SOURCE_DIR) + "/models/robots/mit_humanoid.urdf"; }

inline const Model& landing_humanoid() {
  static const Model model = load_model(landing_humanoid_urdf());
  return model;
}

inline const ActuatorSet& landing_humanoid_actuators() {
  static const ActuatorSet set = load_actuator_file(default_actuator_file(landing_humanoid_urdf()));
  return set;
}

/// Joint angles of the landing posture (dim n).
inline VecXd landing_posture(const Model& model) {
  VecXd joints = VecXd::Zero(model.n_joints);
  for (const char* side : {"right", "left"}) {
    const std::string s(side);
    joints[model.joint_index(s + "_hip_pitch")] = -0.5;
    joints[model.joint_index(s + "_knee")] = 1.0;
    joints[model.joint_index(s + "_ankle")] = -0.5;
  }
  return joints;
}

/// The landing posture with its lowest foot point `clearance` above z = 0 (0: standing).
inline VecXd crouched_configuration(const Model& model, double clearance) {
  VecXd q = neutral_configuration(model);
  q.tail(model.n_joints) = landing_posture(model);
  Data<double> data(model);
  forward_kinematics(model, data, q);
  double lowest = 1e9;
  for (int c : model.foot_contacts()) {
    lowest = std::min(lowest, point_position(data, model.contacts[c].body, model.contacts[c].p_B).z());
  }
  q[2] = -lowest + clearance;
  return q;
}

}  // namespace aakd::testing
