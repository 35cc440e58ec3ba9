#pragma once
/// The robot configuration for execution over CAN (docs/robot.md): which bus and motor id drives each joint, how the
/// motor's output shaft maps to the joint (direction, zero offset, belt ratio), each motor type's MIT-protocol ranges,
/// the IMU and contact-switch frames, the safety settings and the real-time settings. Checked against the robot
/// model at load: every model joint is mapped exactly once, ids are unique per bus, joint limits fit the protocol.
///
///   const Model model = load_model(robot_config_model_path(file));
///   const RobotConfig config = load_robot_config(file, model);
///
/// Motor side vs joint side. The MIT protocol carries the values of the motor module's output shaft (after the
/// module's internal 6:1 planetary stage: the drivers' GR). A belt or linkage stage after the module (knee 2:1,
/// ankle and elbow 1.555:1) is not seen by the driver, so it is applied here:
///   q_joint   = direction · q_motor / belt_ratio + zero_offset
///   q̇_joint  = direction · q̇_motor / belt_ratio
///   τ_joint   = direction · τ_motor · belt_ratio
///   kp_motor  = kp_joint / belt_ratio²,  kd_motor = kd_joint / belt_ratio²
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "executor/can/mit_protocol.hpp"
#include "executor/controller.hpp"
#include "models/model.hpp"

