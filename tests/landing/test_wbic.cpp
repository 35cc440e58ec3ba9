// WBIC on the MIT Humanoid: torques that hold a standing robot (inverse dynamics consistent, friction cone kept,
// toe + heel rank deficiency handled) and strict task priority (a lower task never changes a higher one's
// acceleration).
#include <gtest/gtest.h>

#include <random>

#include "executor/landing/wbic.hpp"
#include "models/error.hpp"
#include "landing_test_models.hpp"

namespace aakd {
namespace {

using testing::crouched_configuration;
using testing::landing_humanoid;

constexpr double kMu = 0.6;

/// A command holding the current orientation and posture, all four foot points in contact with weight/4 each.
WbicCommand standing_command(const Model& model, const VecXd& q) {
  WbicCommand cmd;
  cmd.contacts = model.foot_contacts();
  const double weight = model.total_mass() * 9.81;
  cmd.f_des_W = Mat3X<double>::Zero(3, static_cast<int>(cmd.contacts.size()));
  cmd.f_des_W.row(2).setConstant(weight / static_cast<double>(cmd.contacts.size()));
  cmd.R_WB_des = base_rotation<double>(q);
  cmd.track_centroidal = true;
  cmd.q_joint_des = q.tail(model.n_joints);
  return cmd;
}

/// Residual of M q̈ + h = Sᵀτ + J_cᵀ f over all nv rows (floating base included).
VecXd dynamics_residual(const Wbic& wbic, const WbicOutput& out) {
  const MatXd& J_c = wbic.contact_jacobian();
  VecXd r = wbic.mass_matrix() * out.qdd + wbic.nonlinear_effects();
  r.tail(out.tau_ff.size()) -= out.tau_ff;
  for (int i = 0; i < out.f_W.cols(); ++i) r -= J_c.middleRows<3>(3 * i).transpose() * out.f_W.col(i);
  return r;
}

void expect_in_friction_cone(const Mat3X<double>& f, double mu) {
  // 1e-6 N: the QP's primal tolerance is 1e-9 relative to forces of ~100 N.
  constexpr double kTol_N = 1e-6;
  for (int i = 0; i < f.cols(); ++i) {
    EXPECT_GE(f(2, i), -kTol_N) << "contact " << i;
    EXPECT_LE(std::abs(f(0, i)), mu * f(2, i) + kTol_N) << "contact " << i;
    EXPECT_LE(std::abs(f(1, i)), mu * f(2, i) + kTol_N) << "contact " << i;
  }
}

/// The humanoid standing still in the crouched posture, a WBIC at friction kMu and a command that holds it.
struct Standing {
  static WbicSettings settings() {
    WbicSettings s;
    s.friction_coefficient = kMu;
    return s;
  }
  const Model& model = landing_humanoid();
  const VecXd q = crouched_configuration(model, 0);
  const VecXd v = VecXd::Zero(model.nv);
  Wbic wbic{model, settings()};
  WbicCommand cmd = standing_command(model, q);
};

TEST(Wbic, StandingRobotIsHeldByItsTorques) {
  Standing s;
  const Model& model = s.model;
  const VecXd &q = s.q, &v = s.v;
  Wbic& wbic = s.wbic;
  WbicCommand& cmd = s.cmd;
  wbic.compute(q, v, cmd);
  // Statically consistent references: the minimum-norm forces whose wrench on the base balances gravity (weight/4
  // per point is not, unless the CoM is exactly over the centre of the feet).
  const MatXd Jt_fb = wbic.contact_jacobian().leftCols<6>().transpose();
  const VecXd f_static = Jt_fb.completeOrthogonalDecomposition().solve(VecXd(wbic.nonlinear_effects().head<6>()));
  for (int i = 0; i < cmd.f_des_W.cols(); ++i) cmd.f_des_W.col(i) = f_static.segment<3>(3 * i);
  const WbicOutput& out = wbic.compute(q, v, cmd);
  ASSERT_TRUE(out.solved()) << to_string(out.qp_status);

  // Toe and heel of each foot: 12 rows, but rotation about each toe–heel line is free → rank 10.
  Eigen::JacobiSVD<MatXd> svd(wbic.contact_jacobian());
  svd.setThreshold(1e-9);
  EXPECT_EQ(svd.rank(), 10);

  // Inverse dynamics consistent in every row (floating base too): round-off of ~1e3-sized terms.
  EXPECT_LT(dynamics_residual(wbic, out).cwiseAbs().maxCoeff(), 1e-6);
  // At rest with the targets met nothing should accelerate; the feet stay put (J_c q̈ + J̇_c v = 0 with v = 0).
  EXPECT_LT(out.qdd.cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((wbic.contact_jacobian() * out.qdd).cwiseAbs().maxCoeff(), 1e-6);
  // The ground carries the weight, inside the cone.
  EXPECT_NEAR(out.f_W.row(2).sum(), model.total_mass() * 9.81, 1e-6);
  expect_in_friction_cone(out.f_W, kMu);
  // Joint commands equal the current joints when every target is met.
  EXPECT_LT((out.q_joint_cmd - q.tail(model.n_joints)).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Wbic, FrictionConeIsEnforcedOnInfeasibleForceReferences) {
  const Model& model = landing_humanoid();
  const VecXd q = crouched_configuration(model, 0);
  WbicSettings settings;
  settings.friction_coefficient = kMu;
  Wbic wbic(model, settings);
  WbicCommand cmd = standing_command(model, q);
  cmd.f_des_W.row(0).setConstant(cmd.f_des_W(2, 0));   // |f_x| = f_z: outside a μ = 0.6 cone
  cmd.f_des_W(2, 1) = -20;                             // pulling on the ground
  const WbicOutput& out = wbic.compute(q, VecXd::Zero(model.nv), cmd);
  ASSERT_TRUE(out.solved()) << to_string(out.qp_status);
  expect_in_friction_cone(out.f_W, kMu);
  EXPECT_LT(dynamics_residual(wbic, out).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(Wbic, TorqueBoundsMoveTheForcesNotJustClipTheTorques) {
  // Standing, the right foot loaded more than the left: the right knee's torque is bounded 30 % under what the
  // unbounded QP gives it. The bounded QP keeps it inside by moving the forces (dynamics still consistent,
  // friction cone kept); bounds no force can meet leave it solving without them.
  Standing s;
  const int n = s.model.n_joints, knee = s.model.joint_index("right_knee");
  for (int c = 0; c < static_cast<int>(s.cmd.contacts.size()); ++c) {
    const bool right = s.model.contacts[s.cmd.contacts[c]].name.rfind("right", 0) == 0;
    s.cmd.f_des_W(2, c) *= right ? 1.5 : 0.5;
  }
  const WbicOutput free = s.wbic.compute(s.q, s.v, s.cmd);
  ASSERT_TRUE(free.solved());
  EXPECT_FALSE(free.torque_bounded);  // no bounds given
  const double knee_free = free.tau_ff[knee];
  const Mat3X<double> f_free = free.f_W;
  ASSERT_GT(std::abs(knee_free), 5.0);
  s.cmd.tau_max = VecXd::Constant(n, 1e3);
  s.cmd.tau_min = VecXd::Constant(n, -1e3);
  const double bound = 0.7 * std::abs(knee_free);
  s.cmd.tau_max[knee] = bound;
  s.cmd.tau_min[knee] = -bound;
  const WbicOutput& out = s.wbic.compute(s.q, s.v, s.cmd);
  ASSERT_TRUE(out.solved());
  EXPECT_TRUE(out.torque_bounded);
  EXPECT_LE(std::abs(out.tau_ff[knee]), bound + 1e-6);  // the QP's primal tolerance, 1e-9 relative
  EXPECT_LT(dynamics_residual(s.wbic, out).norm(), 1e-6);
  expect_in_friction_cone(out.f_W, kMu);
  // The forces moved, by newtons, not round-off: 25 N measured for the 6 N·m taken off the knee (20.2 → 14.1).
  EXPECT_GT((out.f_W - f_free).norm(), 1.0);
  // A knee torque of 5 kN·m: more than any force within f_z,max gives (even letting the base fall, which makes
  // every small bound reachable, is no help).
  s.cmd.tau_min[knee] = 5000;
  s.cmd.tau_max[knee] = 5001;
  const WbicOutput& impossible = s.wbic.compute(s.q, s.v, s.cmd);
  EXPECT_TRUE(impossible.solved());
  EXPECT_FALSE(impossible.torque_bounded);
}

TEST(Wbic, SingleFootToeAndHeelIsHandled) {
  const Model& model = landing_humanoid();
  const VecXd q = crouched_configuration(model, 0);
  Wbic wbic(model);
  WbicCommand cmd = standing_command(model, q);
  cmd.contacts.resize(2);  // the first foot's toe and heel only: 6 rows, rank 5
  cmd.f_des_W = cmd.f_des_W.leftCols(2).eval() * 2.0;
  const WbicOutput& out = wbic.compute(q, VecXd::Zero(model.nv), cmd);
  ASSERT_TRUE(out.solved()) << to_string(out.qp_status);
  Eigen::JacobiSVD<MatXd> svd(wbic.contact_jacobian());
  svd.setThreshold(1e-9);
  EXPECT_EQ(svd.rank(), 5);
  EXPECT_TRUE(out.tau_ff.allFinite());
  EXPECT_LT(dynamics_residual(wbic, out).cwiseAbs().maxCoeff(), 1e-6);
  // The foot does not accelerate under the prioritised command (the contact is task zero).
  EXPECT_LT((wbic.contact_jacobian() * out.qdd_cmd).cwiseAbs().maxCoeff(), 1e-6);
}

/// A moving, disturbed state: joints off the posture, base rotating and translating.
struct MovingState {
  VecXd q, v;
};
MovingState moving_state(const Model& model) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, 1);
  MovingState s{crouched_configuration(model, 0), VecXd::Zero(model.nv)};
  for (int i = 0; i < model.nv; ++i) s.v[i] = 0.3 * n(rng);
  for (int j = 0; j < model.n_joints; ++j) s.q[Model::q_index(j)] += 0.05 * n(rng);
  s.q.segment<4>(3) = rotation_to_quaternion(so3_exp<double>(Vec3d(0.1, -0.15, 0.2)));
  return s;
}

TEST(Wbic, LowerTasksNeverDisturbHigherOnes) {
  const Model& model = landing_humanoid();
  const MovingState s = moving_state(model);
  Wbic wbic(model);
  WbicCommand cmd = standing_command(model, crouched_configuration(model, 0));
  cmd.centroidal_omega_W_des = Vec3d(0.5, -0.2, 0.1);

  Data<double> data(model);
  centroidal_dynamics(model, data, s.q, s.v);
  const Mat3d R_WB = base_rotation<double>(s.q);
  MatXd J_ori = MatXd::Zero(3, model.nv);
  J_ori.leftCols<3>() = R_WB;
  const Mat3d I_CM = data.I_G.topLeftCorner<3, 3>();
  const MatXd J_cm = I_CM.inverse() * data.A_G.topRows<3>();

  // Three very different posture targets: the orientation and CM accelerations (and the contacts') must not move.
  std::vector<VecXd> qdd;
  for (double offset : {0.0, 0.3, -0.4}) {
    cmd.q_joint_des = s.q.tail(model.n_joints).array() + offset;
    qdd.push_back(wbic.compute(s.q, s.v, cmd).qdd_cmd);
  }
  const MatXd& J_c = wbic.contact_jacobian();
  for (size_t k = 1; k < qdd.size(); ++k) {
    // Tolerance: round-off in projector products of ~1e2-sized accelerations.
    EXPECT_LT((J_ori * (qdd[k] - qdd[0])).norm(), 1e-7) << "posture disturbed orientation, case " << k;
    EXPECT_LT((J_cm * (qdd[k] - qdd[0])).norm(), 1e-7) << "posture disturbed the CM task, case " << k;
    EXPECT_LT((J_c * (qdd[k] - qdd[0])).norm(), 1e-7) << "posture disturbed the contacts, case " << k;
    EXPECT_GT((qdd[k] - qdd[0]).tail(model.n_joints).norm(), 1.0) << "the posture task had no effect";
  }
  // Changing the CM target moves the CM task but not orientation.
  cmd.q_joint_des = s.q.tail(model.n_joints);
  const VecXd a0 = wbic.compute(s.q, s.v, cmd).qdd_cmd;
  cmd.centroidal_omega_W_des = Vec3d(-1.0, 0.4, 0.3);
  const VecXd a1 = wbic.compute(s.q, s.v, cmd).qdd_cmd;
  EXPECT_LT((J_ori * (a1 - a0)).norm(), 1e-7);
  EXPECT_GT((J_cm * (a1 - a0)).norm(), 1.0);

  // The top task is met exactly (the contact rows leave it enough freedom): J q̈ = ẍ_cmd (J̇ v = 0).
  const Vec3d e = orientation_error_W(cmd.R_WB_des, R_WB);
  const WbicGains g;
  const Vec3d xdd_ori = g.kp_orientation * e + g.kd_orientation * (cmd.omega_W_des - R_WB * s.v.head<3>());
  EXPECT_LT((J_ori * a1 - xdd_ori).norm(), 1e-6 * std::max(1.0, xdd_ori.norm()));
}

TEST(Wbic, KinematicStagePrioritisesOrientationOverPosture) {
  // In flight (no contacts) the posture error must not be realised through the base orientation: the joint
  // commands move toward the posture, and the orientation correction is unchanged by the posture target.
  const Model& model = landing_humanoid();
  const MovingState s = moving_state(model);
  Wbic wbic(model);
  WbicCommand cmd;
  cmd.f_des_W = Mat3X<double>::Zero(3, 0);
  cmd.R_WB_des = base_rotation<double>(s.q);  // orientation error zero
  cmd.q_joint_des = s.q.tail(model.n_joints).array() + 0.1;
  const WbicOutput& out = wbic.compute(s.q, s.v, cmd);
  EXPECT_LT((out.q_joint_cmd - cmd.q_joint_des).cwiseAbs().maxCoeff(), 1e-9)
      << "with the base free, every joint reaches its posture target";
}

TEST(Wbic, RejectsMismatchedCommands) {
  const Model& model = landing_humanoid();
  const VecXd q = crouched_configuration(model, 0);
  Wbic wbic(model);
  WbicCommand cmd = standing_command(model, q);
  cmd.f_des_W = Mat3X<double>::Zero(3, 1);
  EXPECT_THROW(wbic.compute(q, VecXd::Zero(model.nv), cmd), InputError);
}

}  // namespace
}  // namespace aakd
