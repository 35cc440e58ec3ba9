#pragma once
// Hand-built trajectories of the shipped MIT Humanoid for the validator tests.
#include <string>
#include <utility>

#include "models/actuators.hpp"
#include "models/dynamics.hpp"
#include "models/urdf_loader.hpp"
#include "trajectories/trajectory.hpp"

namespace aakd::test {

inline const std::string kHumanoidUrdf = std::string(AAKD_SOURCE_DIR) + "/models/robots/mit_humanoid.urdf";

/// Sample spacing of the hand-built trajectories: the planner's knot spacing.
inline constexpr double kFixtureDt_s = 0.025;

/// The configuration the fixtures stand in: knees and hips bent a little, so that gravity loads every leg joint.
inline VecXd standing_configuration(const Model& model) {
  VecXd q = VecXd::Zero(model.nq);
  q[2] = 0.6;
  q[3] = 1;  // identity quaternion
  for (const char* side : {"left", "right"}) {
    const std::string s(side);
    q[Model::q_index(model.joint_index(s + "_hip_pitch"))] = -0.4;
    q[Model::q_index(model.joint_index(s + "_knee"))] = 0.8;
    q[Model::q_index(model.joint_index(s + "_ankle"))] = -0.4;
  }
  return q;
}

/// Foot contact forces (world) that hold the robot still at q: the minimum-norm solution of "the base needs no
/// wrench", base rows of rnea(q, 0, 0) = Σ J_c,iᵀ f_i over the foot contacts. Dim 3 × the foot contacts.
inline VecXd standing_forces(const Model& model, const VecXd& q) {
  Data<double> data(model);
  forward_kinematics(model, data, q);
  const std::vector<int> feet = model.foot_contacts();
  Eigen::MatrixXd A(6, 3 * feet.size());
  Mat3X<double> J(3, model.nv);
  for (size_t i = 0; i < feet.size(); ++i) {
    point_jacobian(model, data, model.contacts[feet[i]].body, model.contacts[feet[i]].p_B, J);
    A.middleCols<3>(3 * i) = J.leftCols<6>().transpose();
  }
  const VecXd zero = VecXd::Zero(model.nv);
  const VecXd base = rnea(model, data, q, zero, zero).head<6>();
  return A.completeOrthogonalDecomposition().solve(base);
}

/// A plan of N samples standing still at q with `forces` on the feet; tau holds zeros (the planner's column).
inline Trajectory standing_plan(const Model& model, int N, TrajectoryKind kind = TrajectoryKind::Plan) {
  ChannelSet ch;
  ch.v = ch.vdot = ch.tau = ch.contact_active = ch.contact_p_W = ch.contact_f_W = true;
  TrajectoryMetadata meta = metadata_for(model, kind);
  meta.phase_names = {"standing"};
  Trajectory traj = make_trajectory(std::move(meta), N, ch);
  const VecXd q = standing_configuration(model);
  const VecXd f = standing_forces(model, q);
  Data<double> data(model);
  forward_kinematics(model, data, q);
  for (int k = 0; k < N; ++k) {
    traj.time[k] = k * kFixtureDt_s;
    traj.q.row(k) = q.transpose();
    traj.contact_f_W.row(k) = f.transpose();
    for (int i = 0; i < traj.n_contacts(); ++i) {
      const ContactPoint& c = model.contacts[model.contact_index(traj.metadata.contact_names[i])];
      traj.contact_p_W.row(k).segment<3>(3 * i) = point_position(data, c.body, c.p_B).transpose();
      traj.contact_active(k, i) = 1;
    }
  }
  return traj;
}

}  // namespace aakd::test
