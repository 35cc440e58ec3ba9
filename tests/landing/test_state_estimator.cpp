// The state estimator on simulated data: the humanoid is dropped 5 cm onto the floor and held upright by joint PD while
// the estimator, fed by noisy simulated sensors, starts from a wrong height and velocity. It must converge to the
// simulator's true base position and velocity.
#include <gtest/gtest.h>

#include "executor/landing/phase_machine.hpp"
#include "executor/landing/state_estimator.hpp"
#include "executor/sim/sensors.hpp"
#include "executor/sim/simulator.hpp"
#include "landing_test_models.hpp"

namespace aakd {
namespace {

using testing::crouched_configuration;
using testing::landing_humanoid;
using testing::landing_humanoid_actuators;

TEST(StateEstimator, ConvergesOnSimulatedDropAndStand) {
  const Model& model = landing_humanoid();
  SimConfig config;
  config.sensors.encoder_position.noise_std = 1e-4;   // rad
  config.sensors.encoder_velocity.noise_std = 0.02;   // rad/s
  config.sensors.imu_orientation.noise_std = 2e-3;    // rad
  config.sensors.imu_gyro.noise_std = 0.01;           // rad/s
  config.sensors.imu_accel.noise_std = 0.1;           // m/s²
  Simulator sim(model, landing_humanoid_actuators(), config);
  // Straight legs (a crouch under joint PD alone would topple): the neutral pose, soles 5 cm up.
  VecXd q0 = crouched_configuration(model, 0.05);
  q0.tail(model.n_joints).setZero();
  Data<double> data(model);
  forward_kinematics(model, data, q0);
  double lowest = 1e9;
  for (int c : model.foot_contacts()) {
    lowest = std::min(lowest, point_position(data, model.contacts[c].body, model.contacts[c].p_B).z());
  }
  q0[2] += 0.05 - lowest;
  sim.reset(q0, VecXd::Zero(model.nv));
  SensorModel sensors(model, config.sensors, config.time_step_s, 3);
  sensors.record(sim);

  std::vector<JointCommand> hold(model.n_joints);
  for (int j = 0; j < model.n_joints; ++j) hold[j] = {0, q0[Model::q_index(j)], 0, 200, 4};

  SensorReadings r;
  sensors.read(r);
  StateEstimator estimator(model);
  // Start 3 cm too low and moving: the filter must find the ground.
  estimator.reset(r, Vec3d(q0[0], q0[1], q0[2] - 0.03), Vec3d(0, 0, 0.3));
  ContactDebouncer debounce(static_cast<int>(model.foot_contacts().size()), 3);

  double worst_late_position = 0, worst_late_velocity = 0;
  const int steps = 1500;
  for (int k = 0; k < steps; ++k) {
    sim.step(hold);
    sensors.record(sim);
    sensors.read(r);
    estimator.update(r, debounce.update(r.foot_contact), config.time_step_s);
    if (k >= steps - 500) {  // the last 0.5 s, standing
      const Vec3d v_true = base_rotation<double>(sim.q()) * sim.v().segment<3>(3);
      worst_late_position = std::max(worst_late_position, (estimator.position_W() - sim.q().head<3>()).norm());
      worst_late_velocity = std::max(worst_late_velocity, (estimator.velocity_W() - v_true).norm());

    }
  }
  EXPECT_LT((sim.q().head<3>() - q0.head<3>()).head<2>().norm(), 0.05) << "the robot did not stand still";
  // Tolerances: the leg kinematics see the IMU's 2 mrad orientation noise through ~0.6 m legs (≈1 mm) and the
  // sole's few-mm rest penetration; 1 cm and 5 cm/s leave a margin over that but catch a filter that did not converge
  // from its 3 cm / 0.3 m/s start.
  EXPECT_LT(worst_late_position, 0.01);
  EXPECT_LT(worst_late_velocity, 0.05);
  // The estimate's configuration carries the IMU's orientation and the encoders' joints.
  EXPECT_LT((estimator.q().tail(model.n_joints) - sim.q().tail(model.n_joints)).cwiseAbs().maxCoeff(), 1e-3);
}

/// Readings of the robot standing still in the landing posture, every foot switch closed.
SensorReadings standing_readings(const Model& model) {
  SensorReadings r;
  r.q_joint = testing::landing_posture(model);
  r.qd_joint = VecXd::Zero(model.n_joints);
  r.imu.accel_B = -model.gravity;  // at rest, upright: +9.81 up
  r.foot_contact.assign(model.foot_contacts().size(), true);
  return r;
}

// At liftoff the debounce and the switches' latency keep a foot flagged for a few ticks after it has left the
// ground, while the legs retract at metres per second relative to the base. Those ticks must not set the velocity:
// here the base is still (the IMU says so) and the knees flex at 4 rad/s for 4 flagged ticks (the 3-tick debounce
// plus a tick of latency). Ungated, the no-slip rows drag the estimate to ~1.5 m/s within those ticks.
TEST(StateEstimator, LeavingFootStillFlaggedDoesNotSetTheVelocity) {
  const Model& model = landing_humanoid();
  const double dt = 0.002;
  SensorReadings r = standing_readings(model);
  const VecXd q = crouched_configuration(model, 0);
  StateEstimator estimator(model);
  estimator.reset(r, q.head<3>(), Vec3d::Zero());
  const std::vector<bool> all(model.foot_contacts().size(), true);
  for (int k = 0; k < 100; ++k) estimator.update(r, all, dt);  // 0.2 s standing: the velocity is pinned
  ASSERT_LT(estimator.velocity_W().norm(), 0.01);
  constexpr double kKneeFlexRate_radps = 4;
  constexpr int kFlaggedTicks = 4;
  for (const char* knee : {"right_knee", "left_knee"}) r.qd_joint[model.joint_index(knee)] = kKneeFlexRate_radps;
  const Vec3d p_before = estimator.position_W();
  for (int k = 0; k < kFlaggedTicks; ++k) {
    r.q_joint += r.qd_joint * dt;
    estimator.update(r, all, dt);
  }
  // 0.05 m/s: the no-slip measurement's own noise; the fault is 30× that.
  EXPECT_LT(estimator.velocity_W().norm(), 0.05);
  // Nor the position: a rejected point is freed at once, so its kinematics row does not drag the base with the foot.
  // Measured: 8e-8 m; 0.39 mm with the point still pinned for its first rejected tick.
  EXPECT_LT((estimator.position_W() - p_before).norm(), 1e-4);
  EXPECT_EQ(estimator.rejected_velocity_measurements(), kFlaggedTicks * static_cast<long long>(all.size()));
}

// The gate must not lock out a real correction: an estimate that starts 1 m/s off with a confident covariance is
// rejected at first, and accepted again after max_rejected_ticks, so that it converges.
TEST(StateEstimator, GatedEstimateStillRecoversFromADriftedVelocity) {
  const Model& model = landing_humanoid();
  const double dt = 0.002;
  const SensorReadings r = standing_readings(model);
  const VecXd q = crouched_configuration(model, 0);
  StateEstimatorSettings settings;
  settings.initial_velocity_std_mps = 0.05;  // confident, and 1 m/s wrong: 20 σ
  StateEstimator estimator(model, settings);
  estimator.reset(r, q.head<3>(), Vec3d(1, 0, 0));
  const std::vector<bool> all(model.foot_contacts().size(), true);
  for (int k = 0; k < 50; ++k) estimator.update(r, all, dt);  // 0.1 s
  EXPECT_GT(estimator.rejected_velocity_measurements(), 0);
  EXPECT_LT(estimator.velocity_W().norm(), 0.05);
}

}  // namespace
}  // namespace aakd
