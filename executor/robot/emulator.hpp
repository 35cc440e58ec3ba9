#pragma once
/// A motor-board emulator: the robot's motor drivers, IMU and contact switches as CAN nodes, with the simulator
/// (executor/sim/) behind them computing the robot's motion from the commands they receive. It answers like the
/// Katz/SPIne firmware: a reply to every frame (special frames included), enter/exit motor mode, the driver's CAN
/// timeout (commands zeroed after 25 ms without one), and it can inject faults: dropped replies, delayed replies,
/// garbage frames, a motor that stops answering. docs/robot.md has the details.
///
///   MotorBoardEmulator emu(config, model, actuators, {.q0 = q_stand});
///   serve_emulator(emu, device_buses, [&] { return stop_requested; });   // real time, SLCAN device role or virtual
///   // or in lockstep with the backend: serve_emulator_once(emu, device_buses, t)  (tests, virtual clock)
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "executor/can/transport.hpp"
#include "executor/robot/robot_config.hpp"
#include "executor/sim/sim_config.hpp"
#include "models/actuators.hpp"

namespace aakd {

class Simulator;
class SensorModel;

struct EmulatorFaults {
  double drop_rate = 0;      ///< probability that a reply is not sent (the frame is lost)
  double garbage_rate = 0;   ///< probability that a random frame, matching nothing on the bus, follows a reply
  double reply_delay_s = 0;  ///< every reply (and sensor frame) leaves this much later
  std::string silent_joint;  ///< the motor of this joint stops answering at silent_after_s (empty: none)
  double silent_after_s = 0; ///< emulator time
  std::uint64_t seed = 1;    ///< of the fault generator: the same frames give the same faults
};

struct EmulatorOptions {
  Eigen::VectorXd q0;           ///< dim nq: the robot's initial configuration (e.g. the plan's first sample)
  Eigen::VectorXd v0;           ///< dim nv; empty: at rest
  SimConfig sim;                ///< physics (the defaults: flat ground, actuators in the loop, no sensor noise)
  EmulatorFaults faults;
  double sensor_period_s = 0.002;  ///< IMU and contact-switch frames, s
  double can_timeout_s = 0.025;    ///< the drivers' CAN_TIMEOUT: commands zeroed after this long without one
  /// A gantry holds the robot still at q0 (the physics waits) until the host has finished its soft ramp: every
  /// motor in motor mode with kp ≥ kGantryReleaseFraction · safety.ramp_kp. As in the lab, where a robot is not
  /// left standing on zero torque while the host starts up. False: the physics runs from the start.
  bool gantry = true;
};

/// Fraction of the ramp's final kp at which the gantry lets go (the decoded kp is quantised, truncated).
inline constexpr double kGantryReleaseFraction = 0.95;

struct EmulatorSummary {
  double time_s = 0;                ///< emulator (simulation) time
  std::uint64_t frames_received = 0;
  std::uint64_t commands = 0;       ///< regular MIT commands decoded
  std::uint64_t special_frames = 0; ///< enter / exit motor mode, set zero
  std::uint64_t ignored_frames = 0; ///< frames for no motor of this emulator
  std::uint64_t replies_sent = 0;
  std::uint64_t replies_dropped = 0;
  std::uint64_t replies_silenced = 0;  ///< not sent by the silent motor
  std::uint64_t garbage_sent = 0;
  /// The host engaged the motors (some command with kp > 0) and later released all of them (every motor out of
  /// motor mode or commanded kp = 0 and τ_ff = 0 as decoded, within a protocol quantum: damping or off), at this time.
  bool engaged = false;
  bool on_gantry = true;            ///< still held (EmulatorOptions::gantry)
  double gantry_release_s = 0;      ///< emulator time the gantry let go
  bool released = false;
  double released_at_s = 0;
  /// A collision point (knee, hand, head, torso) touched the terrain while the host was in control (before release).
  bool fell = false;
  std::string fall_contact;
  double fall_time_s = 0;
  int motors_in_motor_mode = 0;
};

class MotorBoardEmulator {
 public:
  struct BusFrame {
    std::size_t bus = 0;  ///< index in config.buses
    CanFrame frame;
  };

  /// `config`, `model` and `actuators` must outlive the emulator.
  MotorBoardEmulator(const RobotConfig& config, const Model& model, const ActuatorSet& actuators,
                     EmulatorOptions options);
  ~MotorBoardEmulator();

  /// A frame the host sent on `bus` at emulator time `now_s`: updates the motor and queues its reply.
  void on_frame(std::size_t bus, const CanFrame& frame, double now_s);
  /// Steps the physics up to `t_s` with the motors' current commands; queues sensor frames every sensor period.
  void advance_to(double t_s);
  /// Appends the queued frames due by `now_s` to `out`, in the order they fall due.
  void take_due(double now_s, std::vector<BusFrame>& out);
  /// When the next queued frame falls due (+inf when none).
  double next_due_s() const;

  const EmulatorSummary& summary() const { return summary_; }
  const Simulator& simulator() const { return *sim_; }

 private:
  struct Motor {
    bool motor_mode = false;
    JointCommand command;         ///< joint side, as decoded
    double last_command_s = -1e9;
  };
  /// The torque motor j's driver applies now for `command` (joint side), as a pure torque for the simulator: its PD
  /// law at the present state, capped like the firmware's current loop at I_MAX, i.e. at the protocol's torque range
  /// (±I_MAX·KT·GR). The actuator's own envelope applies after it, in the simulator.
  JointCommand driver_output(int j, const JointCommand& command) const;
  void queue(std::size_t bus, const CanFrame& frame, double due_s);
  CanFrame garbage_frame(std::size_t bus);
  void queue_sensor_frames(double now_s);
  void update_release(double now_s);

  const RobotConfig& config_;
  const Model& model_;
  EmulatorOptions options_;
  std::unique_ptr<Simulator> sim_;
  std::unique_ptr<SensorModel> sensors_;
  std::vector<Motor> motors_;
  std::vector<JointCommand> sim_commands_;
  std::vector<std::vector<int>> motor_by_id_;  ///< per bus: joint index by motor id, −1 for none
  std::vector<std::vector<bool>> id_used_;     ///< per bus: ids some node uses (garbage avoids them)
  int silent_motor_ = -1;
  std::vector<std::pair<double, BusFrame>> queue_;  ///< (due time, frame), kept sorted by due time (stable)
  double next_sensor_s_ = 0;
  double sim_offset_s_ = 0;  ///< emulator time = simulation time + this (the time spent on the gantry)
  std::uint8_t imu_sequence_ = 0;
  std::mt19937_64 rng_;
  EmulatorSummary summary_;
};

/// One lockstep round at emulator time `t_s` on the device side of the buses (config.buses order): advance the
/// physics to t, take every frame the host sent, send every frame due.
void serve_emulator_once(MotorBoardEmulator& emulator, CanBusGroup& device_buses, double t_s);

/// Serves the emulator in real time (emulator time = monotonic seconds since the call) until `stop()` is true,
/// checked at least every millisecond.
void serve_emulator(MotorBoardEmulator& emulator, CanBusGroup& device_buses, const std::function<bool()>& stop);

}  // namespace aakd
