// `aakd robot check ROBOT.yaml`: loads and checks a robot config against its model and prints the joint <-> motor map.
// `aakd robot dry-run ROBOT.yaml PLAN.traj`: runs the replay controller against ideal motors on a virtual clock and
// prints every frame that would be sent (docs/robot.md).
#include <fmt/format.h>

#include <iostream>

#include "cli/verbs.hpp"
#include "executor/replay_controller.hpp"
#include "executor/robot/robot_backend.hpp"
#include "models/urdf_loader.hpp"
#include "trajectories/trajectory_io.hpp"

namespace aakd::cli {

namespace {

struct RobotVerbOptions {
  std::string robot;
  std::string plan;
  double duration_s = 0;  ///< 0: the plan's duration
  int print_every = 50;
  ReplaySettings replay;
};

int run_check(const RobotVerbOptions& o) {
  const Model model = load_model(robot_config_model_path(o.robot));
  const RobotConfig config = load_robot_config(o.robot, model);
  std::cout << fmt::format("{}: robot '{}' ({}), {} joints on {} buses at {:.0f} Hz\n", o.robot, config.name,
                           config.model_urdf.string(), config.motors.size(), config.buses.size(),
                           1 / config.control_period_s);
  std::cout << fmt::format("{:<22} {:<10} {:>3} {:<5} {:>4} {:>8} {:>6} {:>17} {:>8} {:>8}\n", "joint", "bus", "id",
                           "type", "dir", "offset", "belt", "range (rad)", "rad/s", "N*m");
  for (std::size_t j = 0; j < config.motors.size(); ++j) {
    const JointMotor& m = config.motors[j];
    const JointSafetyLimits& l = config.limits[j];
    std::cout << fmt::format("{:<22} {:<10} {:>3} {:<5} {:>+4.0f} {:>+8.3f} {:>6.3f} [{:+.3f}, {:+.3f}] {:>8.2f} {:>8.2f}\n",
                             m.joint, config.buses[m.bus].name, m.motor_id, m.motor_type, m.direction,
                             m.zero_offset_rad, m.belt_ratio, l.lower_rad, l.upper_rad, l.velocity_radps, l.torque_Nm);
  }
  if (config.imu.present)
    std::cout << fmt::format("imu: bus {}, ids 0x{:03X}-0x{:03X} (aakd-imu/1)\n", config.buses[config.imu.bus].name,
                             config.imu.base_id, config.imu.base_id + 2);
  if (config.contacts.present)
    std::cout << fmt::format("contact switches: bus {}, id 0x{:03X} (aakd-contacts/1)\n",
                             config.buses[config.contacts.bus].name, config.contacts.id);
  std::cout << "ok\n";
  return 0;
}

int run_dry(const RobotVerbOptions& o) {
  const Model model = load_model(robot_config_model_path(o.robot));
  const RobotConfig config = load_robot_config(o.robot, model);
  const Trajectory plan = read_trajectory(o.plan, model);
  ReplayController controller(plan, o.replay);
  RobotRunOptions options;
  TrajectorySample first;
  get_sample(plan, 0, first);
  options.start_pose = first.q.tail(model.n_joints);
  options.duration_s = o.duration_s > 0 ? o.duration_s : plan.time[plan.samples() - 1] - plan.time[0];
  const RobotRunResult r = dry_run_on_robot(config, model, controller, options, std::cout, o.print_every);
  std::cout << fmt::format("dry run: {} ticks, end: {}{}; {} commands changed by the limits\n", r.ticks,
                           to_string(r.reason), r.detail.empty() ? "" : " (" + r.detail + ")", r.limited_commands);
  return r.completed() ? 0 : 1;
}

}  // namespace

void add_robot_verb(CLI::App& app, ExitCode& exit_code) {
  auto o = std::make_shared<RobotVerbOptions>();
  CLI::App* robot = app.add_subcommand("robot", "Robot configuration tools (CAN buses, motors, safety)");
  robot->require_subcommand(1);
  CLI::App* check = robot->add_subcommand("check", "Check a robot config against its model; print the motor map");
  check->add_option("ROBOT", o->robot, "robot config (.robot.yaml)")->required()->check(CLI::ExistingFile);
  check->callback([o, &exit_code] { exit_code.value = run_check(*o); });
  CLI::App* dry = robot->add_subcommand("dry-run", "Print the frames a replay of PLAN would send (ideal motors)");
  dry->add_option("ROBOT", o->robot, "robot config (.robot.yaml)")->required()->check(CLI::ExistingFile);
  dry->add_option("PLAN", o->plan, "plan to replay (trajectory .csv)")->required();
  dry->add_option("--duration", o->duration_s, "seconds of running (default: the plan's duration)");
  dry->add_option("--print-every", o->print_every, "print one tick in N (state changes always)");
  dry->add_option("--kp", o->replay.kp, "replay: joint stiffness, N m/rad");
  dry->add_option("--kd", o->replay.kd, "replay: joint damping, N m s/rad");
  dry->callback([o, &exit_code] { exit_code.value = run_dry(*o); });
}

}  // namespace aakd::cli
