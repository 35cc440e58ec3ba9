#pragma once
/// A plain CAN 2.0 frame, independent of any vendor API (SocketCAN, SLCAN, adapters all convert to and from this).
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace aakd {

struct CanFrame {
  static constexpr std::uint32_t kMaxStandardId = 0x7FF;       ///< 11-bit identifier
  static constexpr std::uint32_t kMaxExtendedId = 0x1FFFFFFF;  ///< 29-bit identifier
  static constexpr std::size_t kMaxDataLength = 8;              ///< classic CAN payload, bytes

  std::uint32_t id = 0;   ///< 11-bit unless `extended`
  std::uint8_t dlc = 0;   ///< 0..8 data bytes
  std::array<std::uint8_t, kMaxDataLength> data{};  ///< bytes past `dlc` are ignored (and kept zero by our code)
  bool extended = false;  ///< 29-bit identifier
  bool remote = false;    ///< remote transmission request (no data bytes on the wire)

  /// Frames are equal when id, flags, dlc and the first `dlc` data bytes agree (remote frames carry no data).
  friend bool operator==(const CanFrame& a, const CanFrame& b) {
    if (a.id != b.id || a.dlc != b.dlc || a.extended != b.extended || a.remote != b.remote) return false;
    if (a.remote) return true;
    for (std::size_t i = 0; i < a.dlc && i < kMaxDataLength; ++i)
      if (a.data[i] != b.data[i]) return false;
    return true;
  }
};

/// True when the id fits its width and dlc <= 8.
inline bool is_valid(const CanFrame& f) {
  return f.dlc <= CanFrame::kMaxDataLength &&
         f.id <= (f.extended ? CanFrame::kMaxExtendedId : CanFrame::kMaxStandardId);
}

/// "0x001 [8] 7F FF 7F F0 00 00 07 FF" (extended ids get 8 digits, remote frames "R"), for messages and logs.
std::string to_string(const CanFrame& f);

}  // namespace aakd
