// Physics of the simulator core: contact at rest, Coulomb friction on an incline, free-flight conservation,
// actuator saturation and battery droop in the loop.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "executor/sim/simulator.hpp"
#include "sim_test_models.hpp"

namespace aakd {
namespace {

using testing::block_model;
using testing::humanoid;
using testing::humanoid_actuators;

constexpr double kGravity = 9.81;

/// Config with every actuator effect off (a passive mechanism), for tests of the mechanics alone.
SimConfig passive_config() {
  SimConfig c;
  c.actuators.torque_speed_limits = false;
  c.actuators.battery_droop = false;
  c.actuators.joint_friction = false;
  c.actuators.position_limits = false;
  return c;
}

VecXd block_at(double z) {
  VecXd q = VecXd::Zero(7);
  q[2] = z;
  q[3] = 1;
  return q;
}

TEST(Simulator, DroppedBlockComesToRestWithoutSinking) {
  const Vec3d size(0.2, 0.3, 0.1);
  const Model model = block_model(2.0, size);
  Simulator sim(model, ActuatorSet{}, passive_config());
  // Dropped from 0.3 m with a tilt, so it lands on a corner and rocks before it settles.
  VecXd q = block_at(0.3);
  q.segment<4>(3) = Eigen::Vector4d(std::cos(0.15), std::sin(0.15), 0, 0);
  sim.reset(q, VecXd::Zero(6));
  double max_penetration_at_rest = 0;
  const int steps = 2000;  // 2 s at 1 kHz
  for (int k = 0; k < steps; ++k) {
    sim.step({});
    if (k >= steps / 2) max_penetration_at_rest = std::max(max_penetration_at_rest, sim.report().max_penetration_m);
  }
  // The bound: resting penetration under 1 mm. The stabilisation holds it at the 0.1 mm slop.
  EXPECT_LT(max_penetration_at_rest, 1e-3);
  EXPECT_LE(max_penetration_at_rest, sim.config().contact.slop_m + 1e-6);
  // At rest: flat on its largest face, centre at half height (within the slop), speed ~ 0.
  EXPECT_NEAR(sim.q()[2], 0.5 * size.z(), 2e-4);
  EXPECT_LT(sim.v().norm(), 1e-3);
  // The ground carries the weight: normal forces add up to m g.
  double total_normal = 0;
  for (double f : sim.report().contact_normal_force_N) total_normal += f;
  EXPECT_NEAR(total_normal, 2.0 * kGravity, 1e-3 * 2.0 * kGravity);
}

/// Block resting flat on the floor while gravity is tilted by `theta` about the world y axis: the same physics as an
/// incline of angle theta, with the floor (and its normal) kept horizontal.
struct InclineRun {
  double displacement = 0;   ///< along the downhill direction after 1 s (m)
  double acceleration = 0;   ///< mean downhill acceleration over the last 0.5 s (m/s²)
};

InclineRun slide_on_incline(double theta, double mu) {
  Model model = block_model(1.5, Vec3d(0.2, 0.2, 0.1));
  model.gravity = Vec3d(kGravity * std::sin(theta), 0, -kGravity * std::cos(theta));
  SimConfig config = passive_config();
  config.terrain.friction = mu;
  Simulator sim(model, ActuatorSet{}, config);
  sim.reset(block_at(0.05), VecXd::Zero(6));
  double v_half = 0;
  for (int k = 0; k < 1000; ++k) {
    sim.step({});
    if (k == 499) v_half = sim.v()[3];
  }
  return {sim.q()[0], (sim.v()[3] - v_half) / 0.5};
}

TEST(Simulator, BlockOnInclineSticksBelowTheFrictionAngle) {
  const double mu = 0.5;
  const InclineRun run = slide_on_incline(std::atan(0.8 * mu), mu);  // tan θ = 0.4 < μ
  // Sticking: the true Coulomb cone holds the block; any creep would come from an unconverged PGS (1e-7 N·s
  // tolerance ≈ 1e-7 m/s of slip per step).
  EXPECT_LT(std::abs(run.displacement), 1e-5);
}

TEST(Simulator, BlockOnInclineSlidesWithCoulombAcceleration) {
  const double mu = 0.5;
  for (double tan_theta : {0.7, 1.0}) {
    const double theta = std::atan(tan_theta);
    const InclineRun run = slide_on_incline(theta, mu);
    const double expected = kGravity * (std::sin(theta) - mu * std::cos(theta));
    // Semi-implicit Euler integrates a constant acceleration exactly in velocity; what remains is the PGS tolerance.
    EXPECT_NEAR(run.acceleration, expected, 1e-3 * expected) << "tan(theta) = " << tan_theta;
    EXPECT_GT(run.displacement, 0.4 * expected * 0.5);  // it really moved downhill (≈ a t²/2 after the start)
  }
}

/// Free flight without gravity: kinetic energy and centroidal momentum must be conserved.
struct FreeFlightDrift {
  double energy_relative = 0;          ///< max |E(t) − E(0)| / E(0) over the run
  double linear_momentum_relative = 0; ///< max |p(t) − p(0)| / |p(0)|
  double angular_momentum_relative = 0;
};

FreeFlightDrift free_flight(double dt, double duration) {
  Model model = humanoid();
  model.gravity.setZero();
  SimConfig config = passive_config();
  config.time_step_s = dt;
  config.terrain.ground_height = -1e3;  // nothing to touch
  Simulator sim(model, humanoid_actuators(), config);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  VecXd q = neutral_configuration(model);
  VecXd v(model.nv);
  for (int i = 0; i < model.nv; ++i) v[i] = (i < 3 ? 2.0 : (i < 6 ? 0.5 : 3.0)) * u(rng);
  sim.reset(q, v);
  Data<double> data(model);
  centroidal_dynamics(model, data, sim.q(), sim.v());
  const Vec6d h0 = data.h_G;
  const double e0 = sim.kinetic_energy();
  FreeFlightDrift drift;
  const std::vector<JointCommand> idle(model.n_joints);
  const int steps = static_cast<int>(std::lround(duration / dt));
  for (int k = 0; k < steps; ++k) {
    sim.step(idle);
    centroidal_dynamics(model, data, sim.q(), sim.v());
    drift.energy_relative = std::max(drift.energy_relative, std::abs(sim.kinetic_energy() - e0) / e0);
    drift.angular_momentum_relative =
        std::max(drift.angular_momentum_relative, (data.h_G.head<3>() - h0.head<3>()).norm() / h0.head<3>().norm());
    drift.linear_momentum_relative =
        std::max(drift.linear_momentum_relative, (data.h_G.tail<3>() - h0.tail<3>()).norm() / h0.tail<3>().norm());
  }
  return drift;
}

TEST(Simulator, FreeFlightConservesEnergyAndMomentum) {
  const FreeFlightDrift coarse = free_flight(1e-3, 1.0);
  const FreeFlightDrift fine = free_flight(2.5e-4, 1.0);
  std::cout << "free flight 1 s, dt 1 ms:    energy " << coarse.energy_relative << ", linear momentum "
            << coarse.linear_momentum_relative << ", angular momentum " << coarse.angular_momentum_relative << "\n"
            << "free flight 1 s, dt 0.25 ms: energy " << fine.energy_relative << ", linear momentum "
            << fine.linear_momentum_relative << ", angular momentum " << fine.angular_momentum_relative << "\n";
  // Measured (docs/simulator.md), 1 s of tumbling with joints at up to 3 rad/s: 1 ms gives energy 5.8e-3, linear
  // momentum 3.2e-3, angular momentum 5.0e-3; 0.25 ms gives 1.4e-3, 7.8e-4, 1.3e-3. Bounds at about 1.7× that.
  EXPECT_LT(coarse.energy_relative, 1e-2);
  EXPECT_LT(coarse.linear_momentum_relative, 6e-3);
  EXPECT_LT(coarse.angular_momentum_relative, 1e-2);
  EXPECT_LT(fine.energy_relative, 2.5e-3);
  EXPECT_LT(fine.linear_momentum_relative, 1.5e-3);
  EXPECT_LT(fine.angular_momentum_relative, 2.5e-3);
  // Semi-implicit Euler is first order: a 4× smaller step must shrink every drift by about 4× (at least 3×).
  EXPECT_GT(coarse.energy_relative / fine.energy_relative, 3.0);
  EXPECT_GT(coarse.angular_momentum_relative / fine.angular_momentum_relative, 3.0);
}

/// Every joint driven as hard as it goes (τ_ff far beyond any limit) in free flight, droop on or off.
struct HardDrive {
  std::vector<StepReport> reports;
  std::vector<VecXd> v_before;  ///< per step: the velocity it started from
  VecXd final_v;
};

HardDrive drive_every_joint_hard(bool droop, double duration) {
  const Model& model = humanoid();
  SimConfig config;
  config.terrain.ground_height = -1e3;
  config.actuators.battery_droop = droop;
  Simulator sim(model, humanoid_actuators(), config);
  sim.reset(neutral_configuration(model), VecXd::Zero(model.nv));
  std::vector<JointCommand> cmd(model.n_joints);
  for (int j = 0; j < model.n_joints; ++j) {
    // Towards the farther limit, so the joint accelerates through its whole range.
    const JointLimits& lim = model.limits[j];
    cmd[j].tau_ff = (lim.upper > -lim.lower ? 1 : -1) * 1e4;
  }
  HardDrive out;
  const int steps = static_cast<int>(std::lround(duration / sim.time_step()));
  for (int k = 0; k < steps; ++k) {
    out.v_before.push_back(sim.v());
    sim.step(cmd);
    out.reports.push_back(sim.report());
  }
  out.final_v = sim.v();
  return out;
}

TEST(Simulator, TorqueSpeedEnvelopeAndBatteryDroopLimitAHardDrivenJoint) {
  const Model& model = humanoid();
  const int knee = model.joint_index("right_knee");
  ASSERT_GE(knee, 0);
  const double duration = 0.04;
  const HardDrive with_droop = drive_every_joint_hard(true, duration);
  const HardDrive stiff_bus = drive_every_joint_hard(false, duration);
  const JointActuatorModel envelope(humanoid_actuators(), EnvelopeOptions{.friction = false});
  const size_t knee_actuator = envelope.index_of("right_knee");
  const double v_open = humanoid_actuators().battery.open_circuit_voltage_V;
  double min_voltage = v_open;
  for (const HardDrive* drive : {&with_droop, &stiff_bus}) {
    // The simulator's memoised envelope is the actuator model's to the bit, from stall to beyond the voltage limit.
    for (size_t k = 0; k < drive->reports.size(); ++k) {
      const StepReport& r = drive->reports[k];
      for (int j = 0; j < model.n_joints; ++j) {
        const TorqueInterval t = envelope.torque_limits(envelope.index_of(model.joint_names[j]),
                                                        drive->v_before[k][Model::v_index(j)], r.bus_voltage_V);
        EXPECT_EQ(r.tau_min[j], t.min) << model.joint_names[j] << " step " << k;
        EXPECT_EQ(r.tau_max[j], t.max) << model.joint_names[j] << " step " << k;
      }
    }
  }
  for (const StepReport& r : with_droop.reports) {
    // The motor gives exactly the envelope's bound (the request is 10 kN·m).
    EXPECT_LT(std::abs(r.tau_motor[knee]), std::abs(r.tau_request[knee]));
    EXPECT_TRUE(r.tau_motor[knee] == r.tau_max[knee] || r.tau_motor[knee] == r.tau_min[knee]);
    min_voltage = std::min(min_voltage, r.bus_voltage_V);
  }
  // Stall torque at the start, far less once the knee runs fast: the torque-speed curve bites.
  const double stall = std::abs(with_droop.reports.front().tau_motor[knee]);
  const double knee_speed = std::abs(with_droop.final_v[Model::v_index(knee)]);
  // Torque in the driven direction (beyond the no-load speed of a sagging bus it even turns into braking).
  const double drive_sign = with_droop.reports.front().tau_motor[knee] > 0 ? 1.0 : -1.0;
  const double late = drive_sign * with_droop.reports.back().tau_motor[knee];
  const TorqueInterval at_stall = envelope.torque_limits(knee_actuator, 0.0, v_open);
  EXPECT_NEAR(stall, std::max(at_stall.max, -at_stall.min), 0.02 * stall);  // first step: q̇ ≈ 0, bus at 60 V
  EXPECT_LT(late, 0.5 * stall) << "knee at " << knee_speed << " rad/s";
  // Droop: 16 joints at full power pull the bus far below open circuit, which shrinks every envelope at speed,
  // so the knee ends slower than with a stiff bus.
  EXPECT_LT(min_voltage, 0.9 * v_open);
  for (const StepReport& r : stiff_bus.reports) EXPECT_DOUBLE_EQ(r.bus_voltage_V, v_open);
  EXPECT_LT(knee_speed, std::abs(stiff_bus.final_v[Model::v_index(knee)]) - 0.5);
  std::cout << "hard drive 40 ms: knee stall " << stall << " N m, final " << late << " N m at " << knee_speed
            << " rad/s (stiff bus: " << std::abs(stiff_bus.final_v[Model::v_index(knee)]) << " rad/s), min bus "
            << min_voltage << " V\n";
}

VecXd humanoid_standing(double clearance) {
  const Model& model = humanoid();
  Data<double> data(model);
  VecXd q = neutral_configuration(model);
  forward_kinematics(model, data, q);
  double lowest = 1e9;
  for (int c : model.foot_contacts()) {
    lowest = std::min(lowest, point_position(data, model.contacts[c].body, model.contacts[c].p_B).z());
  }
  q[2] = -lowest + clearance;
  return q;
}

std::vector<JointCommand> hold_pose(const VecXd& q, double kp, double kd) {
  const Model& model = humanoid();
  std::vector<JointCommand> cmd(model.n_joints);
  for (int j = 0; j < model.n_joints; ++j) cmd[j] = {0, q[Model::q_index(j)], 0, kp, kd};
  return cmd;
}

// A push is a force at the CoM: the whole robot's linear momentum changes by exactly its impulse, its angular momentum
// not at all, and the base's acceleration (what the IMU's accelerometer integrates) carries it, unlike a velocity set
// from outside.
TEST(Simulator, ComForceChangesMomentumByItsImpulseAndShowsInTheAcceleration) {
  const Model& model = humanoid();
  SimConfig config;
  config.terrain.ground_height = -1e3;  // free flight
  Simulator sim(model, humanoid_actuators(), config);
  sim.reset(neutral_configuration(model), VecXd::Zero(model.nv));
  const std::vector<JointCommand> limp(model.n_joints);
  Data<double> data(model);
  const auto momentum = [&] {
    centroidal_dynamics(model, data, sim.q(), sim.v());
    return Vec6d(data.h_G);  // [k_G, l]
  };
  const Vec6d before = momentum();
  const Vec3d impulse_Ns_W(3, -4, 0);
  constexpr int kSteps = 20;
  sim.set_com_force_W(impulse_Ns_W / (kSteps * sim.time_step()));
  Vec3d base_dv_W = Vec3d::Zero();  // what the accelerometer integrates (report().vdot is what the IMU reads)
  for (int k = 0; k < kSteps; ++k) {
    const Mat3d R = base_rotation<double>(sim.q());
    sim.step(limp);
    base_dv_W += R * sim.report().vdot.segment<3>(3) * sim.time_step();
  }
  sim.set_com_force_W(Vec3d::Zero());
  const Vec3d gravity_Ns = model.total_mass() * model.gravity * kSteps * sim.time_step();
  // From rest with limp joints nothing else moves the momentum: measured 3e-15 (linear) and 7e-17 (angular) of the
  // 5 N·s impulse; the bounds are round-off, 1e-9 of it. A force at the base origin instead of the CoM would give
  // ~0.5 N·m·s of angular momentum (5 N·s at ~0.1 m).
  const Vec6d change = momentum() - before;
  EXPECT_LT((change.tail<3>() - gravity_Ns - impulse_Ns_W).norm(), 1e-9 * impulse_Ns_W.norm());
  EXPECT_LT(change.head<3>().norm(), 1e-9 * impulse_Ns_W.norm());
  // The base's own acceleration carries the push: at least half of impulse/m along it (the rest of the robot shares
  // it through the joints), where a velocity set from outside left vdot, and so the IMU, at free fall.
  EXPECT_GT((base_dv_W - model.gravity * kSteps * sim.time_step()).dot(impulse_Ns_W.normalized()),
            0.5 * impulse_Ns_W.norm() / model.total_mass());
}

TEST(Simulator, DroppedHumanoidRestsOnItsFeet) {
  const Model& model = humanoid();
  Simulator sim(model, humanoid_actuators());
  const VecXd q0 = humanoid_standing(0.03);
  sim.reset(q0, VecXd::Zero(model.nv));
  const auto hold = hold_pose(q0, 200, 4);
  double max_penetration_at_rest = 0;
  for (int k = 0; k < 2000; ++k) {
    sim.step(hold);
    if (k >= 1000) max_penetration_at_rest = std::max(max_penetration_at_rest, sim.report().max_penetration_m);
  }
  EXPECT_LT(max_penetration_at_rest, 1e-3);
  EXPECT_LT(sim.v().norm(), 1e-2);
  // Only the feet touch: every collision point stays clear of the floor.
  for (int c : sim.contact_points()) {
    if (model.contacts[c].role == ContactRole::Collision) {
      EXPECT_GT(sim.report().contact_distance_m[c], 0.01) << model.contacts[c].name;
    }
  }
  double total_normal = 0;
  for (double f : sim.report().contact_normal_force_N) total_normal += f;
  EXPECT_NEAR(total_normal, model.total_mass() * kGravity, 0.01 * model.total_mass() * kGravity);
}

}  // namespace
}  // namespace aakd
