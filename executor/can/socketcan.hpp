#pragma once
/// SocketCAN (Linux AF_CAN raw sockets): can0, vcan0, slcan0 (slcand), gs_usb adapters. Builds everywhere; where the
/// kernel or the C library has no CAN support, opening fails with a clear InputError. Kernel headers stay in the .cpp.
#include <memory>
#include <string>

#include "executor/can/transport.hpp"

namespace aakd {

class SocketCanTransport final : public CanTransport {
 public:
  /// Opens a raw CAN socket bound to `interface_name`, non-blocking, with bus-error reporting on.
  /// Throws InputError "no CAN interface 'can0'" when there is no such interface, and a clear message when it is not
  /// a CAN interface or this system has no SocketCAN.
  static std::unique_ptr<SocketCanTransport> open(const std::string& interface_name);
  ~SocketCanTransport() override;

  bool send(const CanFrame& frame) override;
  /// Error frames from the controller (bus-off, error passive, lost arbitration …) are counted as errors, not returned.
  std::optional<CanFrame> receive(std::chrono::microseconds timeout) override;
  std::string name() const override { return "socketcan:" + interface_; }
  int wait_descriptor() const override { return fd_; }

 private:
  SocketCanTransport(int fd, std::string interface_name) : fd_(fd), interface_(std::move(interface_name)) {}
  int fd_;
  std::string interface_;
};

}  // namespace aakd
