// The simulator against MuJoCo 2.2.2 on the same URDF: free flight (rotors off, no contact, no limits), 0.5 s.
#include <gtest/gtest.h>

#include <iostream>
#include <random>

#include "executor/sim/simulator.hpp"
#include "sim_test_models.hpp"
#include "tests/support/mujoco_model.hpp"

namespace aakd {
namespace {

struct Trajectories {
  std::vector<VecXd> q;  ///< every checkpoint
};

constexpr double kDuration_s = 0.5;
constexpr int kCheckpoints = 10;

VecXd initial_configuration(const Model& model) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  VecXd q = neutral_configuration(model);
  q[2] = 1.0;
  for (int j = 0; j < model.n_joints; ++j) q[Model::q_index(j)] = u(rng);
  return q;
}

VecXd initial_velocity(const Model& model) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  VecXd v(model.nv);
  for (int i = 0; i < model.nv; ++i) v[i] = (i < 3 ? 3.0 : (i < 6 ? 1.0 : 4.0)) * u(rng);
  return v;
}

Trajectories ours(const Model& model, double dt) {
  SimConfig config;
  config.time_step_s = dt;
  config.terrain.ground_height = -1e3;
  config.actuators.torque_speed_limits = false;
  config.actuators.joint_friction = false;
  config.actuators.position_limits = false;
  Simulator sim(model, testing::humanoid_actuators(), config);
  sim.reset(initial_configuration(model), initial_velocity(model));
  const std::vector<JointCommand> idle(model.n_joints);
  Trajectories out;
  const int per_checkpoint = static_cast<int>(std::lround(kDuration_s / kCheckpoints / dt));
  for (int c = 0; c < kCheckpoints; ++c) {
    for (int k = 0; k < per_checkpoint; ++k) sim.step(idle);
    out.q.push_back(sim.q());
  }
  return out;
}

Trajectories mujoco(const Model& model, double dt) {
  testing::MujocoModel mj(model, testing::humanoid_urdf());
  mj.set_state(initial_configuration(model), initial_velocity(model));
  Trajectories out;
  const int per_checkpoint = static_cast<int>(std::lround(kDuration_s / kCheckpoints / dt));
  for (int c = 0; c < kCheckpoints; ++c) {
    mj.step_rk4(dt, per_checkpoint);
    out.q.push_back(mj.configuration());
  }
  return out;
}

/// Largest tangent-space distance between two runs over the checkpoints (rad and m mixed: every component is O(1)).
double max_distance(const Model& model, const Trajectories& a, const Trajectories& b) {
  double worst = 0;
  for (int c = 0; c < kCheckpoints; ++c) worst = std::max(worst, difference(model, a.q[c], b.q[c]).norm());
  return worst;
}

TEST(SimulatorVsMujoco, FreeFlightMatchesOverHalfASecond) {
  const Model model = testing::without_rotors(testing::humanoid());
  // Reference: MuJoCo's RK4 at 0.05 ms (fourth order: its own error is far below anything compared here).
  const Trajectories reference = mujoco(model, 5e-5);
  const double error_1ms = max_distance(model, ours(model, 1e-3), reference);
  const double error_01ms = max_distance(model, ours(model, 1e-4), reference);
  std::cout << "free flight 0.5 s vs MuJoCo RK4: max |q - q_mj| = " << error_1ms << " at dt 1 ms, " << error_01ms
            << " at dt 0.1 ms\n";
  // Our semi-implicit Euler is first order, so its distance to the exact solution is C·dt. With the same dynamics
  // the distance to MuJoCo falls 10× from 1 ms to 0.1 ms (at least 7×); different dynamics (a wrong inertia, a
  // frame error) would leave an error floor that no step size removes.
  EXPECT_GT(error_1ms / error_01ms, 7.0);
  // Measured (docs/simulator.md): 1.39e-2 at 1 ms, 1.39e-3 at 0.1 ms, for a tumble at 3 rad/s with joints at up to
  // 4 rad/s (0.5 s covers about 1.5 rad of base rotation). Bounds at about 2× that.
  EXPECT_LT(error_1ms, 3e-2);
  EXPECT_LT(error_01ms, 3e-3);
}

}  // namespace
}  // namespace aakd
