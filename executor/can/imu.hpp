#pragma once
/// Torso IMU input: the sample the estimator consumes (the interface every IMU driver produces), and a driver for the IMU CAN layout "aakd-imu/1" (three frames
/// per sample; layout in docs/can.md), with the encoder the emulator uses to produce it.
///
///   ImuCanDecoder imu(kImuDefaultBaseId);
///   while (auto f = bus.receive(timeout))
///     if (auto sample = imu.on_frame(*f, now_s)) estimator.update(*sample);
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>

#include "executor/can/can_frame.hpp"

namespace aakd {

/// One IMU reading.
struct ImuSample {
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  ///< orientation, body → world (w, x, y, z), unit norm
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();          ///< angular velocity in body coordinates, rad/s
  /// Accelerometer reading (specific force) in body coordinates, m/s²: about (0, 0, +9.81) when level and at rest.
  Eigen::Vector3d a_B = Eigen::Vector3d::Zero();
  double timestamp_s = 0;  ///< host steady-clock time the sample was completed (CAN frames carry no time)
  bool saturated = false;  ///< a value exceeded the layout's range and was clamped by the sender
};

// ---- layout "aakd-imu/1" ----

inline constexpr std::uint32_t kImuDefaultBaseId = 0x100;  ///< ids base, base + 1, base + 2 (standard 11-bit)
inline constexpr int kImuQuaternionBits = 15;              ///< signed, per component
inline constexpr double kImuQuaternionScale = 16383.0;     ///< code = round(component · scale)
inline constexpr double kImuGyroLsb_radps = 1e-3;          ///< int16: ±32.767 rad/s
inline constexpr double kImuAccelLsb_mps2 = 1e-2;          ///< int16: ±327.67 m/s² (±33 g, landing impacts)
inline constexpr std::uint8_t kImuSequenceMask = 0x0F;     ///< 4-bit sample counter in every frame
inline constexpr std::uint8_t kImuSaturatedFlag = 0x10;    ///< in byte 6 of the rate and acceleration frames

/// The three frames of one sample: orientation (base), angular velocity (base + 1), acceleration (base + 2).
/// Values beyond the layout's ranges are clamped and flagged; the quaternion is normalised and given w ≥ 0.
std::array<CanFrame, 3> encode_imu_frames(const ImuSample& sample, std::uint8_t sequence,
                                          std::uint32_t base_id = kImuDefaultBaseId);

/// Reassembles samples from the three frames; frames of other ids are ignored, malformed IMU frames counted.
class ImuCanDecoder {
 public:
  explicit ImuCanDecoder(std::uint32_t base_id = kImuDefaultBaseId) : base_id_(base_id) {}

  /// True for the layout's three ids.
  bool is_imu_frame(const CanFrame& frame) const;
  /// Feeds one frame received at `time_s`; returns a sample once all three frames of one sequence number are in.
  /// A frame with a new sequence number discards an incomplete sample (counted in dropped_samples()).
  std::optional<ImuSample> on_frame(const CanFrame& frame, double time_s);

  std::uint64_t garbage() const { return garbage_; }                ///< IMU ids with the wrong DLC or flags
  std::uint64_t dropped_samples() const { return dropped_samples_; }  ///< incomplete samples discarded

 private:
  std::uint32_t base_id_;
  std::optional<std::uint8_t> sequence_;  // of the sample being assembled
  std::uint8_t parts_ = 0;                // bit i: frame base + i is in
  ImuSample partial_;
  std::uint64_t garbage_ = 0;
  std::uint64_t dropped_samples_ = 0;

  void begin_part(std::uint8_t sequence);
};

}  // namespace aakd
