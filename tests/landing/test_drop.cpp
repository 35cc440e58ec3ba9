// The first end-to-end milestone: the humanoid released 15 cm above the floor in the landing posture, falling at
// 0.5 m/s, is caught by the landing controller (estimator → phase machine → MPC + WBIC, sensors only) and stands
// 2 s after touchdown by the landing criteria.
#include <gtest/gtest.h>

#include <iostream>

#include "executor/landing/sim_execution.hpp"
#include "executor/sim/sensors.hpp"
#include "executor/sim/simulator.hpp"
#include "landing_test_models.hpp"

namespace aakd {
namespace {

using testing::crouched_configuration;
using testing::landing_humanoid;
using testing::landing_humanoid_actuators;
using testing::landing_posture;

ExecutionOutcome drop(double height_m, double speed_mps, const Vec3d& rotation, unsigned seed, bool noisy) {
  const Model& model = landing_humanoid();
  SimConfig config;
  if (noisy) {
    config.sensors.encoder_velocity.noise_std = 0.02;
    config.sensors.imu_orientation.noise_std = 2e-3;
    config.sensors.imu_gyro.noise_std = 0.01;
    config.sensors.imu_accel.noise_std = 0.1;
  }
  Simulator sim(model, landing_humanoid_actuators(), config);
  VecXd q0 = crouched_configuration(model, height_m);
  q0.segment<4>(3) = rotation_to_quaternion(so3_exp<double>(rotation));
  q0[2] += 0.02;  // room for the tilt
  VecXd v0 = VecXd::Zero(model.nv);
  v0.segment<3>(3) = base_rotation<double>(q0).transpose() * Vec3d(0, 0, -speed_mps);
  sim.reset(q0, v0);
  SensorModel sensors(model, config.sensors, config.time_step_s, seed);
  LandingTarget target{landing_posture(model), 0, 0};
  LandingController controller(model, nullptr, target, q0.head<3>(), Vec3d(0, 0, -speed_mps));
  const ExecutionOutcome out = run_sim_execution(sim, sensors, controller, target, LandingCriteria{}, 1.0, nullptr);
  std::cout << "drop " << height_m << " m: " << out.reason << "; roll " << out.final_roll_rad << " pitch "
            << out.final_pitch_rad << " height " << out.base_height_m << " (nominal " << out.nominal_height_m
            << ") slide " << out.max_slide_m << " wbic failures " << out.events.wbic_failures << " mpc solves "
            << out.events.mpc_solves << "\n";
  return out;
}

TEST(LandingDrop, CatchesAFallAndStands) {
  const ExecutionOutcome out = drop(0.15, 0.5, Vec3d::Zero(), 1, false);
  EXPECT_TRUE(out.landed);
  EXPECT_TRUE(out.standing) << out.reason;
  EXPECT_EQ(out.events.wbic_failures, 0);
  EXPECT_EQ(out.events.mpc_failures, 0);
  // 10 Hz over 2 s plus the touchdown and contact-change re-solves.
  EXPECT_GE(out.events.mpc_solves, 20);
}

TEST(LandingDrop, CatchesAFallWithNoisySensors) {
  // Encoder, IMU orientation, gyro and accelerometer noise: the controllers see only the estimate.
  const ExecutionOutcome out = drop(0.12, 0.3, Vec3d::Zero(), 2, true);
  EXPECT_TRUE(out.standing) << out.reason;
}

}  // namespace
}  // namespace aakd
