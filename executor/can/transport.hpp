#pragma once
/// The transport interface every CAN backend implements (virtual bus, SLCAN, SocketCAN), and a group of buses served
/// together (one bus per limb, for example).
///
/// Real-time use: send() and receive(0) never block; receive(timeout) blocks at most `timeout`. A 500 Hz loop with
/// 16 motors on 4 buses sends its 16 commands, then calls CanBusGroup::receive_any(deadline − now) until every reply
/// is in or the deadline passes: one poll() over all the buses' descriptors, no threads.
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "executor/can/can_frame.hpp"

namespace aakd {

/// Counters kept by every transport.
struct CanBusStatistics {
  std::uint64_t frames_sent = 0;      ///< frames handed to the bus
  std::uint64_t frames_received = 0;  ///< well-formed frames delivered by receive()
  std::uint64_t errors = 0;           ///< refused sends (buffer full, channel closed), bus error frames, BEL replies
  std::uint64_t garbage = 0;          ///< input that was not a frame at this layer (malformed SLCAN lines, …), skipped
};

class CanTransport {
 public:
  virtual ~CanTransport() = default;
  CanTransport(const CanTransport&) = delete;
  CanTransport& operator=(const CanTransport&) = delete;

  /// Hands one frame to the bus without blocking. False (and errors + 1) when it cannot be taken now.
  /// Throws std::system_error when the device itself has failed (unplugged adapter, closed pty).
  virtual bool send(const CanFrame& frame) = 0;
  /// The next received frame, waiting at most `timeout` (zero: only what is already there).
  virtual std::optional<CanFrame> receive(std::chrono::microseconds timeout) = 0;
  /// Human name for messages ("slcan:/dev/ttyACM0", "socketcan:can0", "virtual:leg_left/host").
  virtual std::string name() const = 0;
  /// A descriptor that poll() reports readable when input may have arrived, or -1 when there is none (virtual bus).
  virtual int wait_descriptor() const { return -1; }

  const CanBusStatistics& statistics() const { return statistics_; }

 protected:
  CanTransport() = default;
  CanBusStatistics statistics_;
};

/// Several buses used together. Frames are returned from the buses in rotation, so a busy bus cannot starve another.
class CanBusGroup {
 public:
  struct Received {
    std::size_t bus = 0;  ///< index in the group
    CanFrame frame;
  };

  /// Adds a bus; returns its index.
  std::size_t add(std::unique_ptr<CanTransport> bus);
  std::size_t size() const { return buses_.size(); }
  CanTransport& bus(std::size_t index) { return *buses_.at(index); }
  const CanTransport& bus(std::size_t index) const { return *buses_.at(index); }

  /// The next frame from any bus, waiting at most `timeout`: one poll() over the buses that have a descriptor; buses
  /// without one (virtual) are re-checked every kVirtualRecheck.
  std::optional<Received> receive_any(std::chrono::microseconds timeout);

  static constexpr std::chrono::microseconds kVirtualRecheck{100};

 private:
  std::optional<Received> take_ready();

  std::vector<std::unique_ptr<CanTransport>> buses_;
  std::size_t next_ = 0;  // bus to look at first
};

}  // namespace aakd
