#pragma once
/// The first controller: open-loop replay of a plan. Every tick it samples the plan at the elapsed time and sends
/// each joint the plan's angle and rate as the PD target, with the plan's torque as feed-forward:
///   τ = τ_plan(t) + Kp (q_plan(t) − q) + Kd (q̇_plan(t) − q̇).
/// The base is not controlled (there is no feedback on the floating base): what the robot does is what the plan's
/// joint motion and torques produce under the simulated contacts and actuator limits. After the plan's end it holds
/// the last sample.
#include "executor/controller.hpp"
#include "trajectories/trajectory.hpp"

namespace aakd {

struct ReplaySettings {
  double kp = 150;              ///< N·m/rad, every joint
  double kd = 3;                ///< N·m·s/rad, every joint
  bool feed_forward = true;     ///< add the plan's torques (when it has them)
  double period_s = kDefaultControlPeriod_s;
};

class ReplayController : public Controller {
 public:
  /// `plan` must outlive the controller; its joints are the model's (check_robot).
  ReplayController(const Trajectory& plan, ReplaySettings settings = {});

  double period_s() const override { return settings_.period_s; }
  std::string name() const override { return "replay"; }
  void start(const SensorReadings& readings) override;
  void update(const SensorReadings& readings, std::span<JointCommand> commands) override;
  bool finished() const override { return finished_; }

 private:
  const Trajectory& plan_;
  ReplaySettings settings_;
  double start_time_ = 0;
  bool finished_ = false;
  TrajectorySample sample_;
};

}  // namespace aakd
