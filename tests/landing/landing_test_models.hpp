#pragma once
// The MIT Humanoid for the landing tests, and a crouched standing configuration (the shipped motions' landing
// posture: hip pitch −0.5, knee 1.0, ankle −0.5 rad) with every foot point on the ground.
#include <string>

#include "models/actuators.hpp"
#include "models/dynamics.hpp"
#include "models/urdf_loader.hpp"
#include "trajectories/trajectory.hpp"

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

/// A plan that holds configuration q still: `knots` knots `knot_s` apart, the first `stance_knots` with every foot
/// point in contact and carrying an equal share of the weight, the rest in flight (no contact, no force). Its
/// centroidal momentum and rate are zero; callers write their own.
inline Trajectory still_plan(const Model& model, const VecXd& q, int knots, int stance_knots, double knot_s) {
  TrajectoryMetadata metadata = metadata_for(model, TrajectoryKind::Plan);
  const std::vector<int> points = model.foot_contacts();
  metadata.contact_names.clear();
  for (int c : points) metadata.contact_names.push_back(model.contacts[c].name);
  metadata.phase_names = {"takeoff", "flight"};
  ChannelSet channels;
  channels.v = channels.vdot = channels.contact_active = channels.contact_f_W = channels.com_p_W = true;
  channels.com_v_W = channels.h_G = channels.hdot_G = true;
  Trajectory plan = make_trajectory(metadata, knots, channels);
  Data<double> data(model);
  forward_kinematics(model, data, q);
  const Vec3d com = center_of_mass(model, data, q);
  const int n_points = static_cast<int>(points.size());
  const double share_N = model.total_mass() * 9.81 / n_points;
  for (int k = 0; k < knots; ++k) {
    const bool stance = k < stance_knots;
    plan.time[k] = k * knot_s;
    plan.phase[k] = stance ? 0 : 1;
    plan.q.row(k) = q.transpose();
    plan.v.row(k).setZero();
    plan.vdot.row(k).setZero();
    plan.com_p_W.row(k) = com.transpose();
    plan.com_v_W.row(k).setZero();
    plan.h_G.row(k).setZero();
    plan.hdot_G.row(k).setZero();
    for (int i = 0; i < n_points; ++i) {
      plan.contact_active(k, i) = stance;
      plan.contact_f_W.row(k).segment<3>(3 * i) = Vec3d(0, 0, stance ? share_N : 0).transpose();
    }
  }
  return plan;
}

}  // namespace aakd::testing
