#pragma once
/// The safety layer of the robot backend, as pure logic (no I/O, no clock: times are passed in), so that every rule
/// is unit-tested with virtual clocks (tests/robot/test_safety.cpp). docs/robot.md describes the whole sequence:
///
///   preflight ──(every motor replied, positions within limits and near the start pose, bus voltage plausible)──►
///   ramp (soft ramp to the start pose) ──► running (the controller) ──(fault, signal, e-stop, end of run)──►
///   damping (kp = 0, kd = damping_kd for damping_duration_s) ──► motor_off (exit motor mode, repeated) ──► done
///
/// A pre-flight failure goes straight to motor_off: nothing has moved yet, the motors only hold zero torque.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

#include "executor/controller.hpp"
#include "executor/robot/robot_config.hpp"

namespace aakd {

enum class SafetyState : int { kPreflight = 0, kRamp, kRunning, kDamping, kMotorOff, kDone };
/// Names, in state order (the log's phase names).
inline constexpr std::string_view kSafetyStateNames[] = {"preflight", "ramp", "running", "damping", "motor_off", "done"};
std::string_view to_string(SafetyState state);

/// Why the run stopped.
enum class StopReason {
  kNone,
  kCompleted,        ///< the controller finished or the duration elapsed
  kPreflightFailed,  ///< a pre-flight check failed
  kMissedReplies,    ///< a motor missed max_missed_ticks replies in a row
  kStaleData,        ///< no IMU sample (or contact-switch frame) for max_missed_ticks ticks
  kOverruns,         ///< max_consecutive_overruns ticks in a row started a period late
  kLimitExceeded,    ///< a measured position or speed beyond its trip bound
  kSignal,           ///< SIGINT or SIGTERM
  kEStop,            ///< the e-stop input
};
std::string_view to_string(StopReason reason);

// ---- limits before encoding ----

/// What limit_command changed; bits.
enum LimitFlag : std::uint32_t {
  kLimitNone = 0,
  kLimitPosition = 1u << 0,   ///< q_des moved into [lower, upper]
  kLimitVelocity = 1u << 1,   ///< q̇_des clamped to ±velocity
  kLimitTorque = 1u << 2,     ///< τ_ff moved: the PD law's torque at the measured state kept within ±torque
  kLimitGain = 1u << 3,       ///< kp or kd clamped to [0, max], or softened to keep the torque within ±torque
  kLimitNonFinite = 1u << 4,  ///< a NaN/inf field replaced: NaN q_des → kp = 0 (no target), others → 0
};

/// Clamps a joint-side command to the joint's limits in place; returns LimitFlag bits of what changed.
///
/// The drivers run the PD law themselves, so the torque bound applies to what the law gives at the measured state
/// (`q_rad`, `qd_radps`: the last reply), τ = kp·(q_des − q) + kd·(q̇_des − q̇) + τ_ff, not to τ_ff alone: bounding
/// τ_ff alone would let the gains ask for any torque up to the drivers' flash current limit, and would undo a
/// controller's τ_ff that cancels part of a large PD term. τ_ff is moved to bring τ within ±torque_Nm (staying within
/// ±feedforward_Nm); when that is not enough, kp and kd are scaled down so that τ is exactly at the bound.
std::uint32_t limit_command(JointCommand& command, const JointSafetyLimits& limits, double q_rad, double qd_radps);

/// Measured state against the trip bounds: position beyond the model limits (the commanded range widened by
/// position_margin_rad) by more than position_trip_margin_rad, or |q̇| above over_speed_factor × the velocity limit.
/// Returns a message naming the joint, or nullopt.
std::optional<std::string> check_measured_state(const RobotConfig& config, const Eigen::VectorXd& q_joint,
                                                const Eigen::VectorXd& qd_joint);

// ---- watchdog ----

struct WatchdogTrip {
  StopReason reason = StopReason::kNone;
  int motor = -1;  ///< the motor (model joint index) for kMissedReplies
  std::string detail;
};

/// Counts, per motor, the consecutive ticks without a reply, and the consecutive overrun ticks. A motor that stops
/// answering at tick k trips at the end of tick k + max_missed_ticks − 1 (within max_missed_ticks ticks).
class Watchdog {
 public:
  Watchdog(const std::vector<std::string>& motor_names, int max_missed_ticks, int max_consecutive_overruns);

  /// Call once per tick after its reply window. `replied[i]`: motor i answered in this tick.
  std::optional<WatchdogTrip> end_tick(const std::vector<bool>& replied, bool overrun);
  int missed_in_a_row(int motor) const { return missed_[motor]; }
  std::uint64_t missed_total() const { return missed_total_; }

 private:
  std::vector<std::string> names_;
  int max_missed_;
  int max_overruns_;
  std::vector<int> missed_;
  int overruns_in_a_row_ = 0;
  std::uint64_t missed_total_ = 0;
};

// ---- pre-flight and the soft ramp ----

/// What a motor reported before the run.
struct PreflightReading {
  bool replied = false;
  double q_joint = 0;                 ///< rad
  std::optional<double> bus_voltage;  ///< V, when the firmware reports it
};

/// Every pre-flight problem, one message each (empty: go): silent motors, positions beyond the model's limits by more
/// than position_trip_margin_rad or farther than
/// start_pose_tolerance_rad from `start_pose` (dim n), bus voltage outside [min, max] (median of the reports).
std::vector<std::string> preflight_problems(const RobotConfig& config, std::span<const PreflightReading> readings,
                                            const Eigen::VectorXd& start_pose);

/// The soft ramp's command at `t_s` after its start: the target moves from q_from to q_to along a smoothstep
/// (zero velocity at both ends) while kp and kd rise linearly from 0 to ramp_kp, ramp_kd.
JointCommand ramp_command(double q_from, double q_to, double t_s, const SafetySettings& settings);

/// Pure joint damping: kp = 0, τ_ff = 0, kd = damping_kd_Nms.
JointCommand damping_command(const SafetySettings& settings);

// ---- the state machine ----

class SafetySupervisor {
 public:
  explicit SafetySupervisor(const SafetySettings& settings);

  /// Starts pre-flight at `now_s`.
  void begin(double now_s);
  /// Pre-flight passed: the ramp starts.
  void preflight_passed(double now_s);
  /// Requests a stop. The first reason is kept; from pre-flight it goes to motor_off, from ramp or running to
  /// damping; in damping, motor_off or done it changes nothing.
  void stop(StopReason reason, const std::string& detail, double now_s);
  /// Time-driven transitions, once at the start of every tick: pre-flight timeout, ramp → running, damping →
  /// motor_off, motor_off → done after motor_off_repeats ticks of motor_off_sent().
  void advance(double now_s);
  /// The backend sent exit-motor-mode to every motor in this tick (motor_off lasts motor_off_repeats such ticks).
  void motor_off_sent() { ++motor_off_ticks_; }

  SafetyState state() const { return state_; }
  StopReason reason() const { return reason_; }
  const std::string& detail() const { return detail_; }
  /// Seconds since the current state began.
  double time_in_state(double now_s) const { return now_s - state_since_s_; }
  /// When the stop was requested (NaN before).
  double stop_time() const { return stop_time_s_; }

 private:
  void enter(SafetyState state, double now_s);
  SafetySettings settings_;
  SafetyState state_ = SafetyState::kPreflight;
  double state_since_s_ = 0;
  int motor_off_ticks_ = 0;
  StopReason reason_ = StopReason::kNone;
  std::string detail_;
  double stop_time_s_;
};

}  // namespace aakd
