// `aakd execute TRAJ --sim [--seed N] [--perturb FILE] [--trials N] [-o LOG.csv] [--report FILE] [--json] [--cheat]`:
// runs a plan
// with the landing controller (takeoff, flight, landing, 2 s of standing) in the simulator and judges the landing
// (docs/landing.md). Exit 0 when the robot landed and stands (every trial, for a campaign: the success rate reaches
// --min-success), 1 when not, 2 on bad input.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/report_output.hpp"
#include "cli/plan_world.hpp"
#include "cli/verbs.hpp"
#include "executor/landing/perturbation.hpp"
#include "executor/landing/sim_execution.hpp"
#include "executor/robot/robot_backend.hpp"
#include "executor/sim/sensors.hpp"
#include "executor/sim/sim_log.hpp"
#include "executor/sim/simulator.hpp"
#include "models/error.hpp"
#include "models/urdf_loader.hpp"
#include "trajectories/trajectory_io.hpp"

namespace aakd::cli {

namespace {

/// How long after the plan's end the run waits for a touchdown before it gives up (s).
constexpr double kTouchdownWait_s = 0.5;
/// On the robot: seconds of standing after the touchdown window before the safe stop (the simulator's landing
/// judgement has its own standing time).
constexpr double kStandAfterTouchdown_s = 2.0;

struct ExecuteOptions {
  std::string plan;
  bool sim = false;
  std::string robot;  ///< robot config (.robot.yaml); empty: not on the robot
  unsigned seed = 0;
  std::string perturb;
  int trials = 0;
  double min_success = 0.9;
  std::string output;
  std::string config;
  std::string model = "models/robots/mit_humanoid.urdf";
  std::string report;
  bool json = false;
  bool cheat = false;
};


/// The plan's downward speed at its last sample (touchdown), m/s, from its CoM or base velocity.
double touchdown_speed(const Trajectory& plan) {
  const int last = plan.samples() - 1;
  if (plan.com_v_W.rows() > 0) return std::max(0.0, -plan.com_v_W(last, 2));
  if (plan.v.rows() > 0) {
    const VecXd q = plan.q.row(last).transpose();
    const Vec3d v_W = base_rotation<double>(q) * Vec3d(plan.v.row(last).segment<3>(3).transpose());
    return std::max(0.0, -v_W.z());
  }
  return 0.0;
}

/// Mid-flight time of the plan (between the end of its first phase and its end).
double mid_flight(const Trajectory& plan) {
  double liftoff = plan.time[plan.samples() - 1];
  for (int k = 1; k < plan.samples(); ++k) {
    if (plan.phase[k] != plan.phase[0]) {
      liftoff = plan.time[k - 1];
      break;
    }
  }
  return 0.5 * (liftoff + plan.time[plan.samples() - 1]);
}

struct Trial {
  ExecutionOutcome outcome;
  unsigned seed = 0;
};

Trial run_trial(const Model& model, const ActuatorSet& actuators, const Trajectory& plan, const SimConfig& base,
                const PerturbationSpec* spec, unsigned seed, const ExecuteOptions& options, bool write_log) {
  Perturbation p;
  Model sim_model = model;
  SimConfig config = base;
  Push push;
  if (spec != nullptr) {
    p = draw_perturbation(*spec, model, seed);
    sim_model = perturbed_model(model, p);
    apply_to_config(p, touchdown_speed(plan), config);
    if (p.push_Ns_W.norm() > 0) push = {mid_flight(plan), p.push_Ns_W};
  }
  Simulator sim(sim_model, actuators, config);
  TrajectorySample first;
  get_sample(plan, 0, first);
  // The robot starts standing where the plan starts, on the floor as perturbed: a shifted floor moves the touchdown
  // (a robot on a platform starts where it was).
  VecXd q_start = first.q;
  q_start[2] += config.terrain.height_at(first.q[0], first.q[1]) - base.terrain.height_at(first.q[0], first.q[1]);
  sim.reset(q_start, VecXd::Zero(model.nv), plan.time[0]);
  SensorModel sensors(sim_model, config.sensors, config.time_step_s, seed);
  const LandingTarget target = landing_target_of(plan);
  LandingControllerSettings settings;
  settings.estimator.terrain = base.terrain;  // the plan's world: the controller does not know the shift
  LandingController controller(model, &plan, target, first.q.head<3>(), Vec3d::Zero(), settings);
  controller.set_actuators(actuators);
  if (options.cheat) {
    controller.set_state_source([&sim](VecXd& q, VecXd& v) {
      q = sim.q();
      v = sim.v();
    });
  }
  std::unique_ptr<SimLogWriter> log;
  if (write_log) {
    log = std::make_unique<SimLogWriter>(options.output, sim, std::string("aakd execute ") + AAKD_VERSION,
                                         std::map<std::string, std::string>{{"plan", options.plan},
                                                                            {"controller", controller.name()},
                                                                            {"seed", std::to_string(seed)}});
  }
  const double duration = plan.time[plan.samples() - 1] - plan.time[0] + kTouchdownWait_s;
  Trial trial;
  trial.seed = seed;
  trial.outcome = run_sim_execution(sim, sensors, controller, target, LandingCriteria{}, duration, log.get(), push);
  if (log) log->finish({{"end", trial.outcome.reason}});
  return trial;
}

nlohmann::json timing_json(const std::vector<double>& us) {
  const TimingStats s = timing_stats(us);
  return {{"median_us", s.median}, {"p99_us", s.p99}, {"max_us", s.max}, {"count", s.count}};
}

nlohmann::json outcome_json(const Model& model, const Trial& t) {
  const ExecutionOutcome& o = t.outcome;
  nlohmann::json torque = nlohmann::json::object();
  for (int j = 0; j < model.n_joints; ++j) torque[model.joint_names[j]] = 1.0 - o.peak_torque_ratio[j];
  return {{"seed", t.seed},
          {"landed", o.landed},
          {"standing", o.standing},
          {"reason", o.reason},
          {"touchdown_s", o.touchdown_s},
          {"final_roll_rad", o.final_roll_rad},
          {"final_pitch_rad", o.final_pitch_rad},
          {"base_height_m", o.base_height_m},
          {"nominal_height_m", o.nominal_height_m},
          {"max_slide_m", o.max_slide_m},
          {"torque_margin", torque},
          {"saturated_steps", o.saturated_steps},
          {"wbic_failures", o.events.wbic_failures},
          {"mpc_solves", o.events.mpc_solves},
          {"mpc_failures", o.events.mpc_failures},
          {"timing", {{"wbic", timing_json(o.timings.wbic_us)},
                      {"mpc", timing_json(o.timings.mpc_us)},
                      {"estimator", timing_json(o.timings.estimator_us)}}}};
}

void print_outcome(const Model& model, const Trial& t) {
  const ExecutionOutcome& o = t.outcome;
  std::cout << (o.standing ? "LANDED AND STANDING" : "FAILED") << ": " << o.reason << "\n";
  if (o.landed) {
    std::cout << fmt::format("touchdown at t = {:.3f} s; judged at t = {:.3f} s\n", o.touchdown_s, o.judged_at_s);
  }
  std::cout << fmt::format("final roll {:+.3f} pitch {:+.3f} rad; base height {:.3f} m (nominal {:.3f}); "
                           "max foot slide {:.3f} m\n",
                           o.final_roll_rad, o.final_pitch_rad, o.base_height_m, o.nominal_height_m, o.max_slide_m);
  std::cout << (o.non_foot_contact.empty() ? std::string("only the feet touched the ground\n")
                                           : "'" + o.non_foot_contact + "' touched the ground\n");
  // The three joints closest to their envelope.
  std::vector<int> order(model.n_joints);
  for (int j = 0; j < model.n_joints; ++j) order[j] = j;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return o.peak_torque_ratio[a] > o.peak_torque_ratio[b]; });
  std::cout << "peak torque requests (fraction of the envelope):";
  for (int k = 0; k < std::min(3, model.n_joints); ++k) {
    std::cout << fmt::format(" {} {:.0f} %", model.joint_names[order[k]], 100 * o.peak_torque_ratio[order[k]]);
  }
  std::cout << fmt::format("; saturated steps {}\n", o.saturated_steps);
  const TimingStats w = timing_stats(o.timings.wbic_us), m = timing_stats(o.timings.mpc_us);
  std::cout << fmt::format("WBIC tick: median {:.0f} us, p99 {:.0f} us, max {:.0f} us over {} ticks; {} QP failures\n",
                           w.median, w.p99, w.max, w.count, o.events.wbic_failures);
  std::cout << fmt::format("MPC solve: median {:.0f} us, max {:.0f} us over {} solves; {} failures\n", m.median, m.max,
                           m.count, o.events.mpc_failures);
}

