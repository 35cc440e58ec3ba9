// IMU CAN layout "aakd-imu/1": round trip within one quantum, saturation, sign convention, reassembly and garbage.
#include <gtest/gtest.h>

#include <random>

#include "executor/can/imu.hpp"
#include "executor/can/mit_protocol.hpp"

namespace aakd {
namespace {

ImuSample sample(const Eigen::Quaterniond& q, const Eigen::Vector3d& w, const Eigen::Vector3d& a) {
  ImuSample s;
  s.q_WB = q;
  s.omega_B = w;
  s.a_B = a;
  return s;
}

std::optional<ImuSample> feed_all(ImuCanDecoder& d, const std::array<CanFrame, 3>& frames, double t) {
  std::optional<ImuSample> out;
  for (const auto& f : frames)
    if (auto s = d.on_frame(f, t)) out = s;
  return out;
}

TEST(ImuCan, RoundTripWithinOneQuantum) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1, 1);
  ImuCanDecoder decoder;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(unit(rng), unit(rng), unit(rng), unit(rng)).normalized();
    const ImuSample in = sample(q, 30 * Eigen::Vector3d(unit(rng), unit(rng), unit(rng)),
                                300 * Eigen::Vector3d(unit(rng), unit(rng), unit(rng)));
    const auto out = feed_all(decoder, encode_imu_frames(in, static_cast<std::uint8_t>(i)), 0.002 * i);
    ASSERT_TRUE(out) << i;
    // Rounding: half an LSB per component; the quaternion's renormalisation adds at most a few more half LSBs.
    EXPECT_LE((out->omega_B - in.omega_B).cwiseAbs().maxCoeff(), 0.5 * kImuGyroLsb_radps + 1e-12);
    EXPECT_LE((out->a_B - in.a_B).cwiseAbs().maxCoeff(), 0.5 * kImuAccelLsb_mps2 + 1e-12);
    EXPECT_LE(out->q_WB.angularDistance(in.q_WB), 4.0 / kImuQuaternionScale);
    EXPECT_NEAR(out->q_WB.norm(), 1.0, 1e-12);
    EXPECT_GE(out->q_WB.w(), 0.0);  // the sender picks the hemisphere w ≥ 0
    EXPECT_DOUBLE_EQ(out->timestamp_s, 0.002 * i);
    EXPECT_FALSE(out->saturated);
  }
  EXPECT_EQ(decoder.garbage(), 0u);
  EXPECT_EQ(decoder.dropped_samples(), 0u);
}

TEST(ImuCan, OutOfRangeValuesAreClampedAndFlagged) {
  ImuCanDecoder decoder;
  const ImuSample in = sample(Eigen::Quaterniond::Identity(), {40.0, -1.0, 0.0}, {0.0, 0.0, -500.0});
  const auto out = feed_all(decoder, encode_imu_frames(in, 0), 1.0);
  ASSERT_TRUE(out);
  EXPECT_TRUE(out->saturated);
  EXPECT_NEAR(out->omega_B.x(), 32.767, 1e-9);
  EXPECT_NEAR(out->a_B.z(), -327.67, 1e-9);
}

TEST(ImuCan, BytesOfTheIdentitySampleMatchTheDocumentedLayout) {
  // docs/can.md: orientation = seq(4) | w | x | y | z (15-bit each); w = 1 → 16383 = 0x3FFF at bits 59…45.
  const auto frames = encode_imu_frames(sample(Eigen::Quaterniond::Identity(), {0.001, 0, 0}, {0, 0, 9.81}), 5);
  EXPECT_EQ(frames[0].id, kImuDefaultBaseId);
  EXPECT_EQ(frames[0].data, (std::array<std::uint8_t, 8>{0x57, 0xFF, 0xE0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(frames[1].id, kImuDefaultBaseId + 1);
  EXPECT_EQ(frames[1].dlc, 7);
  EXPECT_EQ(frames[1].data[1], 1);  // 0.001 rad/s = 1 LSB
  EXPECT_EQ(frames[1].data[6], 5);
  EXPECT_EQ(frames[2].data[4], 0x03);  // 9.81 m/s² = 981 = 0x03D5
  EXPECT_EQ(frames[2].data[5], 0xD5);
}

TEST(ImuCan, ReassemblyIgnoresOtherFramesAndDropsIncompleteSamples) {
  ImuCanDecoder decoder;
  const auto a = encode_imu_frames(sample(Eigen::Quaterniond::Identity(), {1, 2, 3}, {4, 5, 6}), 1);
  const auto b = encode_imu_frames(sample(Eigen::Quaterniond::Identity(), {7, 8, 9}, {1, 1, 1}), 2);
  const CanFrame motor_reply = encode_reply({1, 0, 0, 0, std::nullopt, std::nullopt}, spine_protocol());
  EXPECT_FALSE(decoder.on_frame(a[0], 0));
  EXPECT_FALSE(decoder.on_frame(motor_reply, 0));  // a motor's frame on the same bus: not ours, not garbage
  EXPECT_FALSE(decoder.on_frame(a[1], 0));
  // a[2] is lost; sample 2 starts.
  EXPECT_FALSE(decoder.on_frame(b[1], 0));
  EXPECT_FALSE(decoder.on_frame(b[0], 0));
  const auto s = decoder.on_frame(b[2], 0.5);
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->omega_B.x(), 7, 1e-12);
  EXPECT_EQ(decoder.dropped_samples(), 1u);
  EXPECT_EQ(decoder.garbage(), 0u);

  CanFrame short_frame = a[1];
  short_frame.dlc = 6;
  EXPECT_FALSE(decoder.on_frame(short_frame, 0));
  CanFrame zero_quaternion = a[0];
  zero_quaternion.data.fill(0);
  EXPECT_FALSE(decoder.on_frame(zero_quaternion, 0));
  EXPECT_EQ(decoder.garbage(), 2u);
}

}  // namespace
}  // namespace aakd
