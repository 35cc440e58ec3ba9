#include "executor/can/imu.hpp"

#include <algorithm>
#include <cmath>

#include "models/error.hpp"

namespace aakd {
namespace {

constexpr std::uint8_t kOrientationLength = 8;
constexpr std::uint8_t kVectorLength = 7;  // three int16 and the sequence/flags byte
constexpr std::uint8_t kAllParts = 0b111;
constexpr int kSequenceShift = 60;         // orientation frame: bits 63…60
constexpr std::int32_t kInt16Max = 32767;
constexpr std::int32_t kQuaternionCodeMax = (1 << (kImuQuaternionBits - 1)) - 1;  // 16383

/// Rounds x / lsb to an integer in [−max, max]; sets `saturated` when it had to clamp.
std::int32_t to_code(double x, double lsb, std::int32_t max, bool& saturated) {
  const double c = std::round(x / lsb);
  if (!(std::abs(c) <= max)) {  // NaN included
    saturated = true;
    return std::isnan(c) ? 0 : (c > 0 ? max : -max);
  }
  return static_cast<std::int32_t>(c);
}

CanFrame vector_frame(std::uint32_t id, const Eigen::Vector3d& v, double lsb, std::uint8_t sequence) {
  CanFrame f;
  f.id = id;
  f.dlc = kVectorLength;
  bool saturated = false;
  for (int i = 0; i < 3; ++i) {
    const auto code = static_cast<std::uint16_t>(to_code(v[i], lsb, kInt16Max, saturated));
    f.data[2 * i] = static_cast<std::uint8_t>(code >> 8);
    f.data[2 * i + 1] = static_cast<std::uint8_t>(code & 0xFF);
  }
  f.data[6] = static_cast<std::uint8_t>((sequence & kImuSequenceMask) | (saturated ? kImuSaturatedFlag : 0));
  return f;
}

Eigen::Vector3d read_vector(const CanFrame& f, double lsb) {
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i)
    v[i] = static_cast<std::int16_t>(static_cast<std::uint16_t>(f.data[2 * i] << 8 | f.data[2 * i + 1])) * lsb;
  return v;
}

/// Sign-extends the low `bits` bits of u.
std::int32_t sign_extend(std::uint64_t u, int bits) {
  const std::uint64_t m = 1ull << (bits - 1);
  const std::uint64_t field = u & ((1ull << bits) - 1);
  return static_cast<std::int32_t>(static_cast<std::int64_t>(field ^ m) - static_cast<std::int64_t>(m));
}

}  // namespace

std::array<CanFrame, 3> encode_imu_frames(const ImuSample& sample, std::uint8_t sequence, std::uint32_t base_id) {
  AAKD_DEMAND(base_id + 2 <= CanFrame::kMaxStandardId, "IMU base id must leave room for three standard ids");
  Eigen::Quaterniond q = sample.q_WB;
  const double norm = q.norm();
  AAKD_DEMAND(std::isfinite(norm) && norm > 0, "IMU quaternion must be finite and non-zero");
  q.coeffs() /= norm;
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // q and −q are the same rotation; w ≥ 0 keeps codes in range

  CanFrame orientation;
  orientation.id = base_id;
  orientation.dlc = kOrientationLength;
  std::uint64_t bits = static_cast<std::uint64_t>(sequence & kImuSequenceMask) << kSequenceShift;
  const double components[4] = {q.w(), q.x(), q.y(), q.z()};
  bool unused = false;  // a unit quaternion never saturates
  for (int i = 0; i < 4; ++i) {
    const std::int32_t code = to_code(components[i], 1.0 / kImuQuaternionScale, kQuaternionCodeMax, unused);
    const std::uint64_t field = static_cast<std::uint64_t>(static_cast<std::uint32_t>(code)) &
                                ((1ull << kImuQuaternionBits) - 1);
    bits |= field << (kImuQuaternionBits * (3 - i));
  }
  for (int i = 0; i < 8; ++i) orientation.data[i] = static_cast<std::uint8_t>(bits >> (8 * (7 - i)));

  return {orientation, vector_frame(base_id + 1, sample.omega_B, kImuGyroLsb_radps, sequence),
          vector_frame(base_id + 2, sample.a_B, kImuAccelLsb_mps2, sequence)};
}

void ImuCanDecoder::begin_part(std::uint8_t sequence) {
  if (sequence_ == sequence) return;
  if (parts_ != 0) ++dropped_samples_;  // the previous sample never completed
  sequence_ = sequence;
  parts_ = 0;
  partial_ = ImuSample{};
}

bool ImuCanDecoder::is_imu_frame(const CanFrame& frame) const {
  return !frame.extended && frame.id >= base_id_ && frame.id <= base_id_ + 2;
}

std::optional<ImuSample> ImuCanDecoder::on_frame(const CanFrame& frame, double time_s) {
  if (!is_imu_frame(frame)) return std::nullopt;
  const std::uint32_t part = frame.id - base_id_;
  const std::uint8_t expected_length = part == 0 ? kOrientationLength : kVectorLength;
  if (frame.remote || frame.dlc != expected_length) {
    ++garbage_;
    return std::nullopt;
  }
  if (part == 0) {
    std::uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) bits = bits << 8 | frame.data[i];
    double c[4];
    for (int i = 0; i < 4; ++i)
      c[i] = sign_extend(bits >> (kImuQuaternionBits * (3 - i)), kImuQuaternionBits) / kImuQuaternionScale;
    Eigen::Quaterniond q(c[0], c[1], c[2], c[3]);
    if (!(q.norm() > 0)) {
      ++garbage_;
      return std::nullopt;
    }
    begin_part(static_cast<std::uint8_t>(bits >> kSequenceShift));
    partial_.q_WB = q.normalized();
  } else {
    begin_part(frame.data[6] & kImuSequenceMask);
    (part == 1 ? partial_.omega_B : partial_.a_B) = read_vector(frame, part == 1 ? kImuGyroLsb_radps : kImuAccelLsb_mps2);
    if (frame.data[6] & kImuSaturatedFlag) partial_.saturated = true;
  }
  parts_ |= static_cast<std::uint8_t>(1u << part);
  if (parts_ != kAllParts) return std::nullopt;
  partial_.timestamp_s = time_s;
  ImuSample done = partial_;
  sequence_.reset();
  parts_ = 0;
  return done;
}

}  // namespace aakd
