// `aakd simulate TRAJ [--controller replay] [--duration S] [-o LOG.csv] [--seed N] [--config SIM.yaml]`:
// runs a plan in the simulator (docs/simulator.md) and logs the run in the trajectory format; `--report FILE` also
// writes the HTML report of the log over the plan.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "cli/report_output.hpp"
#include "cli/plan_world.hpp"
#include "cli/verbs.hpp"
#include "executor/replay_controller.hpp"
#include "executor/sim/sensors.hpp"
#include "executor/sim/sim_log.hpp"
#include "executor/sim/sim_run.hpp"
#include "executor/sim/simulator.hpp"
#include "models/error.hpp"
#include "models/urdf_loader.hpp"
#include "trajectories/trajectory_io.hpp"

namespace aakd::cli {

namespace {

/// Progress goes to stderr only for runs that take longer than this (wall clock, s).
constexpr double kProgressAfter_s = 1.0;

struct SimulateOptions {
  std::string plan;
  std::string controller = "replay";
  double duration_s = -1;  ///< < 0: the plan's duration
  std::string output;
  unsigned seed = 0;
  std::string config;
  std::string model = "models/robots/mit_humanoid.urdf";
  ReplaySettings replay;
  int log_every = 1;
  std::string report;
};

std::string roll_pitch_yaw_text(const VecXd& q) {
  const Mat3d R = base_rotation<double>(q);
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return fmt::format("roll {:+.3f} pitch {:+.3f} yaw {:+.3f} rad", roll, pitch, yaw);
}

int run_simulate(const SimulateOptions& options) {
  if (!std::filesystem::exists(options.model)) {
    throw InputError("--model: robot file '" + options.model + "' not found (run from the repository root or pass "
                     "--model PATH.urdf)");
  }
  const Model model = load_model(options.model);
  const ActuatorSet actuators = load_actuator_file(default_actuator_file(options.model));
  const Trajectory plan = read_trajectory(options.plan, model);
  const SimConfig config = sim_config_for_plan(plan, options.plan, options.config);
  if (options.log_every < 1) throw InputError("--log-every: expected an integer >= 1, got " +
                                              std::to_string(options.log_every));

  Simulator sim(model, actuators, config);
  TrajectorySample first;
  get_sample(plan, 0, first);
  const VecXd v0 = first.v.size() == model.nv ? first.v : VecXd::Zero(model.nv);
  sim.reset(first.q, v0, plan.time[0]);
  SensorModel sensors(model, config.sensors, config.time_step_s, options.seed);
  ReplayController controller(plan, options.replay);

  const double plan_duration = plan.time[plan.samples() - 1] - plan.time[0];
  RunOptions run;
  run.duration_s = options.duration_s >= 0 ? options.duration_s : plan_duration;
  run.log_every = options.log_every;
  run.stop_when_finished = false;
  const auto wall_start = std::chrono::steady_clock::now();
  auto wall_elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  };
  bool printed_progress = false;
  run.progress = [&](double t) {
    const double wall = wall_elapsed();
    if (wall < kProgressAfter_s) return;
    std::cerr << fmt::format("\rsimulate: t = {:.2f} / {:.2f} s ({:.0f}x real time)", t - plan.time[0],
                             run.duration_s, (t - plan.time[0]) / wall);
    printed_progress = true;
  };

  const std::filesystem::path log_path =
      options.output.empty() ? log_beside(options.plan, ".sim.csv") : std::filesystem::path(options.output);
  SimLogWriter log(log_path, sim, std::string("aakd simulate ") + AAKD_VERSION,
                   {{"plan", options.plan},
                    {"controller", controller.name()},
                    {"seed", std::to_string(options.seed)},
                    {"config", options.config.empty() ? "defaults" : options.config}});
  const RunSummary summary = run_simulation(sim, sensors, controller, run, &log);
  const double wall = wall_elapsed();
  if (printed_progress) std::cerr << "\n";
  log.finish({{"end", "completed"},
              {"max_penetration_m", fmt::format("{:.6g}", summary.max_penetration_m)},
              {"non_foot_contact", summary.non_foot_contact ? summary.first_non_foot_contact : "none"}});

  const VecXd& q = summary.final_q;
  std::cout << fmt::format("simulated {:.3f} s in {} steps of {:.3g} ms ({:.3f} s wall, {:.0f}x real time)\n",
                           summary.simulated_s, summary.steps, 1e3 * config.time_step_s, wall,
                           summary.simulated_s / std::max(wall, 1e-9));
  std::cout << fmt::format("final base position ({:+.4f}, {:+.4f}, {:+.4f}) m, {}\n", q[0], q[1], q[2],
                           roll_pitch_yaw_text(q));
  std::cout << fmt::format("max penetration {:.3f} mm\n", 1e3 * summary.max_penetration_m);
  if (summary.non_foot_contact) {
    std::cout << fmt::format("FALL: '{}' touched the terrain at t = {:.3f} s\n", summary.first_non_foot_contact,
                             summary.first_non_foot_contact_time_s - plan.time[0]);
  } else {
    std::cout << "only the feet touched the terrain\n";
  }
  std::cout << fmt::format("bus voltage min {:.2f} V; torque-speed envelope cut a motor in {} of {} steps\n",
                           summary.min_bus_voltage_V, summary.saturated_steps, summary.steps);
  if (summary.unconverged_steps > 0) {
    std::cout << fmt::format("warning: the contact solver hit its sweep limit in {} steps\n",
                             summary.unconverged_steps);
  }
  std::cout << "log: " << log_path.string() << "\n";
  if (!options.report.empty()) {
    ReportOptions report;
    report.generator = std::string("aakd simulate ") + AAKD_VERSION;
    report.validation = {{"simulation", summary.non_foot_contact ? "FALL: " + summary.first_non_foot_contact +
                                                                       " touched the terrain"
                                                                 : "only the feet touched the terrain"}};
    const std::filesystem::path files[] = {log_path, options.plan};
    write_report_of(files, options.model, model, JointActuatorModel(actuators), report, options.report);
  }
  return summary.non_foot_contact ? 1 : 0;
}

}  // namespace

void add_simulate_verb(CLI::App& app, ExitCode& exit_code) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* sub = app.add_subcommand("simulate", "Run a plan in the simulator (rigid contact, actuators in the loop)");
  sub->add_option("TRAJ", options->plan, "plan to run (trajectory .csv with its .meta.json)")->required();
  sub->add_option("--controller", options->controller, "controller: replay (joint PD to the plan + its torques)")
      ->check(CLI::IsMember({"replay"}));
  sub->add_option("--duration", options->duration_s, "simulated seconds (default: the plan's duration)");
  sub->add_option("-o,--output", options->output, "log to write (.csv; default: TRAJ with .sim.csv)");
  sub->add_option("--seed", options->seed, "seed of the sensor noise");
  sub->add_option("--config", options->config, "simulator config YAML (default: built-in defaults)");
  sub->add_option("--model", options->model, "robot URDF (its .actuators.yaml beside it)");
  sub->add_option("--kp", options->replay.kp, "replay: joint stiffness, N m/rad");
  sub->add_option("--kd", options->replay.kd, "replay: joint damping, N m s/rad");
  sub->add_flag("!--no-feed-forward", options->replay.feed_forward, "replay: do not add the plan's torques");
  sub->add_option("--log-every", options->log_every, "log one step in N");
  sub->add_option("--report", options->report, "also write the HTML report (docs/report.md): the log over the plan");
  sub->callback([options, &exit_code] { exit_code.value = run_simulate(*options); });
}

}  // namespace aakd::cli
