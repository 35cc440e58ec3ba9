#pragma once
/// An in-process CAN bus for tests and the motor emulator: any number of endpoints, each a CanTransport; a frame sent
/// by one endpoint reaches every other endpoint (CAN is a broadcast bus; the sender does not hear itself).
///
///   VirtualBus bus("leg_left");
///   auto host = bus.connect("host");
///   auto motors = bus.connect("emulator");
///   motors->set_faults({.drop_rate = 0.1, .delay = std::chrono::milliseconds(2), .seed = 7});
///
/// Deterministic: faults come from a seeded generator per endpoint, so the same sends give the same losses. Thread
/// safe (a mutex per bus): an emulator may run in its own thread, and receive(timeout) then really waits.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>

#include "executor/can/transport.hpp"

namespace aakd {

/// Faults applied to the frames one endpoint sends, in this order: silent / drop_if, drop_rate, corrupt_rate, delay,
/// then garbage_rate (a random frame after the real one).
struct CanFaultPlan {
  double drop_rate = 0;     ///< probability that a frame is lost
  double corrupt_rate = 0;  ///< probability that one data bit of a frame is flipped (a frame that is not what was sent)
  double garbage_rate = 0;  ///< probability that a random frame (random id, DLC and data) follows a frame
  std::chrono::microseconds delay{0};       ///< every frame arrives this much later
  bool silent = false;                      ///< nothing arrives: a node that stopped answering
  std::function<bool(const CanFrame&)> drop_if{};  ///< drops the frames it returns true for (e.g. one motor's replies)
  std::uint64_t seed = 1;                   ///< seeds this endpoint's fault generator
};

/// How often each fault fired on one endpoint.
struct CanFaultCounts {
  std::uint64_t dropped = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t garbage = 0;
  std::uint64_t delayed = 0;
};

namespace detail {
struct VirtualBusState;
}

class VirtualBusEndpoint;

class VirtualBus {
 public:
  explicit VirtualBus(std::string name);
  /// A new endpoint on this bus. It may outlive the VirtualBus object (the bus state is shared).
  std::unique_ptr<VirtualBusEndpoint> connect(const std::string& endpoint_name);
  const std::string& name() const;

  /// Frames an endpoint's inbox holds before it loses new ones (a receive FIFO), counted as errors on that endpoint.
  static constexpr std::size_t kInboxCapacity = 4096;

 private:
  std::shared_ptr<detail::VirtualBusState> state_;
};

class VirtualBusEndpoint final : public CanTransport {
 public:
  ~VirtualBusEndpoint() override;

  bool send(const CanFrame& frame) override;
  std::optional<CanFrame> receive(std::chrono::microseconds timeout) override;
  std::string name() const override;

  /// Faults for the frames this endpoint sends from now on (replaces the previous plan and reseeds).
  void set_faults(CanFaultPlan plan);
  const CanFaultCounts& fault_counts() const { return fault_counts_; }

 private:
  friend class VirtualBus;
  VirtualBusEndpoint(std::shared_ptr<detail::VirtualBusState> state, std::size_t slot, std::string name);
  double uniform();  // in [0, 1), from rng_
  CanFrame random_frame();

  std::shared_ptr<detail::VirtualBusState> state_;
  std::size_t slot_;
  std::string name_;
  CanFaultPlan faults_;
  CanFaultCounts fault_counts_;
  std::mt19937_64 rng_;
};

}  // namespace aakd
