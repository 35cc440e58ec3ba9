// The torque validator on hand-built trajectories of the shipped humanoid: exact torques, envelope, back-EMF,
// battery droop, violation intervals, approximate vs exact torques, bad input, plots.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "models/error.hpp"
#include "tests/validate/validate_fixtures.hpp"
#include "validate/torque_validation.hpp"
#include "validate/validation_plots.hpp"

namespace aakd {
namespace {

using test::kHumanoidUrdf;

/// Torques below are sums of a few hundred products of O(100) numbers: 1e-9 N·m is far above rounding.
constexpr double kTorqueTol_Nm = 1e-9;

class TorqueValidationTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = new Model(load_model(kHumanoidUrdf));
    actuators_ = new JointActuatorModel(load_actuator_file(default_actuator_file(kHumanoidUrdf)));
  }
  static void TearDownTestSuite() {
    delete model_;
    delete actuators_;
  }
  static size_t act(const std::string& joint) { return actuators_->index_of(joint); }
  static int jnt(const std::string& joint) { return model_->joint_index(joint); }
  static const Model& model() { return *model_; }
  static const JointActuatorModel& actuators() { return *actuators_; }

 private:
  static inline Model* model_ = nullptr;
  static inline JointActuatorModel* actuators_ = nullptr;
};

TEST_F(TorqueValidationTest, StandingStillIsGravityCompensationAndPasses) {
  const Trajectory traj = test::standing_plan(model(), 8);
  const TorqueValidation r = validate_torques(model(), actuators(), traj);
  ASSERT_EQ(r.exact_tau.rows(), 8);
  // Independent of rnea: g(q) from nonlinear_effects at v = 0, and Σ Jᵀf from frame Jacobians' linear rows.
  Data<double> data(model());
  const VecXd q = traj.q.row(0).transpose();
  const VecXd g = nonlinear_effects(model(), data, q, VecXd(VecXd::Zero(model().nv)));
  forward_kinematics(model(), data, q);
  VecXd jtf = VecXd::Zero(model().nv);
  Mat6X<double> J6(6, model().nv);
  for (int i = 0; i < traj.n_contacts(); ++i) {
    const ContactPoint& c = model().contacts[model().contact_index(traj.metadata.contact_names[i])];
    frame_jacobian(model(), data, c.body, c.p_B, J6);
    jtf += J6.bottomRows<3>().transpose() * traj.contact_f_W.row(0).segment<3>(3 * i).transpose();
  }
  const VecXd expected = g.tail(model().n_joints) - jtf.tail(model().n_joints);
  for (int k = 0; k < 8; ++k) {
    EXPECT_LT((r.exact_tau.row(k).transpose() - expected).cwiseAbs().maxCoeff(), kTorqueTol_Nm);
  }
  // The knees carry the weight: a standing humanoid of ~21 kg with bent knees needs several N·m there.
  EXPECT_GT(std::abs(r.exact_tau(0, jnt("left_knee"))), 1.0);
  // The forces were solved for a still base: the base needs no wrench, and the contact points match the model's.
  EXPECT_LT(r.max_base_residual_force_N, 1e-9);
  EXPECT_LT(r.max_base_residual_moment_Nm, 1e-9);
  EXPECT_LT(r.max_contact_position_error_m, 1e-12);
  // No motion, no power: the bus sits at the open-circuit voltage.
  EXPECT_DOUBLE_EQ(r.min_voltage_V, actuators().battery().open_circuit_voltage_V);
  EXPECT_TRUE(r.ok());
  for (const JointValidation& j : r.joints) EXPECT_GT(j.worst_margin_Nm, 0) << j.joint;
}

