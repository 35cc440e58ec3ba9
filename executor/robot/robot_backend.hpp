#pragma once
/// The robot backend: any Controller (executor/controller.hpp) on the real robot over CAN, at 500 Hz, behind the
/// safety layer (executor/robot/safety.hpp), with every command and reply logged in the trajectory format.
/// docs/robot.md has the whole story; the CLI entry is run_on_robot().
///
/// One tick (period = config.control_period_s, absolute deadlines on CLOCK_MONOTONIC):
///   1. the frames that arrived since the last tick are decoded (motor replies, IMU, contact switches; anything
///      else is counted as garbage and ignored);
///   2. the watchdog closes the last tick (missed replies, stale IMU, overruns); signals and the e-stop are checked;
///   3. the safety state decides the commands: pre-flight (enter motor mode, zero torque), ramp, the controller,
///      damping, or exit motor mode; every command is limited (safety.hpp) before it is encoded;
///   4. one command per motor is sent; its reply is awaited until the next deadline, and a command whose reply is
///      missing at resend_fraction of the period is sent once more (a lost frame then costs no tick);
///   5. the tick is logged: readings, the commands as sent (joint side), reply ages, loop timing, safety state.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "executor/can/imu.hpp"
#include "executor/can/transport.hpp"
#include "executor/controller.hpp"
#include "executor/robot/robot_config.hpp"
#include "executor/robot/rt_loop.hpp"
#include "executor/robot/safety.hpp"
#include "trajectories/trajectory.hpp"

namespace aakd {

class TrajectoryLogWriter;

struct RobotRunOptions {
  /// dim n: joint angles the ramp goes to and the pre-flight compares with (the plan's first sample).
  Eigen::VectorXd start_pose;
  /// Seconds of controller time after the ramp; ≤ 0: until the controller reports finished().
  double duration_s = 0;
  bool stop_when_finished = true;
  std::filesystem::path log_path;  ///< trajectory log (.csv, must not exist); empty: no log
  std::string producer = "aakd execute --robot";
  std::map<std::string, std::string> notes;  ///< into the log's metadata
  /// Polled every tick; true means the e-stop input is pressed (a GPIO, a joystick button, a file...).
  std::function<bool()> estop;
  bool handle_signals = true;  ///< SIGINT/SIGTERM start the safe stop (run_on_robot only)
};

struct RobotRunResult {
  StopReason reason = StopReason::kNone;
  std::string detail;                        ///< the fault's message (joint, counts), or pre-flight problems
  std::vector<std::string> preflight_problems;
  SafetyState final_state = SafetyState::kPreflight;
  double stop_time_s = 0;      ///< backend clock when the stop began (damping or motor-off)
  double running_time_s = 0;   ///< seconds the controller ran
  int ticks = 0;
  TickTimingSummary timing;    ///< real-time runs only
  RealtimeStatus realtime;     ///< real-time runs only
  std::uint64_t garbage_frames = 0;   ///< frames that were neither a reply, an IMU nor a contact frame, plus the
                                      ///< transports' own garbage (malformed SLCAN lines)
  std::uint64_t missed_replies = 0;   ///< motor-ticks without a reply
  std::uint64_t resent_commands = 0;
  std::uint64_t limited_commands = 0; ///< commands the limits changed
  int log_samples = 0;
  /// True when the run ended as planned (controller done or duration elapsed) and reached motor-off.
  bool completed() const { return reason == StopReason::kCompleted && final_state == SafetyState::kDone; }
};

/// The per-tick logic, without a clock of its own: run_on_robot drives it in real time, run_lockstep on a virtual
/// clock (tests, dry run).
class RobotBackend {
 public:
  /// The buses in `buses` are in config.buses order. `config`, `model`, `buses` and `controller` must outlive it.
  RobotBackend(const RobotConfig& config, const Model& model, CanBusGroup& buses, Controller& controller,
               const RobotRunOptions& options);
  ~RobotBackend();

  /// Starts pre-flight at `now_s` (backend clock, seconds).
  void begin(double now_s);
  /// One tick: closes the previous one, decides and sends this tick's frames, logs. `missed_periods` > 0 marks an
  /// overrun; `external_stop` is a signal or e-stop seen by the driver.
  void tick(double now_s, int missed_periods, std::optional<StopReason> external_stop, double wake_latency_s = 0);
  /// Handles one received frame.
  void on_frame(std::size_t bus, const CanFrame& frame, double now_s);
  /// Every motor that was sent a command in this tick has answered.
  bool replies_complete() const { return replies_pending_ == 0; }
  /// Sends this tick's command again to the motors that have not answered (once per tick).
  void resend_missing();
  bool done() const { return supervisor_.state() == SafetyState::kDone; }
  /// Finishes the log (complete, with the end reason) and returns the result.
  RobotRunResult finish();

