// `aakd emulate ROBOT.yaml (--create-ptys | --slcan BUS=PATH ...) [--plan TRAJ] [faults]`: the robot's motor boards,
// IMU and contact switches on SLCAN serial ports, with the simulator behind them (docs/robot.md). Runs until
// SIGINT/SIGTERM or --duration, then prints what the simulated robot did.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <thread>

#include "cli/plan_world.hpp"
#include "cli/verbs.hpp"
#include "executor/can/slcan.hpp"
#include "executor/robot/emulator.hpp"
#include "executor/robot/rt_loop.hpp"
#include "executor/sim/simulator.hpp"
#include "models/configuration.hpp"
#include "models/dynamics.hpp"
#include "models/error.hpp"
#include "models/urdf_loader.hpp"
#include "trajectories/trajectory_io.hpp"

namespace aakd::cli {

namespace {

struct EmulateOptions {
  std::string robot;
  std::vector<std::string> slcan;  ///< BUS=PATH
  bool create_ptys = false;
  std::string plan;
  double duration_s = 0;           ///< 0: until a signal
  EmulatorFaults faults;
  double delay_ms = 0;
  std::string sim_config;
};

/// The neutral pose lowered until its lowest foot contact touches z = 0.
VecXd standing_neutral(const Model& model) {
  VecXd q = neutral_configuration(model);
  Data<double> data(model);
  forward_kinematics(model, data, q);
  double lowest = 1e9;
  for (int c : model.foot_contacts())
    lowest = std::min(lowest, point_position(data, model.contacts[c].body, model.contacts[c].p_B).z());
  q[2] -= lowest;
  return q;
}

/// Links `link` to `target`, replacing an old link there (never a regular file).
void make_link(const std::filesystem::path& link, const std::string& target) {
  std::filesystem::create_directories(link.parent_path());
  if (std::filesystem::is_symlink(link)) std::filesystem::remove(link);
  else if (std::filesystem::exists(link))
    throw InputError("--create-ptys: '" + link.string() + "' exists and is not a link; remove it or use --slcan");
  std::filesystem::create_symlink(target, link);
}

int run_emulate(const EmulateOptions& o) {
  const Model model = load_model(robot_config_model_path(o.robot));
  const RobotConfig config = load_robot_config(o.robot, model);
  const ActuatorSet actuators = load_actuator_file(default_actuator_file(config.model_urdf));
  if (o.create_ptys == !o.slcan.empty())
    throw InputError("emulate: give either --create-ptys or one --slcan BUS=PATH per bus");

  EmulatorOptions eo;
  eo.faults = o.faults;
  eo.faults.reply_delay_s = 1e-3 * o.delay_ms;
  if (!o.plan.empty()) {
    const Trajectory plan = read_trajectory(o.plan, model);
    eo.sim = sim_config_for_plan(plan, o.plan, o.sim_config);  // the robot stands where the plan starts
    TrajectorySample first;
    get_sample(plan, 0, first);
    eo.q0 = first.q;
    eo.v0 = first.v;
  } else {
    if (!o.sim_config.empty()) eo.sim = load_sim_config(o.sim_config);
    eo.q0 = standing_neutral(model);
  }

  CanBusGroup device;
  std::vector<PseudoTerminal> keep_open;
  std::vector<std::filesystem::path> links;
  if (o.create_ptys) {
    for (const BusConfig& bus : config.buses) {
      if (bus.interface != BusInterface::kSlcan)
        throw InputError("--create-ptys: bus '" + bus.name + "' is not an slcan bus");
      PseudoTerminal pty = open_pseudo_terminal();
      make_link(bus.device, pty.slave_path);
      links.push_back(bus.device);
      std::cout << fmt::format("bus {}: {} -> {}\n", bus.name, bus.device, pty.slave_path);
      device.add(std::make_unique<SlcanDevice>(std::move(pty.master)));
      keep_open.push_back(std::move(pty));
    }
  } else {
    std::map<std::string, std::string> path_of;
    for (const std::string& pair : o.slcan) {
      const auto eq = pair.find('=');
      if (eq == std::string::npos) throw InputError("--slcan: expected BUS=PATH, got '" + pair + "'");
      path_of[pair.substr(0, eq)] = pair.substr(eq + 1);
    }
    for (const BusConfig& bus : config.buses) {
      const auto it = path_of.find(bus.name);
      if (it == path_of.end()) throw InputError("--slcan: no path for bus '" + bus.name + "'");
      device.add(std::make_unique<SlcanDevice>(SerialPort::open(it->second, SlcanHostOptions{}.serial_baud)));
      path_of.erase(it);
    }
    if (!path_of.empty()) throw InputError("--slcan: no bus '" + path_of.begin()->first + "' in " + o.robot);
  }
  std::cout << "emulating " << config.motors.size() << " motors on " << config.buses.size()
            << " buses; Ctrl-C to stop" << std::endl;

  MotorBoardEmulator emulator(config, model, actuators, eo);
  // Motor boards answer within microseconds: run just below the host loop's priority (when permitted).
  RealtimeSettings rt = config.realtime;
  rt.priority = std::max(1, rt.priority - 1);
  for (const std::string& note : apply_realtime_settings(rt).notes) std::cerr << "emulate: note: " << note << "\n";
  StopSignals signals;
  const double start = monotonic_now_s();
  try {
    serve_emulator(emulator, device, [&] {
      return signals.requested() || (o.duration_s > 0 && monotonic_now_s() - start >= o.duration_s);
    });
  } catch (const std::system_error& e) {
    std::cerr << "emulate: a port failed (" << e.what() << "); stopping\n";
  }
  for (const auto& link : links) std::filesystem::remove(link);

  const EmulatorSummary& s = emulator.summary();
  const VecXd& q = emulator.simulator().q();
  std::cout << fmt::format("emulated {:.3f} s: {} frames in ({} commands, {} special, {} ignored), {} replies out "
                           "({} dropped, {} silenced, {} garbage frames added)\n",
                           s.time_s, s.frames_received, s.commands, s.special_frames, s.ignored_frames,
                           s.replies_sent, s.replies_dropped, s.replies_silenced, s.garbage_sent);
  std::cout << fmt::format("host {}engaged the motors{}; {} motors still in motor mode\n", s.engaged ? "" : "never ",
                           s.released ? fmt::format(", released them at {:.3f} s", s.released_at_s) : "",
                           s.motors_in_motor_mode);
  std::cout << fmt::format("final base position ({:+.4f}, {:+.4f}, {:+.4f}) m\n", q[0], q[1], q[2]);
  if (s.fell) {
    std::cout << fmt::format("FALL: '{}' touched the terrain at {:.3f} s while the host was in control\n",
                             s.fall_contact, s.fall_time_s);
    return 1;
  }
  std::cout << "only the feet touched the terrain while the host was in control\n";
  return 0;
}

}  // namespace

void add_emulate_verb(CLI::App& app, ExitCode& exit_code) {
  auto o = std::make_shared<EmulateOptions>();
  CLI::App* sub = app.add_subcommand("emulate", "Emulate the robot's motor boards on SLCAN ports, simulator behind");
  sub->add_option("ROBOT", o->robot, "robot config (.robot.yaml)")->required()->check(CLI::ExistingFile);
  sub->add_flag("--create-ptys", o->create_ptys, "make a pseudo-terminal per bus, linked at the bus's device path");
  sub->add_option("--slcan", o->slcan, "BUS=PATH: serve bus BUS on serial port PATH (e.g. one end of socat)");
  sub->add_option("--plan", o->plan, "start in the plan's first sample, on its terrain (default: standing, neutral pose)");
  sub->add_option("--duration", o->duration_s, "stop after this many seconds (default: at Ctrl-C)");
  sub->add_option("--sim-config", o->sim_config, "simulator config YAML (its terrain: replaces the plan's)");
  sub->add_option("--drop-rate", o->faults.drop_rate, "probability that a reply is lost")->check(CLI::Range(0.0, 1.0));
  sub->add_option("--garbage-rate", o->faults.garbage_rate, "probability that a garbage frame follows a reply")
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--delay-ms", o->delay_ms, "delay of every reply, ms")->check(CLI::NonNegativeNumber);
  sub->add_option("--silent-joint", o->faults.silent_joint, "this joint's motor stops answering...");
  sub->add_option("--silent-after", o->faults.silent_after_s, "...after this many seconds");
  sub->add_option("--seed", o->faults.seed, "seed of the fault generator");
  sub->callback([o, &exit_code] { exit_code.value = run_emulate(*o); });
}

}  // namespace aakd::cli