TEST_F(TorqueValidationTest, FreeFallNeedsNoJointTorque) {
  // Every body accelerating with gravity, at rest, no contact forces: the joints carry nothing (eq. joint-torque
  // with H q̈ = −τ_G), and the approximation −S Σ Jᵀf is zero too.
  Trajectory traj = test::standing_plan(model(), 3);
  traj.contact_f_W.setZero();
  traj.contact_active.setZero();
  const Mat3d R_WB = Eigen::Quaterniond(traj.q(0, 3), traj.q(0, 4), traj.q(0, 5), traj.q(0, 6)).toRotationMatrix();
  for (int k = 0; k < 3; ++k) traj.vdot.row(k).segment<3>(3) = (R_WB.transpose() * model().gravity).transpose();
  const TorqueValidation r = validate_torques(model(), actuators(), traj);
  EXPECT_LT(r.exact_tau.cwiseAbs().maxCoeff(), kTorqueTol_Nm);
  EXPECT_LT(r.approx_tau.cwiseAbs().maxCoeff(), kTorqueTol_Nm);
  EXPECT_LT(r.max_base_residual_force_N, 1e-9);
  EXPECT_TRUE(r.ok());
}

TEST_F(TorqueValidationTest, ApproximationIsExactWithoutGravityAndAcceleration) {
  // The paper's approximation drops H q̈ + C q̇ + τ_G; at rest without gravity it is the exact torque.
  Model no_gravity = model();
  no_gravity.gravity.setZero();
  Trajectory traj = test::standing_plan(model(), 4);
  traj.contact_f_W *= 3;  // any forces: without gravity they need not balance anything at the joints
  const TorqueValidation r = validate_torques(no_gravity, actuators(), traj);
  EXPECT_LT((r.exact_tau - r.approx_tau).cwiseAbs().maxCoeff(), kTorqueTol_Nm);
  EXPECT_GT(r.approx_tau.cwiseAbs().maxCoeff(), 1.0);
  // With gravity the difference is exactly the joints' gravity torques g_j(q).
  const TorqueValidation rg = validate_torques(model(), actuators(), traj);
  Data<double> data(model());
  const VecXd q = traj.q.row(0).transpose(), zero = VecXd::Zero(model().nv);
  const VecXd g = nonlinear_effects(model(), data, q, zero);
  EXPECT_LT((rg.exact_tau.row(0) - rg.approx_tau.row(0) - g.tail(model().n_joints).transpose()).cwiseAbs().maxCoeff(),
            kTorqueTol_Nm);
  for (const JointValidation& j : rg.joints) {
    EXPECT_NEAR(j.max_approximation_error_Nm, std::abs(g[Model::v_index(jnt(j.joint))]), kTorqueTol_Nm) << j.joint;
  }
}

TEST_F(TorqueValidationTest, TorqueBeyondTheU10LimitIsAViolationIntervalAtItsTime) {
  Trajectory traj = test::standing_plan(model(), 20, TrajectoryKind::Log);
  const std::string joint = "left_hip_abad";
  ASSERT_EQ(actuators().module(act(joint)).name, "U10");
  const double v0 = actuators().battery().open_circuit_voltage_V;
  const double stall = actuators().torque_limits(act(joint), 0, v0).max;
  // Samples 6..9 demand 2 N·m beyond the stall limit (beyond the 0.5 N·m / 1 % tolerance), sample 7 3 N·m.
  for (int k = 6; k <= 9; ++k) traj.tau(k, jnt(joint)) = stall + 2;
  traj.tau(7, jnt(joint)) = stall + 3;
  // Sample 14: beyond, but inside the tolerance (0.3 N·m < max(0.5, 1 %)): not a violation.
  traj.tau(14, jnt(joint)) = stall + 0.3;
  const TorqueValidation r = validate_torques(model(), actuators(), traj);
  EXPECT_FALSE(r.ok());
  const JointValidation& jv = r.joints[jnt(joint)];
  ASSERT_EQ(jv.violations.size(), 1u);
  const ViolationInterval& iv = jv.violations[0];
  EXPECT_EQ(iv.first_sample, 6);
  EXPECT_EQ(iv.last_sample, 9);
  EXPECT_DOUBLE_EQ(iv.start_s, 6 * test::kFixtureDt_s);
  EXPECT_DOUBLE_EQ(iv.end_s, 9 * test::kFixtureDt_s);
  EXPECT_EQ(iv.worst_sample, 7);
  EXPECT_NEAR(iv.worst_excess_Nm, 3, 1e-12);
  EXPECT_NEAR(jv.worst_margin_Nm, -3, 1e-12);
  EXPECT_EQ(jv.worst_sample, 7);
  EXPECT_DOUBLE_EQ(jv.worst_limit_Nm, stall);
  EXPECT_EQ(r.violation_count(), 1);
  // A log is judged on its own torques; the inverse-dynamics ones are there for comparison.
  EXPECT_EQ(r.verdict_tau(7, jnt(joint)), stall + 3);
  EXPECT_EQ(r.exact_tau.rows(), 20);
}

