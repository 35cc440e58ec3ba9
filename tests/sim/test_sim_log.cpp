// The closed loop end to end: a plan replayed by the replay controller at 500 Hz, logged in the trajectory format,
// read back.
#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

#include "executor/replay_controller.hpp"
#include "executor/sim/sensors.hpp"
#include "executor/sim/sim_log.hpp"
#include "executor/sim/sim_run.hpp"
#include "executor/sim/simulator.hpp"
#include "sim_test_models.hpp"
#include "trajectories/trajectory_io.hpp"

namespace aakd {
namespace {

/// A 0.3 s "plan": standing, knees bending slowly (so the PD and feed-forward both act), with gravity torques zero.
Trajectory bending_plan(const Model& model) {
  Data<double> data(model);
  VecXd q = neutral_configuration(model);
  forward_kinematics(model, data, q);
  double lowest = 1e9;
  for (int c : model.foot_contacts()) {
    lowest = std::min(lowest, point_position(data, model.contacts[c].body, model.contacts[c].p_B).z());
  }
  q[2] = -lowest;
  ChannelSet channels;
  channels.v = channels.tau = true;
  TrajectoryMetadata meta = metadata_for(model, TrajectoryKind::Plan);
  meta.phase_names = {"stand"};
  const int samples = 31;
  Trajectory plan = make_trajectory(meta, samples, channels);
  const int knee = model.joint_index("right_knee");
  for (int k = 0; k < samples; ++k) {
    plan.time[k] = 0.01 * k;
    plan.q.row(k) = q.transpose();
    plan.q(k, Model::q_index(knee)) = 0.1 * plan.time[k];
    plan.v.row(k).setZero();
    plan.v(k, Model::v_index(knee)) = 0.1;
    plan.tau.row(k).setConstant(0.5);
  }
  return plan;
}

TEST(SimulationLoop, ReplaysAPlanAndLogsEveryStep) {
  const Model& model = testing::humanoid();
  const Trajectory plan = bending_plan(model);
  Simulator sim(model, testing::humanoid_actuators());
  TrajectorySample first;
  get_sample(plan, 0, first);
  sim.reset(first.q, first.v);
  SensorModel sensors(model, SensorSettings{}, sim.time_step(), 5);
  ReplayController controller(plan);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("aakd_test_sim_log_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / "run.csv";
  RunSummary summary;
  {
    SimLogWriter log(path, sim, "test", {{"plan", "bending"}});
    RunOptions options;
    options.duration_s = 0.3;
    options.stop_when_finished = false;
    summary = run_simulation(sim, sensors, controller, options, &log);
    log.finish({{"end", "completed"}});
  }
  EXPECT_EQ(summary.steps, 300);
  EXPECT_FALSE(summary.non_foot_contact);
  EXPECT_LT(summary.max_penetration_m, 1e-3);

  const Trajectory log = read_trajectory(path, model);
  std::filesystem::remove_all(dir);
  EXPECT_TRUE(log.metadata.complete);
  ASSERT_EQ(log.samples(), 301);  // the initial state and every step
  EXPECT_NEAR(log.time[300], 0.3, 1e-9);
  // tau is what the actuators delivered: motor torque after the envelope plus friction.
  for (const std::string& joint : model.joint_names) {
    const Eigen::VectorXd tau = log.column("tau/" + joint);
    const Eigen::VectorXd motor = log.column("act/tau_motor/" + joint);
    const Eigen::VectorXd friction = log.column("act/tau_friction/" + joint);
    EXPECT_LT((tau - motor - friction).cwiseAbs().maxCoeff(), 1e-9) << joint;
  }
  // The controller ran at 500 Hz: its knee target changes every other step, and follows the plan.
  const Eigen::VectorXd q_des = log.column("cmd/q_des/right_knee");
  int changes = 0;
  for (int k = 2; k < log.samples(); ++k) changes += q_des[k] != q_des[k - 1];
  EXPECT_NEAR(changes, 150, 2);
  EXPECT_NEAR(q_des[300], 0.1 * 0.298, 1e-9);  // last update at t = 0.298 s
  // The feet carry the robot and their switches say so; the bus stays near open circuit (holding a pose draws a few
  // watts; regeneration can lift it slightly above).
  const Eigen::VectorXd toe = log.column("sensor/contact/right_toe");
  EXPECT_EQ(toe[300], 1.0);
  const Eigen::VectorXd bus = log.column("bus/voltage");
  EXPECT_LT(bus.maxCoeff(), 61.0);
  EXPECT_GT(bus.minCoeff(), 55.0);
}

}  // namespace
}  // namespace aakd
