#pragma once
/// The "MIT mode" motor CAN protocol (Ben Katz motor controller, SPIne, CubeMars AK): command frames, reply frames,
/// the three special frames, and the fixed-point conversions, bit-exact with the firmware (float32, truncation).
/// Protocol facts and sources: ../shared/reference/can-protocol.md; user documentation: docs/can.md.
///
///   MotorProtocol motor = spine_protocol();                 // or read_motor_protocol(yaml) from a robot config
///   EncodedCommand c = encode_command({p, v, kp, kd, t}, motor.ranges, motor_id);
///   transport.send(c.frame);                               // c.flags says what was clamped / replaced
///   if (auto r = decode_reply(frame, motor)) use(r->position_rad, r->velocity_radps, r->effort);
///
/// Guarantee: encode_command never returns one of the special frames (enter/exit motor mode, set zero), whatever its
/// input; see avoid_special_frame() in mit_protocol.cpp for the argument and tests/can/test_mit_protocol.cpp.
#include <cstdint>
#include <optional>

#include "executor/can/can_frame.hpp"

namespace aakd {

class YamlMap;

/// A closed interval [min, max] in SI units, the span a fixed-point field is spread over.
struct ValueRange {
  double min = 0;
  double max = 0;
};

/// The ranges a motor driver's firmware maps its fixed-point fields to. They differ between firmwares and settings
/// (Katz STM32 torque is ±I_MAX·KT·GR, CubeMars velocity ±30 or ±65 rad/s), so they come from configuration.
struct MotorRanges {
  ValueRange position_rad{-12.5, 12.5};     ///< p_des and reply position (16 bits), output side, multi-turn
  ValueRange velocity_radps{-65.0, 65.0};   ///< v_des and reply velocity (12 bits)
  ValueRange kp_Nm_per_rad{0.0, 500.0};     ///< position gain (12 bits)
  ValueRange kd_Nms_per_rad{0.0, 5.0};      ///< velocity gain (12 bits)
  ValueRange torque_Nm{-18.0, 18.0};        ///< feed-forward torque command (12 bits)
  ValueRange reply_effort{-18.0, 18.0};     ///< reply torque (N·m) or current (A), per firmware (12 bits)
};

/// Which firmware's reply layout a motor speaks (the command layout is common to all of them).
enum class DriverFirmware {
  kSpine,      ///< SPIne / mbed-era Katz: reply DLC 6, torque over ±T_MAX
  kKatzStm32,  ///< bgkatz/motorcontrol (STM32): reply DLC 7, byte 6 = voltage over 0…40 V
  kCubeMars,   ///< CubeMars AK manual: reply DLC ≥ 7, byte 6 = temperature + 40 °C, effort = current (A)
};

/// Everything needed to talk to one motor type.
struct MotorProtocol {
  DriverFirmware firmware = DriverFirmware::kSpine;
  MotorRanges ranges;
  std::uint32_t master_id = 0;  ///< standard id the motors reply with (CAN_MASTER, default 0)
};

/// SPIne / Mini Cheetah defaults: P ±12.5, V ±65, KP 0…500, KD 0…5, T ±18 (reply torque over ±18).
MotorProtocol spine_protocol();
/// bgkatz/motorcontrol defaults with its torque range ±i_max·kt·gear_ratio (the firmware's I_MAX, KT, GR).
MotorProtocol katz_stm32_protocol(double i_max_A, double kt_Nm_per_A, double gear_ratio);
/// The CubeMars AK manual's example: P ±12.5, V ±30, T ±18, KP 0…500, KD 0…5, current over ±i_max_A.
MotorProtocol cubemars_protocol(double i_max_A);

/// Reads a motor-type block from a config file:
///   firmware: spine | katz_stm32 | cubemars     (required)
///   master_id: 0                                 (optional)
///   position: [-12.5, 12.5]   velocity: [-65, 65]   kp: [0, 500]   kd: [0, 5]   torque: [-18, 18]
///   reply_effort: [-18, 18]                      (each optional: the firmware's defaults, reply_effort = torque;
///                                                 katz_stm32 requires torque, cubemars requires reply_effort)
/// Throws InputError naming the file, line and field for unknown keys, min >= max or non-finite bounds.
MotorProtocol read_motor_protocol(YamlMap& map);

/// Fixed-point widths of the MIT-mode fields.
inline constexpr int kPositionBits = 16;
inline constexpr int kVelocityBits = 12;
inline constexpr int kGainBits = 12;
inline constexpr int kTorqueBits = 12;
inline constexpr int kVoltageBits = 8;  ///< Katz STM32 reply byte 6

/// Voltage range of the Katz STM32 reply's byte 6 (VB_MIN, VB_MAX).
inline constexpr ValueRange kReplyVoltageRange_V{0.0, 40.0};
/// CubeMars reply byte 6 is the temperature plus this offset.
inline constexpr double kCubeMarsTemperatureOffset_C = 40.0;

/// Firmware float_to_uint: clamps x to the range, then trunc((x − min)·(2^bits − 1)/(max − min)) in float32.
/// NaN maps to 0 here; encode_command replaces non-finite inputs before they get here.
std::uint32_t quantise(double x, ValueRange range, int bits);
/// Firmware uint_to_float: u·(max − min)/(2^bits − 1) + min, in float32.
double dequantise(std::uint32_t u, ValueRange range, int bits);
/// Size of one quantum, (max − min)/(2^bits − 1).
double quantum(ValueRange range, int bits);

// ---- commands ----

/// One MIT-mode command: τ = kp·(p_des − θ) + kd·(v_des − ω) + τ_ff at the motor output.
struct MotorCommand {
  double position_rad = 0;
  double velocity_radps = 0;
  double kp_Nm_per_rad = 0;
  double kd_Nms_per_rad = 0;
  double torque_ff_Nm = 0;
};

/// What encode_command had to change; bits of `EncodedCommand::flags`.
enum CommandFlag : std::uint32_t {
  kCommandExact = 0,
  kPositionClamped = 1u << 0,
  kVelocityClamped = 1u << 1,
  kKpClamped = 1u << 2,
  kKdClamped = 1u << 3,
  kTorqueClamped = 1u << 4,
  /// A non-finite field (NaN or ±inf) was replaced by a value that adds no torque: NaN p_des → kp = 0 (the position
  /// term is switched off), NaN v_des → v_des = 0 (pure damping), NaN kp/kd/τ_ff → 0.
  kPositionNonFinite = 1u << 5,
  kVelocityNonFinite = 1u << 6,
  kKpNonFinite = 1u << 7,
  kKdNonFinite = 1u << 8,
  kTorqueNonFinite = 1u << 9,
  /// The packed command equalled a special frame; τ_ff was lowered to the code just below the special band (at most
  /// 3 torque quanta, towards less torque). See kSpecialTorqueCodeFirst.
  kSpecialFrameAvoided = 1u << 10,
};

struct EncodedCommand {
  CanFrame frame;           ///< standard id = motor id, DLC 8; never a special frame
  std::uint32_t flags = 0;  ///< CommandFlag bits
};

/// Packs a command for motor `motor_id` (1…0x7FF, not the master id). Clamps each field to its range, replaces
/// non-finite fields by safe values, and never produces a special frame (all flagged in the result).
EncodedCommand encode_command(const MotorCommand& command, const MotorRanges& ranges, std::uint32_t motor_id);

/// Unpacks a command frame as the firmware does (for the motor emulator and tests). Nullopt when the frame is not a
/// DLC-8 standard data frame or is a special frame.
std::optional<MotorCommand> decode_command(const CanFrame& frame, const MotorRanges& ranges);

// ---- special frames ----

enum class SpecialCommand : std::uint8_t {
  kEnterMotorMode = 0xFC,
  kExitMotorMode = 0xFD,
  kSetZero = 0xFE,  ///< acted on by the Katz firmware only in menu mode (send kExitMotorMode first)
};

/// The torque codes whose packing, with every other field at its maximum, is a special frame (FFC, FFD, FFE).
inline constexpr std::uint32_t kSpecialTorqueCodeFirst = 0xFFC;
inline constexpr std::uint32_t kSpecialTorqueCodeLast = 0xFFE;

/// FF FF FF FF FF FF FF {FC|FD|FE}, standard id = motor id.
CanFrame make_special_frame(SpecialCommand command, std::uint32_t motor_id);
/// Which special frame this is, if any (DLC 8, standard id, data pattern; any id).
std::optional<SpecialCommand> special_command_of(const CanFrame& frame);

// ---- replies ----

/// A motor's state report.
struct MotorReply {
  std::uint8_t motor_id = 0;
  double position_rad = 0;    ///< output side, multi-turn
  double velocity_radps = 0;  ///< output side
  double effort = 0;          ///< N·m (SPIne, Katz STM32) or A (CubeMars), over ranges.reply_effort
  /// Katz STM32 byte 6 (0…40 V): v_bus in the RX-interrupt path, v_max − v_ref in the active TIM1 path.
  std::optional<double> voltage_V;
  std::optional<double> temperature_C;  ///< CubeMars byte 6 − 40 °C
};

/// Reply frame length per firmware.
int reply_length(DriverFirmware firmware);

/// Packs a reply as the motor would (for the emulator): standard id = protocol.master_id, DLC per firmware, values
/// clamped to their ranges. A missing voltage/temperature for the firmware that sends one is encoded as the range min.
CanFrame encode_reply(const MotorReply& reply, const MotorProtocol& protocol);

/// Unpacks a reply. Nullopt (the caller counts it as garbage) unless the frame is a standard data frame with id
/// protocol.master_id and the firmware's length.
std::optional<MotorReply> decode_reply(const CanFrame& frame, const MotorProtocol& protocol);

}  // namespace aakd
