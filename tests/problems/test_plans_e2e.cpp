// Every shipped motion converges with AAKD, and the plan satisfies the centroidal dynamics, kinematic agreement,
// contact and terminal constraints when re-evaluated with the dynamics library directly (not by Ipopt's word), and
// its exact inverse-dynamics torques pass the validator (the refinement converged).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "models/configuration.hpp"
#include "models/dynamics.hpp"
#include "models/urdf_loader.hpp"
#include "problems/kd_problem.hpp"
#include "validate/torque_validation.hpp"

namespace aakd {
namespace {

const std::filesystem::path kSource(AAKD_SOURCE_DIR);

// The NLP is solved to an absolute constraint violation of 1e-4 (m, m/s, N·m·s, m/s² per row): re-evaluated
// residuals may exceed that only by the rounding of the re-evaluation, so 1e-3 bounds them with a 10× margin.
constexpr double kResidualTol = 1e-3;
// The flight's base orientation against the one its joint motion produces with the momentum conserved (below): the
// backward-Euler knots (25 ms, 0.3–0.4 rad of rotation each on the flips) leave 4.4–5.4° at touchdown on the flips
// and at most 1.5° on the spin and the jumps; 10° is about twice the flips'. A plan off by more turns its base in a
// way its joints cannot make it turn.
constexpr double kFlightRotationTol_rad = 10 * std::numbers::pi / 180;
// Integration substeps per knot interval for that check (0.5 ms at 25 ms knots: converged to 0.1°).
constexpr int kFlightSubsteps = 50;

class ShippedMotion : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedMotion, AakdPlanSatisfiesItsConstraintsIndependently) {
  const MotionSpec spec = load_motion_spec(kSource / "problems/motions" / (GetParam() + ".yaml"));
  const std::filesystem::path actuator_file = default_actuator_file(spec.robot);
  const Model model = load_model(spec.robot, actuator_file);
  const ActuatorSet actuators = load_actuator_file(actuator_file);
  const PlanResult plan = plan_motion(model, spec, actuators);
  ASSERT_TRUE(plan.solve.succeeded()) << plan.solve.summary();
  std::cout << GetParam() << ": " << plan.solve.summary() << "; " << plan.refinement_rounds
            << " refinement rounds, torque model within " << plan.torque_model_error_Nm << " N·m\n";
  EXPECT_LE(plan.torque_model_error_Nm, spec.solver.torque_model_tolerance_Nm);
  const TorqueValidation verdict = validate_torques(model, JointActuatorModel(actuators), plan.trajectory);
  EXPECT_TRUE(verdict.ok()) << verdict.violation_count() << " torque violations";
  const JointValidation& tightest = verdict.worst_joint();
  std::cout << GetParam() << ": validate " << (verdict.ok() ? "PASS" : "FAIL") << ", smallest margin "
            << tightest.worst_margin_Nm << " N·m (" << tightest.joint << " at t = " << tightest.worst_time_s << " s)\n";

