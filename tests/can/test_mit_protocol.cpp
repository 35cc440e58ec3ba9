// MIT-mode codec: the reference note's worked vectors bit-exact (../shared/reference/can-protocol.md §7), round trip
// and clamping properties, NaN handling, the special-frame guarantee, replies per firmware, config reading.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "executor/can/mit_protocol.hpp"
#include "models/error.hpp"
#include "models/yaml.hpp"

namespace aakd {
namespace {

using Bytes = std::array<std::uint8_t, 8>;
constexpr std::uint32_t kMotor = 1;

Bytes bytes_of(const CanFrame& f) { return f.data; }

/// Float32 rounding in quantise/dequantise: a few ulps of the largest magnitude in the range.
double float_slack(ValueRange r) {
  return 4 * std::numeric_limits<float>::epsilon() * std::max(std::abs(r.min), std::abs(r.max));
}

/// An input that truncates to code `u` for sure: the middle of its quantum (the top code is the range end).
double input_for_code(std::uint32_t u, ValueRange r, int bits) {
  const std::uint32_t top = (1u << bits) - 1;
  return u == top ? r.max : r.min + (u + 0.5) * quantum(r, bits);
}

struct Codes {
  std::uint32_t p, v, kp, kd, t;
};
Codes codes_of(const CanFrame& f) {
  const auto& d = f.data;
  return {static_cast<std::uint32_t>(d[0] << 8 | d[1]), static_cast<std::uint32_t>(d[2] << 4 | d[3] >> 4),
          static_cast<std::uint32_t>((d[3] & 0xF) << 8 | d[4]), static_cast<std::uint32_t>(d[5] << 4 | d[6] >> 4),
          static_cast<std::uint32_t>((d[6] & 0xF) << 8 | d[7])};
}

// ---- worked vectors (§7) ----

TEST(MitProtocol, WorkedVector1ZeroCommand) {
  const MotorRanges r = spine_protocol().ranges;
  const EncodedCommand c = encode_command({0, 0, 0, 0, 0}, r, kMotor);
  EXPECT_EQ(bytes_of(c.frame), (Bytes{0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x07, 0xFF}));
  EXPECT_EQ(c.frame.id, kMotor);
  EXPECT_EQ(c.frame.dlc, 8);
  EXPECT_FALSE(c.frame.extended);
  EXPECT_EQ(c.flags, kCommandExact);
  const auto d = decode_command(c.frame, r);
  ASSERT_TRUE(d);
  // The note prints 6 decimals; 5e-7 is half of its last digit.
  EXPECT_NEAR(d->position_rad, -0.000191, 5e-7);
  EXPECT_NEAR(d->velocity_radps, -0.015877, 5e-7);
  EXPECT_NEAR(d->torque_ff_Nm, -0.004396, 5e-7);
}

TEST(MitProtocol, WorkedVector2) {
  const MotorRanges r = spine_protocol().ranges;
  const EncodedCommand c = encode_command({1.0, -2.0, 20.0, 0.5, 3.0}, r, kMotor);
  EXPECT_EQ(bytes_of(c.frame), (Bytes{0x8A, 0x3C, 0x7C, 0x00, 0xA3, 0x19, 0x99, 0x54}));
  const Codes k = codes_of(c.frame);
  EXPECT_EQ(k.p, 35388u);
  EXPECT_EQ(k.v, 1984u);
  EXPECT_EQ(k.kp, 163u);
  EXPECT_EQ(k.kd, 409u);
  EXPECT_EQ(k.t, 2388u);
  const auto d = decode_command(c.frame, r);
  ASSERT_TRUE(d);
  EXPECT_NEAR(d->position_rad, 0.999657, 5e-7);
  EXPECT_NEAR(d->velocity_radps, -2.015873, 5e-7);
  EXPECT_NEAR(d->kp_Nm_per_rad, 19.902319, 5e-7);
  EXPECT_NEAR(d->kd_Nms_per_rad, 0.499389, 5e-7);
  EXPECT_NEAR(d->torque_ff_Nm, 2.993406, 5e-7);
}

TEST(MitProtocol, WorkedVector3ClampsEveryField) {
  const EncodedCommand c = encode_command({15, 70, 600, 10, -20}, spine_protocol().ranges, kMotor);
  EXPECT_EQ(bytes_of(c.frame), (Bytes{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xF0, 0x00}));
  EXPECT_EQ(c.flags, kPositionClamped | kVelocityClamped | kKpClamped | kKdClamped | kTorqueClamped);
}

TEST(MitProtocol, WorkedReplyExampleSpine) {
  const MotorProtocol spine = spine_protocol();
  MotorReply reply;
  reply.motor_id = 1;
  reply.position_rad = 0.5;
  reply.velocity_radps = -1.0;
  reply.effort = 2.0;
  const CanFrame f = encode_reply(reply, spine);
  EXPECT_EQ(f.id, 0u);
  ASSERT_EQ(f.dlc, 6);
  EXPECT_THAT(std::vector<std::uint8_t>(f.data.begin(), f.data.begin() + 6),
              ::testing::ElementsAre(0x01, 0x85, 0x1E, 0x7E, 0x08, 0xE3));
  const auto d = decode_reply(f, spine);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->motor_id, 1);
  EXPECT_NEAR(d->position_rad, 0.499924, 5e-7);
  EXPECT_NEAR(d->velocity_radps, -1.000000, 5e-7);
  EXPECT_NEAR(d->effort, 2.000000, 5e-7);
  EXPECT_FALSE(d->voltage_V);
  EXPECT_FALSE(d->temperature_C);
}

// ---- conversions ----

TEST(MitProtocol, QuantiseTruncatesAndClampsLikeTheFirmware) {
  const ValueRange p{-12.5, 12.5};
  EXPECT_EQ(quantise(-12.5, p, 16), 0u);
  EXPECT_EQ(quantise(12.5, p, 16), 65535u);
  EXPECT_EQ(quantise(100.0, p, 16), 65535u);
  EXPECT_EQ(quantise(-100.0, p, 16), 0u);
  EXPECT_EQ(quantise(0.0, p, 16), 32767u);  // truncation: zero is not the mid code 32768
  EXPECT_EQ(quantise(std::nan(""), p, 16), 0u);
  EXPECT_DOUBLE_EQ(dequantise(0, p, 16), -12.5);
  EXPECT_DOUBLE_EQ(dequantise(65535, p, 16), 12.5);
  EXPECT_NEAR(quantum(p, 16), 25.0 / 65535, 1e-15);
}

TEST(MitProtocol, RoundTripIsWithinOneQuantumBelowTheInput) {
  std::mt19937_64 rng(20261213);
  const MotorRanges r = katz_stm32_protocol(40, 0.1, 6).ranges;  // ±24 N·m: not the default ranges
  auto uniform = [&](ValueRange range) { return std::uniform_real_distribution<double>(range.min, range.max)(rng); };
  // Truncation: x − decoded ∈ [0, one quantum), give or take float32 rounding in both conversions.
  auto expect_within = [](double x, double decoded, ValueRange range, int bits) {
    const double err = x - decoded;
    EXPECT_GE(err, -float_slack(range)) << x;
    EXPECT_LE(err, quantum(range, bits) + float_slack(range)) << x;
  };
  for (int i = 0; i < 20000; ++i) {
    const MotorCommand c{uniform(r.position_rad), uniform(r.velocity_radps), uniform(r.kp_Nm_per_rad),
                         uniform(r.kd_Nms_per_rad), uniform(r.torque_Nm)};
    const EncodedCommand e = encode_command(c, r, kMotor);
    ASSERT_EQ(e.flags & ~static_cast<std::uint32_t>(kSpecialFrameAvoided), 0u);
    const auto d = decode_command(e.frame, r);
    ASSERT_TRUE(d);
    expect_within(c.position_rad, d->position_rad, r.position_rad, kPositionBits);
    expect_within(c.velocity_radps, d->velocity_radps, r.velocity_radps, kVelocityBits);
    expect_within(c.kp_Nm_per_rad, d->kp_Nm_per_rad, r.kp_Nm_per_rad, kGainBits);
    expect_within(c.kd_Nms_per_rad, d->kd_Nms_per_rad, r.kd_Nms_per_rad, kGainBits);
    expect_within(c.torque_ff_Nm, d->torque_ff_Nm, r.torque_Nm, kTorqueBits);

    MotorReply reply{static_cast<std::uint8_t>(i % 256), uniform(r.position_rad), uniform(r.velocity_radps),
                     uniform(r.reply_effort), uniform(kReplyVoltageRange_V), std::nullopt};
    const auto back = decode_reply(encode_reply(reply, katz_stm32_protocol(40, 0.1, 6)), katz_stm32_protocol(40, 0.1, 6));
    ASSERT_TRUE(back);
    EXPECT_EQ(back->motor_id, reply.motor_id);
    expect_within(reply.position_rad, back->position_rad, r.position_rad, kPositionBits);
    expect_within(reply.velocity_radps, back->velocity_radps, r.velocity_radps, kVelocityBits);
    expect_within(reply.effort, back->effort, r.reply_effort, kTorqueBits);
    expect_within(*reply.voltage_V, *back->voltage_V, kReplyVoltageRange_V, kVoltageBits);
  }
}

TEST(MitProtocol, ClampsAtTheRangeEndsAndFlagsOnlyWhatWasOutside) {
  const MotorRanges r = spine_protocol().ranges;
  const EncodedCommand at_min = encode_command({-12.5, -65, 0, 0, -18}, r, kMotor);
  EXPECT_EQ(at_min.flags, kCommandExact);
  const Codes lo = codes_of(at_min.frame);
  EXPECT_EQ(lo.p + lo.v + lo.kp + lo.kd + lo.t, 0u);

  const EncodedCommand below = encode_command({-13, -66, -1, -0.1, -19}, r, kMotor);
  EXPECT_EQ(bytes_of(below.frame), bytes_of(at_min.frame));
  EXPECT_EQ(below.flags, kPositionClamped | kVelocityClamped | kKpClamped | kKdClamped | kTorqueClamped);

  const EncodedCommand above = encode_command({12.6, 0, 0, 0, 18.5}, r, kMotor);
  EXPECT_EQ(above.flags, kPositionClamped | kTorqueClamped);
  EXPECT_EQ(codes_of(above.frame).p, 65535u);
  EXPECT_EQ(codes_of(above.frame).t, 4095u);
  EXPECT_EQ(encode_command({1e300, 0, 0, 0, 0}, r, kMotor).frame.data[0], 0xFF);
}

TEST(MitProtocol, NonFiniteFieldsBecomeTorqueFreeValuesWithAFlag) {
  const MotorRanges r = spine_protocol().ranges;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::uint32_t zero_gain = quantise(0, r.kp_Nm_per_rad, kGainBits);
  const std::uint32_t zero_torque = quantise(0, r.torque_Nm, kTorqueBits);
  const std::uint32_t zero_velocity = quantise(0, r.velocity_radps, kVelocityBits);

  // NaN position: no target, so no stiffness; damping stays.
  EncodedCommand e = encode_command({nan, 1.0, 50, 1.0, 2.0}, r, kMotor);
  EXPECT_EQ(e.flags, kPositionNonFinite);
  EXPECT_EQ(codes_of(e.frame).kp, zero_gain);
  EXPECT_EQ(codes_of(e.frame).kd, quantise(1.0, r.kd_Nms_per_rad, kGainBits));

  e = encode_command({0.3, nan, 50, 1.0, 2.0}, r, kMotor);
  EXPECT_EQ(e.flags, kVelocityNonFinite);
  EXPECT_EQ(codes_of(e.frame).v, zero_velocity);  // pure damping towards rest
  EXPECT_EQ(codes_of(e.frame).kp, quantise(50, r.kp_Nm_per_rad, kGainBits));

  e = encode_command({0.3, 0, nan, -inf, inf}, r, kMotor);
  EXPECT_EQ(e.flags, kKpNonFinite | kKdNonFinite | kTorqueNonFinite);
  EXPECT_EQ(codes_of(e.frame).kp, zero_gain);
  EXPECT_EQ(codes_of(e.frame).kd, zero_gain);
  EXPECT_EQ(codes_of(e.frame).t, zero_torque);
}

// ---- the special-frame guarantee ----

TEST(MitProtocol, SpecialFramesAreRecognised) {
  for (auto s : {SpecialCommand::kEnterMotorMode, SpecialCommand::kExitMotorMode, SpecialCommand::kSetZero}) {
    const CanFrame f = make_special_frame(s, 3);
    EXPECT_EQ(f.id, 3u);
    EXPECT_EQ(f.dlc, 8);
    EXPECT_EQ(special_command_of(f), s);
    EXPECT_FALSE(decode_command(f, spine_protocol().ranges));
  }
  EXPECT_EQ(bytes_of(make_special_frame(SpecialCommand::kEnterMotorMode, 1)),
            (Bytes{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFC}));
  CanFrame almost = make_special_frame(SpecialCommand::kSetZero, 1);
  almost.data[7] = 0xFB;
  EXPECT_FALSE(special_command_of(almost));
  almost.data[7] = 0xFF;
  EXPECT_FALSE(special_command_of(almost));
}

TEST(MitProtocol, SaturatedCommandThatPacksToASpecialFrameIsMovedBelowTheBand) {
  const MotorRanges r = spine_protocol().ranges;
  for (std::uint32_t t_code = kSpecialTorqueCodeFirst; t_code <= kSpecialTorqueCodeLast; ++t_code) {
    const double t = input_for_code(t_code, r.torque_Nm, kTorqueBits);
    const EncodedCommand e = encode_command({12.5, 65, 500, 5, t}, r, kMotor);
    EXPECT_FALSE(special_command_of(e.frame)) << t_code;
    EXPECT_EQ(e.flags, kSpecialFrameAvoided) << t_code;
    EXPECT_EQ(codes_of(e.frame).t, kSpecialTorqueCodeFirst - 1);  // towards less torque, at most 3 quanta
    EXPECT_EQ(e.frame.data[7], 0xFB);
  }
  // Just outside the band nothing changes.
  for (std::uint32_t t_code : {kSpecialTorqueCodeFirst - 1, kSpecialTorqueCodeLast + 1}) {
    const EncodedCommand e = encode_command({12.5, 65, 500, 5, input_for_code(t_code, r.torque_Nm, kTorqueBits)}, r, kMotor);
    EXPECT_EQ(e.flags, kCommandExact);
    EXPECT_EQ(codes_of(e.frame).t, t_code);
  }
}

// Proof by exhaustion of the characterisation the encoder relies on (mit_protocol.cpp, avoid_special_frame): every
// byte of 0…6 is FF only when p, v, kp, kd are at their top codes. Each field is swept over all its codes with the
// others at the top (where a frame is closest to special), and t over all 4096 codes; no encoded command is special,
// and the only codes that ever needed moving are FFC…FFE.
TEST(MitProtocol, NoCommandEncodesToASpecialFrameExhaustiveNearTheCorner) {
  const MotorRanges r = spine_protocol().ranges;
  const std::uint32_t top16 = (1u << 16) - 1, top12 = (1u << 12) - 1;
  std::uint64_t moved = 0;
  auto check = [&](Codes want) {
    const MotorCommand c{input_for_code(want.p, r.position_rad, 16), input_for_code(want.v, r.velocity_radps, 12),
                         input_for_code(want.kp, r.kp_Nm_per_rad, 12), input_for_code(want.kd, r.kd_Nms_per_rad, 12),
                         input_for_code(want.t, r.torque_Nm, 12)};
    const EncodedCommand e = encode_command(c, r, kMotor);
    ASSERT_FALSE(special_command_of(e.frame));
    const Codes got = codes_of(e.frame);
    ASSERT_EQ(got.p, want.p);
    ASSERT_EQ(got.v, want.v);
    ASSERT_EQ(got.kp, want.kp);
    ASSERT_EQ(got.kd, want.kd);
    if (e.flags & kSpecialFrameAvoided) {
      ++moved;
      ASSERT_TRUE(want.p == top16 && want.v == top12 && want.kp == top12 && want.kd == top12);
      ASSERT_GE(want.t, kSpecialTorqueCodeFirst);
      ASSERT_LE(want.t, kSpecialTorqueCodeLast);
    } else {
      ASSERT_EQ(got.t, want.t);
    }
  };
  for (std::uint32_t t = 0; t <= top12; ++t) {
    for (std::uint32_t p = 0; p <= top16; p += (t >= kSpecialTorqueCodeFirst - 1 ? 1 : 4099)) check({p, top12, top12, top12, t});
    for (std::uint32_t x = top12 - 3; x <= top12; ++x) {
      check({top16, x, top12, top12, t});
      check({top16, top12, x, top12, t});
      check({top16, top12, top12, x, t});
    }
  }
  for (std::uint32_t t = kSpecialTorqueCodeFirst - 1; t <= top12; ++t)
    for (std::uint32_t x = 0; x <= top12; ++x) {
      check({top16, x, top12, top12, t});
      check({top16, top12, x, top12, t});
      check({top16, top12, top12, x, t});
    }
  // 3 band codes, each reached with all fields at the top by 7 sweeps (the p sweep and two rounds of 3 x sweeps).
  EXPECT_EQ(moved, 3u * 7);
}

TEST(MitProtocol, RandomCommandsPushedIntoTheCornerAreNeverSpecial) {
  std::mt19937_64 rng(7);
  const MotorRanges r = spine_protocol().ranges;
  std::uniform_real_distribution<double> near_top(17.9, 18.1);  // straddles T_MAX = 18 and the special band
  for (int i = 0; i < 100000; ++i) {
    const EncodedCommand e = encode_command({13, 66, 501, 6, near_top(rng)}, r, kMotor);
    ASSERT_FALSE(special_command_of(e.frame));
  }
}

// ---- replies per firmware ----

TEST(MitProtocol, KatzReplyCarriesVoltageAndUsesItsTorqueRange) {
  const MotorProtocol katz = katz_stm32_protocol(40, 0.1, 6);  // ±24 N·m
  EXPECT_DOUBLE_EQ(katz.ranges.torque_Nm.max, 24.0);
  MotorReply reply{2, -3.0, 10.0, -20.0, 24.5, std::nullopt};
  const CanFrame f = encode_reply(reply, katz);
  EXPECT_EQ(f.dlc, 7);
  const auto d = decode_reply(f, katz);
  ASSERT_TRUE(d);
  ASSERT_TRUE(d->voltage_V);
  EXPECT_NEAR(*d->voltage_V, 24.5, quantum(kReplyVoltageRange_V, kVoltageBits));
  EXPECT_NEAR(d->effort, -20.0, quantum(katz.ranges.reply_effort, kTorqueBits));
  // The same bytes read as SPIne would be rejected: wrong length.
  EXPECT_FALSE(decode_reply(f, spine_protocol()));
}

TEST(MitProtocol, CubeMarsReplyCarriesTemperatureAndCurrent) {
  const MotorProtocol ak = cubemars_protocol(60);
  MotorReply reply{5, 1.0, -2.0, 30.0, std::nullopt, 35.0};
  CanFrame f = encode_reply(reply, ak);
  EXPECT_EQ(f.data[6], 75);  // 35 °C + 40
  auto d = decode_reply(f, ak);
  ASSERT_TRUE(d);
  EXPECT_DOUBLE_EQ(*d->temperature_C, 35.0);
  EXPECT_NEAR(d->effort, 30.0, quantum(ak.ranges.reply_effort, kTorqueBits));
  f.dlc = 8;  // AK firmware that appends an error byte is accepted too
  EXPECT_TRUE(decode_reply(f, ak));
}

TEST(MitProtocol, RepliesThatAreNotRepliesAreRejected) {
  const MotorProtocol spine = spine_protocol();
  const CanFrame good = encode_reply({1, 0, 0, 0, std::nullopt, std::nullopt}, spine);
  ASSERT_TRUE(decode_reply(good, spine));
  CanFrame f = good;
  f.id = 1;  // a command to motor 1, not a reply to the master
  EXPECT_FALSE(decode_reply(f, spine));
  f = good;
  f.dlc = 8;
  EXPECT_FALSE(decode_reply(f, spine));
  f = good;
  f.extended = true;
  EXPECT_FALSE(decode_reply(f, spine));
  f = good;
  f.remote = true;
  EXPECT_FALSE(decode_reply(f, spine));
}

// ---- configuration ----

MotorProtocol protocol_from(const std::string& yaml) {
  YamlFile file = parse_yaml_text(yaml, "motor.yaml");
  YamlMap map(file.root, file.path, "");
  return read_motor_protocol(map);
}

TEST(MitProtocol, ReadsRangesFromConfig) {
  const MotorProtocol p = protocol_from("firmware: katz_stm32\nposition: [-95.5, 95.5]\ntorque: [-72, 72]\n");
  EXPECT_EQ(p.firmware, DriverFirmware::kKatzStm32);
  EXPECT_DOUBLE_EQ(p.ranges.position_rad.min, -95.5);
  EXPECT_DOUBLE_EQ(p.ranges.torque_Nm.max, 72.0);
  EXPECT_DOUBLE_EQ(p.ranges.reply_effort.max, 72.0);  // follows the command torque by default
  EXPECT_DOUBLE_EQ(p.ranges.velocity_radps.max, 65.0);
  EXPECT_EQ(p.master_id, 0u);
  const MotorProtocol ak = protocol_from("firmware: cubemars\nreply_effort: [-60, 60]\nmaster_id: 0\n");
  EXPECT_DOUBLE_EQ(ak.ranges.velocity_radps.max, 30.0);
}

TEST(MitProtocol, ConfigErrorsNameTheLineAndField) {
  using ::testing::HasSubstr;
  auto message = [](const std::string& yaml) {
    try {
      protocol_from(yaml);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(message("firmware: spine\nkp: [5, 1]\n"), HasSubstr("motor.yaml:2: kp: expected finite min < max"));
  EXPECT_THAT(message("firmware: spine\nkd: [0, 1, 2]\n"), HasSubstr("kd: expected [min, max]"));
  EXPECT_THAT(message("firmware: odrive\n"), HasSubstr("expected spine, katz_stm32 or cubemars, got 'odrive'"));
  EXPECT_THAT(message("firmware: spine\ntorq: [-1, 1]\n"), HasSubstr("unknown field 'torq'"));
  EXPECT_THAT(message("firmware: cubemars\n"), HasSubstr("reply_effort"));
  EXPECT_THAT(message("firmware: katz_stm32\n"), HasSubstr("missing required field 'torque'"));
  EXPECT_THAT(message("firmware: spine\nmaster_id: 4000\n"), HasSubstr("master_id: expected a standard CAN id"));
}

}  // namespace
}  // namespace aakd