TEST_F(TorqueValidationTest, BackEmfLimitsTorqueAtSpeed) {
  Trajectory traj = test::standing_plan(model(), 2, TrajectoryKind::Log);
  const std::string joint = "right_shoulder_abad";  // U10, no belt
  const double v0 = actuators().battery().open_circuit_voltage_V;
  const double stall = actuators().torque_limits(act(joint), 0, v0).max;
  const double fast = 0.8 * actuators().no_load_speed(act(joint), v0);
  const double at_speed = actuators().torque_limits(act(joint), fast, v0).max;
  ASSERT_LT(at_speed, 0.5 * stall);  // the voltage limit, not the current limit, binds there
  // The same torque, half the stall torque: fine at rest (sample 0), beyond the limit at speed (sample 1).
  traj.tau.setZero();
  traj.tau(0, jnt(joint)) = traj.tau(1, jnt(joint)) = 0.5 * stall;
  traj.v(1, Model::v_index(jnt(joint))) = fast;
  TorqueValidationOptions options;
  options.battery_droop = false;  // isolate the back-EMF: both samples at 60 V
  const TorqueValidation r = validate_torques(model(), actuators(), traj, options);
  const JointValidation& jv = r.joints[jnt(joint)];
  ASSERT_EQ(jv.violations.size(), 1u);
  EXPECT_EQ(jv.violations[0].first_sample, 1);
  EXPECT_EQ(jv.violations[0].last_sample, 1);
  EXPECT_NEAR(r.tau_max(1, jnt(joint)), at_speed, 1e-12);
  EXPECT_DOUBLE_EQ(jv.worst_speed_rad_s, fast);
  EXPECT_GT(r.margin(0, jnt(joint)), 0);
}

TEST_F(TorqueValidationTest, BatteryDroopLowersTheLimitUnderHighPower) {
  Trajectory traj = test::standing_plan(model(), 1, TrajectoryKind::Log);
  const double v0 = actuators().battery().open_circuit_voltage_V;
  // Every leg joint motoring hard at 40 % of its no-load speed and 80 % of its limit there: kilowatts.
  traj.tau.setZero();
  for (const std::string side : {"left", "right"}) {
    for (const char* name : {"_hip_yaw", "_hip_abad", "_hip_pitch", "_knee", "_ankle"}) {
      const int j = jnt(side + name);
      const double w = 0.4 * actuators().no_load_speed(act(side + name), v0);
      traj.v(0, Model::v_index(j)) = w;
      traj.tau(0, j) = 0.8 * actuators().torque_limits(act(side + name), w, v0).max;
    }
  }
  TorqueValidationOptions no_droop;
  no_droop.battery_droop = false;
  const TorqueValidation flat = validate_torques(model(), actuators(), traj, no_droop);
  const TorqueValidation r = validate_torques(model(), actuators(), traj);
  // The voltage follows the battery model from the bus power, computed here from the formula itself.
  std::vector<double> qd(actuators().size(), 0), tau(actuators().size(), 0);
  for (int j = 0; j < model().n_joints; ++j) {
    qd[act(model().joint_names[j])] = traj.v(0, Model::v_index(j));
    tau[act(model().joint_names[j])] = traj.tau(0, j);
  }
  const double P = bus_power(qd, tau, kDefaultMotorEfficiency);
  const double R = actuators().battery().internal_resistance_ohm;
  EXPECT_GT(P, 1000);
  EXPECT_NEAR(r.bus_power_W[0], P, 1e-9);
  EXPECT_NEAR(r.bus_voltage_V[0], 0.5 * (v0 + std::sqrt(v0 * v0 - 4 * P * R)), 1e-9);
  EXPECT_LT(r.bus_voltage_V[0], v0 - 1);
  // The lower voltage lowers every moving joint's upper limit.
  const int knee = jnt("left_knee");
  EXPECT_LT(r.tau_max(0, knee), flat.tau_max(0, knee));
  EXPECT_NEAR(r.tau_max(0, knee), actuators().torque_limits(act("left_knee"), traj.v(0, Model::v_index(knee)),
                                                            r.bus_voltage_V[0]).max, 1e-12);
  EXPECT_EQ(r.min_voltage_V, r.bus_voltage_V[0]);
  EXPECT_EQ(r.joints[knee].worst_voltage_V, r.bus_voltage_V[0]);
}