  const Trajectory& t = plan.trajectory;
  Data<double> data(model);
  const double mass = model.total_mass();
  const int nc = t.n_contacts();
  for (int k = 0; k < t.samples(); ++k) {
    const VecXd q = t.q.row(k).transpose();
    const VecXd v = t.v.row(k).transpose();
    centroidal_dynamics(model, data, q, v);
    // Kinematic agreement: r = CoM(q), h = A_CAM(q) v, c_i = FK_i(q).
    EXPECT_LT((data.com - t.com_p_W.row(k).transpose()).norm(), kResidualTol) << "knot " << k;
    EXPECT_LT((data.h_G.head<3>() - t.h_G.row(k).head<3>().transpose()).norm(), kResidualTol) << "knot " << k;
    forward_kinematics(model, data, q);
    Vec3d force = Vec3d::Zero(), moment = Vec3d::Zero();
    for (int i = 0; i < nc; ++i) {
      const ContactPoint& c = model.contacts[model.contact_index(t.metadata.contact_names[i])];
      const Vec3d p = t.contact_p_W.row(k).segment<3>(3 * i).transpose();
      const Vec3d f = t.contact_f_W.row(k).segment<3>(3 * i).transpose();
      EXPECT_LT((point_position(data, c.body, c.p_B) - p).norm(), kResidualTol) << c.name << " knot " << k;
      if (t.contact_active(k, i)) {
        EXPECT_NEAR(p.z(), spec.terrain.height_at(p.x(), p.y()), kResidualTol) << c.name << " knot " << k;
        EXPECT_GE(f.z(), -kResidualTol);
        EXPECT_LE(std::hypot(f.x(), f.y()), spec.terrain.friction * f.z() + kResidualTol) << c.name << " " << k;
      } else {
        EXPECT_LT(f.norm(), kResidualTol);
        EXPECT_GE(p.z(), spec.terrain.height_at(p.x(), p.y()) - kResidualTol);
      }
      force += f;
      moment += (p - t.com_p_W.row(k).transpose()).cross(f);
    }
    // Centroidal dynamics: m r̈ = Σ f + m g and ḣ = Σ (c − r) × f.
    const Vec3d com_acc = t.hdot_G.row(k).tail<3>().transpose() / mass;
    EXPECT_LT((mass * com_acc - force - mass * model.gravity).norm() / mass, kResidualTol) << "knot " << k;
    EXPECT_LT((t.hdot_G.row(k).head<3>().transpose() - moment).norm(), kResidualTol) << "knot " << k;
  }
  // Terminal set: the net rotation about the spec's axis.
  const VecXd q0 = t.q.row(0).transpose(), q1 = t.q.row(t.samples() - 1).transpose();
  const Mat3d R_target = so3_exp<double>(Vec3d(spec.rotation_axis_W * spec.rotation_angle)) * base_rotation<double>(q0);
  const Vec3d err = so3_log<double>(Mat3d(R_target.transpose() * base_rotation<double>(q1)));
  EXPECT_LT(err.norm(), std::sqrt(3.0) * spec.orientation_tolerance + kResidualTol);
  // The base really turned through the angle (not a rotation equal to it modulo 2π): the twist of R_k R_0ᵀ about
  // the axis, unwrapped from knot to knot. (Summing the increments projected on the axis under-counts by the
  // off-axis part of the rotation: 0.22–0.26 rad on front flips that roll and yaw in flight.)
  const Vec3d axis = spec.rotation_axis_W.normalized();
  double turned = 0, twist_before = 0;
  for (int k = 1; k < t.samples(); ++k) {
    const Eigen::Quaterniond rel(Mat3d(base_rotation<double>(VecXd(t.q.row(k).transpose())) *
                                       base_rotation<double>(q0).transpose()));
    const double twist = 2 * std::atan2(rel.vec().dot(axis), rel.w());
    turned += std::remainder(twist - twist_before, 2 * std::numbers::pi);  // the step, wrapped into [−π, π]
    twist_before = twist;
  }
  EXPECT_NEAR(turned, spec.rotation_angle, std::sqrt(3.0) * spec.orientation_tolerance + kResidualTol);

  // In flight nothing but the joints turns the base: moving them as the plan does (each interval at its backward-Euler
  // rate (q_k − q_{k−1})/dt), with h_G conserved from the liftoff knot (gravity on its linear part), the base must end
  // where the plan's does. This is what a run that tracks the plan's joints gets.
  int liftoff = 0;
  for (int k = 0; k < t.samples(); ++k) {
    for (int i = 0; i < nc; ++i) liftoff = t.contact_active(k, i) ? k : liftoff;
  }
  ASSERT_LT(liftoff, t.samples() - 1) << "no flight";
  const int n = model.n_joints;
  VecXd q = t.q.row(liftoff).transpose();
  centroidal_dynamics(model, data, q, VecXd(t.v.row(liftoff).transpose()));
  Vec6d h = data.h_G;
  VecXd v(model.nv);
  for (int k = liftoff + 1; k < t.samples(); ++k) {
    const double dt = (t.time[k] - t.time[k - 1]) / kFlightSubsteps;
    v.tail(n) = (t.q.row(k).tail(n) - t.q.row(k - 1).tail(n)).transpose() / (t.time[k] - t.time[k - 1]);
    for (int s = 0; s < kFlightSubsteps; ++s) {
      centroidal_momentum_matrix(model, data, q);
      v.head<6>() = data.A_G.leftCols<6>().partialPivLu().solve(Vec6d(h - data.A_G.rightCols(n) * v.tail(n)));
      q = integrate<double>(model, q, VecXd(v * dt));
      h.tail<3>() += mass * model.gravity * dt;
    }
    q.tail(n) = t.q.row(k).tail(n).transpose();  // the same joints as the plan's at the knot (rounding only)
  }
  const Mat3d R_plan_end = base_rotation<double>(q1);
  const double rotation_error = so3_log<double>(Mat3d(R_plan_end.transpose() * base_rotation<double>(q))).norm();
  std::cout << GetParam() << ": the flight's joint motion turns the base to within " << rotation_error * 180 / std::numbers::pi
            << "° of the plan's touchdown orientation\n";
  EXPECT_LT(rotation_error, kFlightRotationTol_rad);
}

// Every shipped motion (a motion joins once its convergence has been verified with this formulation, issue 4).
INSTANTIATE_TEST_SUITE_P(Motions, ShippedMotion,
                         ::testing::Values("spin180", "forward_jump", "lateral_jump", "frontflip", "backflip"));

}  // namespace
}  // namespace aakd