namespace aakd {

/// How a bus is reached.
enum class BusInterface { kSlcan, kSocketCan };

struct BusConfig {
  std::string name;         ///< e.g. "right_leg"
  BusInterface interface = BusInterface::kSlcan;
  std::string device;       ///< SLCAN: serial device or pty path; SocketCAN: interface name ("can0")
  int bitrate = 1'000'000;  ///< CAN bit rate (SLCAN 'Sn'; SocketCAN: set with `ip link`, checked only by the kernel)
};

/// One joint's motor: where it is and how its output shaft maps to the joint (formulas in the file comment).
struct JointMotor {
  std::string joint;           ///< model joint name
  int joint_index = 0;         ///< model joint order
  std::size_t bus = 0;         ///< index into RobotConfig::buses
  std::uint32_t motor_id = 1;  ///< the driver's CAN_ID
  std::string motor_type;      ///< key into motor_types in the file
  MotorProtocol protocol;      ///< ranges of that motor type (motor output side)
  double direction = 1;        ///< +1 or −1: sign of the joint angle per motor angle
  double zero_offset_rad = 0;  ///< joint angle at motor angle 0
  double belt_ratio = 1;       ///< motor output turns per joint turn (> 0)
};

/// Joint-side limits the safety layer enforces before encoding (model limits narrowed by the protocol's ranges).
struct JointSafetyLimits {
  double lower_rad = 0, upper_rad = 0;  ///< commanded positions are kept in [lower, upper]
  double velocity_radps = 0;            ///< |q̇_des| bound; a measured |q̇| above over_speed_factor × this trips
  /// Bound on the torque the driver's PD law gives at the measured state, kp·(q_des − q) + kd·(q̇_des − q̇) + τ_ff
  /// (the model's effort, narrowed by the protocol's torque range).
  double torque_Nm = 0;
  double kp_max = 0, kd_max = 0;        ///< gain bounds (joint side)
  /// |τ_ff| bound: the protocol's torque range. It may exceed torque_Nm: τ_ff can cancel part of the PD torque.
  double feedforward_Nm = 0;
};

struct SafetySettings {
  /// Commanded positions stay this far (rad) inside the model's joint limits.
  double position_margin_rad = 0.02;
  /// A measured position beyond a model limit by more than this (rad) trips the safety layer.
  double position_trip_margin_rad = 0.1;
  /// A measured speed above this multiple of the velocity limit trips.
  double over_speed_factor = 1.5;
  /// A motor without a reply for this many consecutive ticks trips the watchdog (3: detected within 3 ticks).
  int max_missed_ticks = 3;
  /// Ticks in a row that start a whole period late (overruns) before the watchdog trips.
  int max_consecutive_overruns = 3;
  /// Fraction of the period after which commands whose replies are missing are sent once more (0 disables).
  double resend_fraction = 0.5;
  /// Joint damping after a fault or at the end (N·m·s/rad, joint side; kp = 0, τ_ff = 0) and how long (s).
  double damping_kd_Nms = 3.0;
  double damping_duration_s = 1.0;
  /// Ticks on which exit-motor-mode is sent to every motor (a frame lost on one tick is sent again on the next).
  int motor_off_repeats = 3;
  /// Pre-flight: how long to wait for every motor's first reply after enter-motor-mode (s).
  double preflight_timeout_s = 0.1;
  /// Pre-flight: each joint within this distance (rad) of the plan's start pose before the ramp.
  double start_pose_tolerance_rad = 0.5;
  /// Pre-flight: plausible bus voltage as the drivers report it (V). The Katz STM32 byte spans 0…40 V, so a 60 V
  /// bus reads 40 (saturated) on stock firmware: a low bound is what this check can really tell.
  double min_bus_voltage_V = 30;
  double max_bus_voltage_V = 63;
  /// Soft ramp to the start pose: duration (s) and joint-side gains reached at its end.
  double ramp_duration_s = 2.0;
  double ramp_kp = 100;
  double ramp_kd = 2;
};

struct RealtimeSettings {
  bool sched_fifo = true;  ///< try SCHED_FIFO (needs CAP_SYS_NICE or an rtprio limit); a note when refused
  int priority = 80;       ///< SCHED_FIFO priority 1…99
  bool lock_memory = true; ///< try mlockall(MCL_CURRENT | MCL_FUTURE); a note when refused
};

/// Foot contact switches on CAN, layout "aakd-contacts/1": one standard frame at `id`, DLC = ceil(n_foot / 8),
/// bit i (byte i / 8, bit i % 8) = foot contact i in Model::foot_contacts() order, 1 = closed.
struct ContactSwitchConfig {
  bool present = false;
  std::size_t bus = 0;
  std::uint32_t id = 0x110;
};

/// The aakd-contacts/1 frame for `closed` (one flag per foot contact, at most 64).
CanFrame contact_switch_frame(const std::vector<bool>& closed, std::uint32_t id);
/// Decodes an aakd-contacts/1 frame into `closed` (its size says how many feet). False, `closed` untouched, when
/// the frame has the wrong DLC or is extended or remote.
bool decode_contact_switch_frame(const CanFrame& frame, std::vector<bool>& closed);

struct ImuConfig {
  bool present = false;
  std::size_t bus = 0;
  std::uint32_t base_id = 0x100;  ///< layout aakd-imu/1 (executor/can/imu.hpp): ids base … base + 2
};

struct RobotConfig {
  std::filesystem::path file;               ///< where it was read from (for messages)
  std::string name;                         ///< must equal the model's name
  std::filesystem::path model_urdf;         ///< resolved relative to the file
  double control_period_s = kDefaultControlPeriod_s;
  std::vector<BusConfig> buses;
  std::vector<JointMotor> motors;           ///< dim n, model joint order
  std::vector<JointSafetyLimits> limits;    ///< dim n, model joint order
  ImuConfig imu;
  ContactSwitchConfig contacts;
  SafetySettings safety;
  RealtimeSettings realtime;
};

/// The `model:` field of a robot config, resolved relative to the file (to load the model before the config).
std::filesystem::path robot_config_model_path(const std::filesystem::path& file);
/// Reads and checks a robot config; throws InputError naming file, line and field.
RobotConfig load_robot_config(const std::filesystem::path& file, const Model& model);
/// The same from YAML text (`name` stands for the file in messages; `model:` is resolved against its folder).
RobotConfig parse_robot_config(const std::string& yaml_text, const std::string& name, const Model& model);

// ---- joint ↔ motor (formulas in the file comment) ----

inline double joint_position(const JointMotor& m, double motor_rad) {
  return m.direction * motor_rad / m.belt_ratio + m.zero_offset_rad;
}
inline double motor_position(const JointMotor& m, double joint_rad) {
  return m.direction * (joint_rad - m.zero_offset_rad) * m.belt_ratio;
}
inline double joint_velocity(const JointMotor& m, double motor_radps) { return m.direction * motor_radps / m.belt_ratio; }
inline double motor_velocity(const JointMotor& m, double joint_radps) { return m.direction * joint_radps * m.belt_ratio; }
inline double joint_torque(const JointMotor& m, double motor_Nm) { return m.direction * motor_Nm * m.belt_ratio; }
inline double motor_torque(const JointMotor& m, double joint_Nm) { return m.direction * joint_Nm / m.belt_ratio; }

/// A joint-side command as the motor's MIT command (position, velocity, gains, torque at the motor output).
MotorCommand to_motor_command(const JointMotor& m, const JointCommand& c);
/// A decoded MIT command back on the joint side (the emulator).
JointCommand to_joint_command(const JointMotor& m, const MotorCommand& c);

}  // namespace aakd