/// Writes the --report page: the run's log (solid) over the plan, with a verdict line in the header.
void write_execution_report(const ExecuteOptions& o, const std::filesystem::path& urdf, const Model& model,
                            const ActuatorSet& actuators, const std::string& log, const std::string& verdict_name,
                            const std::string& verdict) {
  ReportOptions report;
  report.generator = std::string("aakd execute ") + AAKD_VERSION;
  report.validation = {{verdict_name, verdict}};
  const std::filesystem::path files[] = {log, o.plan};
  write_report_of(files, urdf, model, JointActuatorModel(actuators), report, o.report);
}

/// `--robot ROBOT.yaml`: the landing controller on the robot's buses in real time (docs/robot.md). Pre-flight, ramp
/// to the plan's first pose, the motion, then damping and motor-off; every tick logged.
int run_execute_on_robot(const ExecuteOptions& options) {
  if (options.trials > 0 || !options.perturb.empty() || options.cheat || !options.config.empty()) {
    throw InputError("--robot: --trials, --perturb, --cheat and --config are simulator options");
  }
  const std::filesystem::path urdf = robot_config_model_path(options.robot);
  const Model model = load_model(urdf);
  const ActuatorSet actuators = load_actuator_file(default_actuator_file(urdf));
  const RobotConfig config = load_robot_config(options.robot, model);
  const Trajectory plan = read_trajectory(options.plan, model);
  if (plan.samples() < 2) throw InputError(options.plan + ": expected a plan with at least 2 samples");
  TrajectorySample first;
  get_sample(plan, 0, first);
  const LandingTarget target = landing_target_of(plan);
  LandingControllerSettings settings;
  settings.estimator.terrain = plan_terrain(plan, options.plan, settings.estimator.terrain);  // where it stands
  LandingController controller(model, &plan, target, first.q.head<3>(), Vec3d::Zero(), settings);
  controller.set_actuators(actuators);

  RobotRunOptions run;
  run.start_pose = first.q.tail(model.n_joints);
  run.duration_s = plan.time[plan.samples() - 1] - plan.time[0] + kTouchdownWait_s + kStandAfterTouchdown_s;
  run.stop_when_finished = false;
  run.log_path = options.output.empty() ? log_beside(options.plan, ".robot.csv")  // a robot run always logs
                                        : std::filesystem::path(options.output);
  run.notes = {{"plan", options.plan}, {"controller", controller.name()}, {"robot", options.robot}};
  if (!options.json) {
    std::cerr << fmt::format("execute: {} on robot '{}' ({} joints, {} buses at {:.0f} Hz): pre-flight, ramp, "
                             "{:.2f} s of motion; Ctrl-C stops safely\n",
                             options.plan, config.name, config.motors.size(), config.buses.size(),
                             1 / config.control_period_s, run.duration_s);
  }
  const RobotRunResult r = run_on_robot(config, model, controller, run);
  const TickTimingSummary& t = r.timing;
  const LandingEvents& events = controller.events();
  if (options.json) {
    std::cout << nlohmann::json{{"completed", r.completed()},
                                {"reason", std::string(to_string(r.reason))},
                                {"detail", r.detail},
                                {"preflight_problems", r.preflight_problems},
                                {"final_state", std::string(to_string(r.final_state))},
                                {"ticks", r.ticks},
                                {"running_time_s", r.running_time_s},
                                {"touchdown_s", events.touchdown_s},
                                {"timing", {{"latency_median_us", 1e6 * t.latency_median_s},
                                            {"latency_worst_us", 1e6 * t.latency_worst_s},
                                            {"work_median_us", 1e6 * t.work_median_s},
                                            {"work_worst_us", 1e6 * t.work_worst_s},
                                            {"overruns", t.overruns}}},
                                {"missed_replies", r.missed_replies},
                                {"resent_commands", r.resent_commands},
                                {"garbage_frames", r.garbage_frames},
                                {"limited_commands", r.limited_commands},
                                {"realtime_notes", r.realtime.notes},
                                {"log", run.log_path.string()}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << (r.completed() ? "COMPLETED" : "STOPPED") << ": " << to_string(r.reason)
              << (r.detail.empty() ? "" : " (" + r.detail + ")") << "; final state " << to_string(r.final_state)
              << "\n";
    for (const std::string& p : r.preflight_problems) std::cout << "pre-flight: " << p << "\n";
    if (events.touchdown_s >= 0) std::cout << fmt::format("touchdown at plan time {:.3f} s\n", events.touchdown_s);
    std::cout << fmt::format("{} ticks; wake-up latency median {:.0f} us, worst {:.0f} us; tick work median {:.0f} us, "
                             "worst {:.0f} us; {} overruns\n",
                             r.ticks, 1e6 * t.latency_median_s, 1e6 * t.latency_worst_s, 1e6 * t.work_median_s,
                             1e6 * t.work_worst_s, t.overruns);
    std::cout << fmt::format("missed replies {}, resent {}, garbage frames {}, commands limited {}\n",
                             r.missed_replies, r.resent_commands, r.garbage_frames, r.limited_commands);
    for (const std::string& note : r.realtime.notes) std::cout << "note: " << note << "\n";
    std::cout << "log: " << run.log_path.string() << "\n";
  }
  if (!options.report.empty() && std::filesystem::exists(run.log_path)) {
    write_execution_report(options, urdf, model, actuators, run.log_path.string(), "robot run",
                           std::string(r.completed() ? "COMPLETED: " : "STOPPED: ") + std::string(to_string(r.reason)));
  }
  return r.completed() ? 0 : 1;
}

int run_execute(const ExecuteOptions& options) {
  if (options.sim == !options.robot.empty()) {
    throw InputError("execute: choose one backend: --sim or --robot ROBOT.yaml");
  }
  if (!options.robot.empty()) return run_execute_on_robot(options);
  if (!std::filesystem::exists(options.model)) {
    throw InputError("--model: robot file '" + options.model + "' not found (run from the repository root or pass "
                     "--model PATH.urdf)");
  }
  if (options.trials < 0) throw InputError("--trials: expected >= 0, got " + std::to_string(options.trials));
  if (!(options.min_success >= 0 && options.min_success <= 1)) {
    throw InputError("--min-success: expected a fraction in [0, 1], got " + std::to_string(options.min_success));
  }
  if (options.trials > 0 && !options.output.empty()) {
    throw InputError("-o: a campaign (--trials) writes no log; run one seed with -o to log it");
  }
  if (options.trials > 0 && !options.report.empty()) {
    throw InputError("--report: a campaign (--trials) writes no log to report; run one seed with --report");
  }
  const Model model = load_model(options.model);
  const ActuatorSet actuators = load_actuator_file(default_actuator_file(options.model));
  const Trajectory plan = read_trajectory(options.plan, model);
  if (plan.samples() < 2) throw InputError(options.plan + ": expected a plan with at least 2 samples");
  const SimConfig config = sim_config_for_plan(plan, options.plan, options.config);
  std::optional<PerturbationSpec> spec;
  if (!options.perturb.empty()) spec = load_perturbation(options.perturb);
  else if (options.trials > 0) spec = default_campaign_perturbation();

  if (options.trials == 0) {
    ExecuteOptions run = options;
    // A simulated run logs only when asked: -o, or --report, which needs a log.
    if (run.output.empty() && !run.report.empty()) run.output = log_beside(run.plan, ".exec.csv").string();
    const Trial t = run_trial(model, actuators, plan, config, spec ? &*spec : nullptr, run.seed, run,
                              !run.output.empty());
    if (options.json) {
      std::cout << outcome_json(model, t).dump(2) << "\n";
    } else {
      print_outcome(model, t);
      if (!run.output.empty()) std::cout << "log: " << run.output << "\n";
    }
    if (!run.report.empty()) {
      write_execution_report(run, run.model, model, actuators, run.output, "landing",
                             (t.outcome.standing ? "LANDED AND STANDING: " : "FAILED: ") + t.outcome.reason);
    }
    return t.outcome.standing ? 0 : 1;
  }

  std::vector<Trial> trials;
  int successes = 0;
  for (int k = 0; k < options.trials; ++k) {
    trials.push_back(run_trial(model, actuators, plan, config, &*spec, options.seed + static_cast<unsigned>(k),
                               options, false));
    successes += trials.back().outcome.standing ? 1 : 0;
    if (!options.json) {
      std::cerr << fmt::format("trial {:>3} seed {:>5}: {}\n", k + 1, trials.back().seed,
                               trials.back().outcome.reason);
    }
  }
  const double rate = static_cast<double>(successes) / options.trials;
  if (options.json) {
    nlohmann::json all = nlohmann::json::array();
    for (const Trial& t : trials) all.push_back(outcome_json(model, t));
    std::cout << nlohmann::json{{"trials", options.trials}, {"successes", successes}, {"success_rate", rate},
                                {"results", all}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << fmt::format("{} of {} trials landed and stand: {:.0f} % (required {:.0f} %)\n", successes,
                             options.trials, 100 * rate, 100 * options.min_success);
  }
  return rate >= options.min_success ? 0 : 1;
}

}  // namespace

void add_execute_verb(CLI::App& app, ExitCode& exit_code) {
  auto options = std::make_shared<ExecuteOptions>();
  CLI::App* sub = app.add_subcommand("execute", "Execute a plan with the landing controller (takeoff, flight, "
                                                "landing, 2 s of standing) and judge the landing");
  sub->add_option("TRAJ", options->plan, "plan to execute (trajectory .csv with its .meta.json)")->required();
  sub->add_flag("--sim", options->sim, "run in the simulator");
  sub->add_option("--robot", options->robot, "run on the robot described by this config (.robot.yaml, docs/robot.md)")
      ->check(CLI::ExistingFile);
  sub->add_option("--seed", options->seed, "seed of the sensor noise and the perturbation draw");
  sub->add_option("--perturb", options->perturb, "perturbation ranges (YAML, format aakd-perturbation/1)");
  sub->add_option("--trials", options->trials,
                  "robustness campaign: this many seeded trials (seeds SEED, SEED+1, ...) with perturbations "
                  "(--perturb, default: masses 5 %, CoM 1 cm, mu 0.6-1.0, noise, touchdown 20 ms, 5 N s push)");
  sub->add_option("--min-success", options->min_success, "campaign: success rate needed for exit 0 (default 0.9)");
  sub->add_option("-o,--output", options->output, "log of the run (.csv, trajectory format)");
  sub->add_option("--report", options->report,
                  "also write the HTML report (docs/report.md): the log over the plan (logs to TRAJ.exec.csv without -o)");
  sub->add_option("--config", options->config, "simulator config YAML (default: built-in defaults)");
  sub->add_option("--model", options->model, "robot URDF (its .actuators.yaml beside it)");
  sub->add_flag("--json", options->json, "print the outcome as JSON");
  sub->add_flag("--cheat", options->cheat, "debugging: the controllers read the simulator's true state");
  sub->callback([options, &exit_code] { exit_code.value = run_execute(*options); });
}

}  // namespace aakd::cli