  SafetyState state() const { return supervisor_.state(); }
  const SensorReadings& readings() const { return readings_; }
  /// The commands of this tick, joint side, after the limits (dim n).
  const std::vector<JointCommand>& commands() const { return commands_; }

 private:
  void close_tick(bool overrun, double now_s);
  void decide(double now_s);
  void send_commands();
  void send_special(SpecialCommand command);
  void log_tick(double now_s, double wake_latency_s, int missed_periods);
  std::uint64_t transport_garbage() const;

  const RobotConfig& config_;
  const Model& model_;
  CanBusGroup& buses_;
  Controller& controller_;
  RobotRunOptions options_;
  SafetySupervisor supervisor_;
  Watchdog watchdog_;
  ImuCanDecoder imu_;
  int n_ = 0;
  /// Per bus: motor (joint index) by CAN id in byte 0 of a reply, −1 for none (kMaxStandardId + 1 entries).
  std::vector<std::vector<int>> motor_by_id_;

  // Per-tick state.
  SensorReadings readings_;
  Eigen::VectorXd tau_joint_;              ///< reply torque, joint side, dim n
  std::vector<std::optional<double>> voltage_;  ///< last reported voltage per motor
  std::vector<bool> replied_;              ///< in this tick
  std::vector<bool> ever_replied_;
  std::vector<double> last_reply_s_;
  std::vector<bool> sent_;                 ///< a frame went to this motor in this tick
  std::vector<CanFrame> frames_;           ///< this tick's frame per motor (for resending)
  std::vector<JointCommand> commands_;
  std::vector<JointCommand> controller_commands_;
  Eigen::VectorXd ramp_from_;
  int replies_pending_ = 0;
  bool resent_ = false;
  bool started_controller_ = false;
  bool first_tick_ = true;
  double begin_s_ = 0;
  double last_imu_s_ = 0, last_contacts_s_ = 0;
  std::uint32_t tick_limit_flags_ = 0;
  std::uint64_t garbage_ = 0, resent_count_ = 0, limited_count_ = 0;
  std::vector<std::string> preflight_problems_;
  double running_since_s_ = 0, running_time_s_ = 0;
  int ticks_ = 0;
  std::vector<double> voltage_scratch_;   ///< for the median, reserved for n
  TrajectorySample log_sample_;           ///< the row being logged, sized once
  std::unique_ptr<TrajectoryLogWriter> log_;
};

/// Opens the configured buses (SLCAN or SocketCAN), in config.buses order. Throws InputError naming the bus.
CanBusGroup open_robot_buses(const RobotConfig& config);

/// Runs `controller` on the robot in real time on `buses` (config.buses order): pre-flight, ramp, the run, and the
/// safe stop, with SCHED_FIFO/mlockall as configured. Returns when the motors are off.
RobotRunResult run_on_robot(const RobotConfig& config, const Model& model, CanBusGroup& buses, Controller& controller,
                            const RobotRunOptions& options);
/// The same on the buses of the config (open_robot_buses).
RobotRunResult run_on_robot(const RobotConfig& config, const Model& model, Controller& controller,
                            const RobotRunOptions& options);

/// Drives a backend on a virtual clock (no sleeping, deterministic). Each tick at time t: serve(t) lets the devices
/// on the other side of the buses advance to t and answer; the backend drains the host buses, ticks, serve(t),
/// drains again, and resends once if replies are missing. Stops when the backend is done or after max_ticks.
RobotRunResult run_lockstep(RobotBackend& backend, CanBusGroup& host_buses, double period_s,
                            const std::function<void(double t_s)>& serve, int max_ticks,
                            const std::function<std::optional<StopReason>(double t_s)>& external_stop = {});

/// `--dry-run`: runs the controller against ideal motors (each reply is the last commanded position and velocity,
/// 48 V) on a virtual clock and writes every frame that would be sent, one line each, to `out`: the tick time,
/// the safety state, bus, id, the bytes, and what they mean on the joint side. `print_every` > 1 prints one
/// tick in that many (state changes are always printed).
RobotRunResult dry_run_on_robot(const RobotConfig& config, const Model& model, Controller& controller,
                                const RobotRunOptions& options, std::ostream& out, int print_every = 1);

}  // namespace aakd