TEST_F(TorqueValidationTest, UnattainablePowerIsAViolation) {
  Trajectory traj = test::standing_plan(model(), 1, TrajectoryKind::Log);
  // 9 kW is the 60 V / 0.1 Ω battery's maximum-power point; ask for more through one joint.
  traj.tau.setZero();
  traj.tau(0, jnt("left_knee")) = 1000;
  traj.v(0, Model::v_index(jnt("left_knee"))) = 20;
  const TorqueValidation r = validate_torques(model(), actuators(), traj);
  ASSERT_EQ(r.unattainable_power_samples.size(), 1u);
  EXPECT_FALSE(r.ok());
}

TEST_F(TorqueValidationTest, NonFiniteLogSamplesAreNotJudged) {
  Trajectory traj = test::standing_plan(model(), 3, TrajectoryKind::Log);
  traj.tau.setZero();
  traj.tau(1, 0) = std::nan("");
  const TorqueValidation r = validate_torques(model(), actuators(), traj);
  ASSERT_EQ(r.unjudged_samples.size(), 1u);
  EXPECT_EQ(r.unjudged_samples[0], 1);
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(std::isfinite(r.joints[0].worst_margin_Nm));
  EXPECT_FALSE(r.notes.empty());
}

TEST_F(TorqueValidationTest, APlanWithoutContactForcesOrAccelerationsIsBadInput) {
  ChannelSet ch;
  ch.v = ch.vdot = true;
  Trajectory traj = make_trajectory(metadata_for(model(), TrajectoryKind::Plan), 3, ch);
  for (int k = 0; k < 3; ++k) traj.time[k] = k;
  try {
    validate_torques(model(), actuators(), traj, {}, "walk.csv");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("walk.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("contact forces"), std::string::npos) << e.what();
  }
  ch.vdot = false;
  ch.contact_f_W = true;
  traj = make_trajectory(metadata_for(model(), TrajectoryKind::Plan), 3, ch);
  for (int k = 0; k < 3; ++k) traj.time[k] = k;
  EXPECT_THROW(validate_torques(model(), actuators(), traj), InputError);
  // A log without accelerations is judged on its torques, with a note instead of the inverse dynamics.
  ChannelSet log_ch;
  log_ch.v = log_ch.tau = true;
  traj = make_trajectory(metadata_for(model(), TrajectoryKind::Log), 3, log_ch);
  for (int k = 0; k < 3; ++k) traj.time[k] = k;
  const TorqueValidation r = validate_torques(model(), actuators(), traj);
  EXPECT_EQ(r.exact_tau.rows(), 0);
  EXPECT_TRUE(std::isnan(r.joints[0].max_approximation_error_Nm));
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_NE(r.notes[0].find("accelerations"), std::string::npos);
}

/// A plan swinging both knees at `rate_rad_s` amplitude 0.3 rad, sampled every dt over 0.2 s: the base still on its
/// standing forces, v̇ by the planner's backward differences.
Trajectory swinging_knees(const Model& model, double dt, double rate_rad_s) {
  const int N = static_cast<int>(std::lround(0.2 / dt)) + 1;
  Trajectory traj = test::standing_plan(model, N);
  const double amplitude_rad = 0.3;
  for (int k = 0; k < N; ++k) {
    const double t = k * dt;
    traj.time[k] = t;
    for (const char* knee : {"left_knee", "right_knee"}) {
      const int j = model.joint_index(knee);
      traj.q(k, Model::q_index(j)) += amplitude_rad * std::sin(rate_rad_s * t);
      traj.v(k, Model::v_index(j)) = amplitude_rad * rate_rad_s * std::cos(rate_rad_s * t);
    }
  }
  for (int k = 1; k < N; ++k) traj.vdot.row(k) = (traj.v.row(k) - traj.v.row(k - 1)) / dt;
  traj.vdot.row(0) = traj.vdot.row(1);
  return traj;
}

TEST_F(TorqueValidationTest, DiscretizationGapShrinksWithTheSampleSpacingAndIsNotedWhereItDecides) {
  // Standing still, the knot and midpoint evaluations are the same torques.
  const TorqueValidation still = validate_torques(model(), actuators(), test::standing_plan(model(), 5));
  EXPECT_LT(still.max_discretization_gap_Nm, kTorqueTol_Nm);
  // A fast knee swing (40 rad/s, 12 rad/s peak rate: a flip's) at the planner's 25 ms is not resolved (gap 7.9 N·m);
  // at a quarter of the spacing the gap falls about fourfold (1.8 N·m; first order: the midpoint sits half a sample
  // earlier).
  const double rate_rad_s = 40;
  const TorqueValidation coarse = validate_torques(model(), actuators(), swinging_knees(model(), 0.025, rate_rad_s));
  const TorqueValidation fine = validate_torques(model(), actuators(), swinging_knees(model(), 0.00625, rate_rad_s));
  EXPECT_GT(coarse.max_discretization_gap_Nm, kDiscretizationNote_Nm);
  EXPECT_GT(coarse.max_discretization_gap_Nm, 3 * fine.max_discretization_gap_Nm);
  EXPECT_LT(fine.max_discretization_gap_Nm, coarse.max_discretization_gap_Nm / 3);
  // On a leg: the knees swing, the hips and ankles carry them.
  const std::string joint = model().joint_names[coarse.discretization_gap_joint];
  EXPECT_TRUE(joint.find("hip") != std::string::npos || joint.find("knee") != std::string::npos ||
              joint.find("ankle") != std::string::npos)
      << joint;
  const auto noted = [](const TorqueValidation& r) {
    return std::any_of(r.notes.begin(), r.notes.end(),
                       [](const std::string& n) { return n.find("do not resolve the motion") != std::string::npos; });
  };
  EXPECT_TRUE(noted(coarse));
  EXPECT_EQ(noted(fine), fine.max_discretization_gap_Nm > kDiscretizationNote_Nm);
  // Logs are judged on their measured torques: no gap.
  EXPECT_TRUE(std::isnan(validate_torques(model(), actuators(), test::standing_plan(model(), 5, TrajectoryKind::Log))
                             .max_discretization_gap_Nm));
}

TEST_F(TorqueValidationTest, PlotShowsLimitsEnvelopesAndViolations) {
  Trajectory traj = test::standing_plan(model(), 10, TrajectoryKind::Log);
  const int j = jnt("left_hip_abad");
  traj.tau(5, j) = actuators().torque_limits(act("left_hip_abad"), 0, 60).max + 5;
  traj.metadata.phase_names = {"standing", "flight"};
  traj.phase.tail(4).setConstant(1);
  const TorqueValidation r = validate_torques(model(), actuators(), traj);
  const std::string svg = joint_validation_svg(actuators(), traj, r, j);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("left_hip_abad: torque against the envelope"), std::string::npos);
  EXPECT_NE(svg.find("torque-speed plane"), std::string::npos);
  EXPECT_NE(svg.find("envelope at 60.0 V"), std::string::npos);
  EXPECT_NE(svg.find("violation"), std::string::npos);
  EXPECT_NE(svg.find("flight (0.150 s)"), std::string::npos);
  const std::string clean = joint_validation_svg(actuators(), traj, r, jnt("right_knee"));
  EXPECT_EQ(clean.find(">violation<"), std::string::npos);
}

}  // namespace
}  // namespace aakd
