#include "executor/can/mit_protocol.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "models/error.hpp"
#include "models/yaml.hpp"

namespace aakd {
namespace {

constexpr std::size_t kCommandLength = 8;
constexpr std::uint8_t kSpecialFill = 0xFF;  // bytes 0…6 of every special frame

std::uint32_t max_code(int bits) { return (1u << bits) - 1u; }

/// Clamps to the range and reports whether it had to.
double clamp_to(double x, ValueRange r, bool& clamped) {
  const double y = std::clamp(x, r.min, r.max);
  clamped = (y != x);
  return y;
}

/// The codes of one command, before packing.
struct CommandCodes {
  std::uint32_t p, v, kp, kd, t;
};

CanFrame pack(const CommandCodes& c, std::uint32_t motor_id) {
  CanFrame f;
  f.id = motor_id;
  f.dlc = kCommandLength;
  f.data[0] = static_cast<std::uint8_t>(c.p >> 8);
  f.data[1] = static_cast<std::uint8_t>(c.p & 0xFF);
  f.data[2] = static_cast<std::uint8_t>(c.v >> 4);
  f.data[3] = static_cast<std::uint8_t>(((c.v & 0xF) << 4) | (c.kp >> 8));
  f.data[4] = static_cast<std::uint8_t>(c.kp & 0xFF);
  f.data[5] = static_cast<std::uint8_t>(c.kd >> 4);
  f.data[6] = static_cast<std::uint8_t>(((c.kd & 0xF) << 4) | (c.t >> 8));
  f.data[7] = static_cast<std::uint8_t>(c.t & 0xFF);
  return f;
}

CommandCodes unpack(const CanFrame& f) {
  const auto& d = f.data;
  return {static_cast<std::uint32_t>(d[0]) << 8 | d[1],
          static_cast<std::uint32_t>(d[2]) << 4 | d[3] >> 4,
          static_cast<std::uint32_t>(d[3] & 0xF) << 8 | d[4],
          static_cast<std::uint32_t>(d[5]) << 4 | d[6] >> 4,
          static_cast<std::uint32_t>(d[6] & 0xF) << 8 | d[7]};
}

/// The special-frame guarantee. pack() puts p in bytes 0–1, v/kp in 2–4, kd and the top nibble of t in 5–6 and the
/// low byte of t in 7, so bytes 0–6 are all FF exactly when p, v, kp and kd are at their maximum codes and t's top
/// nibble is F; byte 7 is then t's low byte. The packed frame is therefore special iff those four codes are maximal
/// and t ∈ [FFC, FFE]. Moving t to FFB (below the band, i.e. towards less torque, at most 3 quanta) makes byte 7 FB,
/// which no special frame has, and changes nothing else. This is the only place codes are turned into a command
/// frame, so no command frame can be special; the always-on check below enforces it against future edits.
bool avoid_special_frame(CommandCodes& c) {
  const bool all_max = c.p == max_code(kPositionBits) && c.v == max_code(kVelocityBits) &&
                       c.kp == max_code(kGainBits) && c.kd == max_code(kGainBits);
  if (!all_max || c.t < kSpecialTorqueCodeFirst || c.t > kSpecialTorqueCodeLast) return false;
  c.t = kSpecialTorqueCodeFirst - 1;
  return true;
}

/// Non-finite handling shared by the fields: replaces x by `safe` and sets `flag` when x is NaN or ±inf.
double finite_or(double x, double safe, std::uint32_t flag, std::uint32_t& flags) {
  if (std::isfinite(x)) return x;
  flags |= flag;
  return safe;
}

/// The field value that adds no torque: 0 when the range contains it, else the end nearest 0.
double neutral_value(ValueRange r) { return std::clamp(0.0, r.min, r.max); }

bool is_standard_data_frame(const CanFrame& f) { return !f.extended && !f.remote && is_valid(f); }

ValueRange read_range(YamlMap& map, const std::string& key, ValueRange fallback) {
  if (!map.has(key)) return fallback;
  const auto values = map.require<std::vector<double>>(key);
  if (values.size() != 2)
    throw InputError(map.where(key) + "expected [min, max], got a list of " + std::to_string(values.size()));
  const ValueRange r{values[0], values[1]};
  if (!std::isfinite(r.min) || !std::isfinite(r.max) || !(r.min < r.max))
    throw InputError(map.where(key) + "expected finite min < max, got [" + std::to_string(r.min) + ", " +
                     std::to_string(r.max) + "]");
  return r;
}

void demand_valid(const ValueRange& r, const char* what) {
  AAKD_DEMAND(std::isfinite(r.min) && std::isfinite(r.max) && r.min < r.max,
              std::string("MIT protocol range '") + what + "' must be finite with min < max");
}

}  // namespace

// ---- conversions (bgkatz/motorcontrol math_ops.c, float32) ----

std::uint32_t quantise(double x, ValueRange range, int bits) {
  const float x_min = static_cast<float>(range.min);
  const float x_max = static_cast<float>(range.max);
  const float span = x_max - x_min;
  float xf = static_cast<float>(x);
  if (!(xf >= x_min)) xf = x_min;  // also catches NaN
  if (xf > x_max) xf = x_max;
  // Multiplication before division, as the firmware does; (a·b)/c offers no fused multiply-add to the compiler.
  const float scaled = (xf - x_min) * static_cast<float>(max_code(bits)) / span;
  // After clamping, scaled ∈ [0, 2^bits − 1 + rounding]; truncation keeps it in the field.
  return std::min(static_cast<std::uint32_t>(scaled), max_code(bits));
}

double dequantise(std::uint32_t u, ValueRange range, int bits) {
  const float x_min = static_cast<float>(range.min);
  const float span = static_cast<float>(range.max) - x_min;
  return static_cast<double>(static_cast<float>(u) * span / static_cast<float>(max_code(bits)) + x_min);
}

double quantum(ValueRange range, int bits) { return (range.max - range.min) / max_code(bits); }

// ---- presets and config ----

MotorProtocol spine_protocol() { return MotorProtocol{}; }

MotorProtocol katz_stm32_protocol(double i_max_A, double kt_Nm_per_A, double gear_ratio) {
  MotorProtocol p;
  p.firmware = DriverFirmware::kKatzStm32;
  const double t_max = i_max_A * kt_Nm_per_A * gear_ratio;  // SENSE_BUFFER = 0: reply range = command range
  p.ranges.torque_Nm = {-t_max, t_max};
  p.ranges.reply_effort = {-t_max, t_max};
  demand_valid(p.ranges.torque_Nm, "torque");
  return p;
}

MotorProtocol cubemars_protocol(double i_max_A) {
  MotorProtocol p;
  p.firmware = DriverFirmware::kCubeMars;
  p.ranges.velocity_radps = {-30.0, 30.0};
  p.ranges.reply_effort = {-i_max_A, i_max_A};
  demand_valid(p.ranges.reply_effort, "reply_effort");
  return p;
}

MotorProtocol read_motor_protocol(YamlMap& map) {
  const auto firmware = map.require<std::string>("firmware");
  MotorProtocol p;
  if (firmware == "spine") {
    p = spine_protocol();
  } else if (firmware == "katz_stm32") {
    p = spine_protocol();
    p.firmware = DriverFirmware::kKatzStm32;
  } else if (firmware == "cubemars") {
    p = spine_protocol();
    p.firmware = DriverFirmware::kCubeMars;
    p.ranges.velocity_radps = {-30.0, 30.0};
  } else {
    throw InputError(map.where("firmware") + "expected spine, katz_stm32 or cubemars, got '" + firmware + "'");
  }
  const auto master = map.get<long long>("master_id", 0);
  if (master < 0 || master > static_cast<long long>(CanFrame::kMaxStandardId))
    throw InputError(map.where("master_id") + "expected a standard CAN id 0…2047, got " + std::to_string(master));
  p.master_id = static_cast<std::uint32_t>(master);
  MotorRanges& r = p.ranges;
  r.position_rad = read_range(map, "position", r.position_rad);
  r.velocity_radps = read_range(map, "velocity", r.velocity_radps);
  r.kp_Nm_per_rad = read_range(map, "kp", r.kp_Nm_per_rad);
  r.kd_Nms_per_rad = read_range(map, "kd", r.kd_Nms_per_rad);
  const bool torque_given = map.has("torque");
  // The Katz STM32 torque range is ±I_MAX·KT·GR from the driver's flash (±40 with its unset KT = GR = 1): no default.
  if (p.firmware == DriverFirmware::kKatzStm32 && !torque_given)
    throw InputError(map.where() + "missing required field '" + map.child_context("torque") +
                     "' (Katz STM32 drivers scale torque over ±I_MAX·KT·GR, as set in their flash)");
  r.torque_Nm = read_range(map, "torque", r.torque_Nm);
  // Katz and SPIne encode reply torque over the command torque range; CubeMars reports current (A), so no default.
  if (p.firmware == DriverFirmware::kCubeMars && !map.has("reply_effort"))
    throw InputError(map.where() + "missing required field '" + map.child_context("reply_effort") +
                     "' (CubeMars replies carry current over ±I_MAX, in A)");
  r.reply_effort = read_range(map, "reply_effort", torque_given ? r.torque_Nm : r.reply_effort);
  map.finish();
  return p;
}

// ---- commands ----

EncodedCommand encode_command(const MotorCommand& command, const MotorRanges& ranges, std::uint32_t motor_id) {
  AAKD_DEMAND(motor_id >= 1 && motor_id <= CanFrame::kMaxStandardId, "motor id must be a standard CAN id 1…2047");
  EncodedCommand out;
  std::uint32_t& flags = out.flags;

  double kp = finite_or(command.kp_Nm_per_rad, neutral_value(ranges.kp_Nm_per_rad), kKpNonFinite, flags);
  const double kd = finite_or(command.kd_Nms_per_rad, neutral_value(ranges.kd_Nms_per_rad), kKdNonFinite, flags);
  const double t = finite_or(command.torque_ff_Nm, neutral_value(ranges.torque_Nm), kTorqueNonFinite, flags);
  const double v = finite_or(command.velocity_radps, neutral_value(ranges.velocity_radps), kVelocityNonFinite, flags);
  const double p = finite_or(command.position_rad, neutral_value(ranges.position_rad), kPositionNonFinite, flags);
  if (flags & kPositionNonFinite) kp = neutral_value(ranges.kp_Nm_per_rad);  // no target, no stiffness towards it

  bool clamped = false;
  const double p_c = clamp_to(p, ranges.position_rad, clamped);
  if (clamped) flags |= kPositionClamped;
  const double v_c = clamp_to(v, ranges.velocity_radps, clamped);
  if (clamped) flags |= kVelocityClamped;
  const double kp_c = clamp_to(kp, ranges.kp_Nm_per_rad, clamped);
  if (clamped) flags |= kKpClamped;
  const double kd_c = clamp_to(kd, ranges.kd_Nms_per_rad, clamped);
  if (clamped) flags |= kKdClamped;
  const double t_c = clamp_to(t, ranges.torque_Nm, clamped);
  if (clamped) flags |= kTorqueClamped;

  CommandCodes codes{quantise(p_c, ranges.position_rad, kPositionBits),
                     quantise(v_c, ranges.velocity_radps, kVelocityBits),
                     quantise(kp_c, ranges.kp_Nm_per_rad, kGainBits),
                     quantise(kd_c, ranges.kd_Nms_per_rad, kGainBits),
                     quantise(t_c, ranges.torque_Nm, kTorqueBits)};
  if (avoid_special_frame(codes)) flags |= kSpecialFrameAvoided;
  out.frame = pack(codes, motor_id);
  AAKD_DEMAND(!special_command_of(out.frame).has_value(), "encode_command produced a special frame");
  return out;
}

std::optional<MotorCommand> decode_command(const CanFrame& frame, const MotorRanges& ranges) {
  if (!is_standard_data_frame(frame) || frame.dlc != kCommandLength || special_command_of(frame)) return std::nullopt;
  const CommandCodes c = unpack(frame);
  return MotorCommand{dequantise(c.p, ranges.position_rad, kPositionBits),
                      dequantise(c.v, ranges.velocity_radps, kVelocityBits),
                      dequantise(c.kp, ranges.kp_Nm_per_rad, kGainBits),
                      dequantise(c.kd, ranges.kd_Nms_per_rad, kGainBits),
                      dequantise(c.t, ranges.torque_Nm, kTorqueBits)};
}

// ---- special frames ----

CanFrame make_special_frame(SpecialCommand command, std::uint32_t motor_id) {
  AAKD_DEMAND(motor_id >= 1 && motor_id <= CanFrame::kMaxStandardId, "motor id must be a standard CAN id 1…2047");
  CanFrame f;
  f.id = motor_id;
  f.dlc = kCommandLength;
  f.data.fill(kSpecialFill);
  f.data[kCommandLength - 1] = static_cast<std::uint8_t>(command);
  return f;
}

std::optional<SpecialCommand> special_command_of(const CanFrame& frame) {
  if (!is_standard_data_frame(frame) || frame.dlc != kCommandLength) return std::nullopt;
  for (std::size_t i = 0; i + 1 < kCommandLength; ++i)
    if (frame.data[i] != kSpecialFill) return std::nullopt;
  switch (frame.data[kCommandLength - 1]) {
    case static_cast<std::uint8_t>(SpecialCommand::kEnterMotorMode): return SpecialCommand::kEnterMotorMode;
    case static_cast<std::uint8_t>(SpecialCommand::kExitMotorMode): return SpecialCommand::kExitMotorMode;
    case static_cast<std::uint8_t>(SpecialCommand::kSetZero): return SpecialCommand::kSetZero;
    default: return std::nullopt;
  }
}

// ---- replies ----

int reply_length(DriverFirmware firmware) {
  switch (firmware) {
    case DriverFirmware::kSpine: return 6;
    case DriverFirmware::kKatzStm32: return 7;
    case DriverFirmware::kCubeMars: return 7;
  }
  AAKD_DEMAND(false, "unknown DriverFirmware");
  return 0;
}

CanFrame encode_reply(const MotorReply& reply, const MotorProtocol& protocol) {
  const MotorRanges& r = protocol.ranges;
  const std::uint32_t p = quantise(reply.position_rad, r.position_rad, kPositionBits);
  const std::uint32_t v = quantise(reply.velocity_radps, r.velocity_radps, kVelocityBits);
  const std::uint32_t i = quantise(reply.effort, r.reply_effort, kTorqueBits);
  CanFrame f;
  f.id = protocol.master_id;
  f.dlc = static_cast<std::uint8_t>(reply_length(protocol.firmware));
  f.data[0] = reply.motor_id;
  f.data[1] = static_cast<std::uint8_t>(p >> 8);
  f.data[2] = static_cast<std::uint8_t>(p & 0xFF);
  f.data[3] = static_cast<std::uint8_t>(v >> 4);
  f.data[4] = static_cast<std::uint8_t>(((v & 0xF) << 4) | (i >> 8));
  f.data[5] = static_cast<std::uint8_t>(i & 0xFF);
  if (protocol.firmware == DriverFirmware::kKatzStm32) {
    f.data[6] = static_cast<std::uint8_t>(
        quantise(reply.voltage_V.value_or(kReplyVoltageRange_V.min), kReplyVoltageRange_V, kVoltageBits));
  } else if (protocol.firmware == DriverFirmware::kCubeMars) {
    const double byte = std::clamp(std::round(reply.temperature_C.value_or(-kCubeMarsTemperatureOffset_C) +
                                              kCubeMarsTemperatureOffset_C),
                                   0.0, 255.0);
    f.data[6] = static_cast<std::uint8_t>(byte);
  }
  return f;
}

std::optional<MotorReply> decode_reply(const CanFrame& frame, const MotorProtocol& protocol) {
  const int length = reply_length(protocol.firmware);
  const bool length_ok = protocol.firmware == DriverFirmware::kCubeMars
                             ? frame.dlc >= length  // byte 7 (present on some AK firmware) is not interpreted
                             : frame.dlc == length;
  if (!is_standard_data_frame(frame) || frame.id != protocol.master_id || !length_ok) return std::nullopt;
  const MotorRanges& r = protocol.ranges;
  const auto& d = frame.data;
  MotorReply out;
  out.motor_id = d[0];
  out.position_rad = dequantise(static_cast<std::uint32_t>(d[1]) << 8 | d[2], r.position_rad, kPositionBits);
  out.velocity_radps = dequantise(static_cast<std::uint32_t>(d[3]) << 4 | d[4] >> 4, r.velocity_radps, kVelocityBits);
  out.effort = dequantise(static_cast<std::uint32_t>(d[4] & 0xF) << 8 | d[5], r.reply_effort, kTorqueBits);
  if (protocol.firmware == DriverFirmware::kKatzStm32) out.voltage_V = dequantise(d[6], kReplyVoltageRange_V, kVoltageBits);
  if (protocol.firmware == DriverFirmware::kCubeMars) out.temperature_C = d[6] - kCubeMarsTemperatureOffset_C;
  return out;
}

}  // namespace aakd
