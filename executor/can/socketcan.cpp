#include "executor/can/socketcan.hpp"

#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

#include "models/error.hpp"

#if __has_include(<linux/can.h>) && __has_include(<linux/can/raw.h>) && __has_include(<linux/if_arp.h>)
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <linux/if_arp.h>
#define AAKD_HAVE_SOCKETCAN 1
#else
#define AAKD_HAVE_SOCKETCAN 0
#endif

namespace aakd {
namespace {

/// Throws the "no such interface" / "not CAN" errors, which need no CAN support to detect.
void check_interface(const std::string& name) {
  if (name.empty() || name.size() >= IF_NAMESIZE || ::if_nametoindex(name.c_str()) == 0)
    throw InputError("no CAN interface '" + name + "' (create one with 'ip link add dev " + name +
                     " type vcan', or bring up a real adapter; see docs/can.md)");
#if AAKD_HAVE_SOCKETCAN
  const int probe = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (probe < 0) return;  // cannot probe the type; bind() below still reports a mismatch
  ifreq req{};
  std::strncpy(req.ifr_name, name.c_str(), IF_NAMESIZE - 1);
  const bool known = ::ioctl(probe, SIOCGIFHWADDR, &req) == 0;
  ::close(probe);
  if (known && req.ifr_hwaddr.sa_family != ARPHRD_CAN)
    throw InputError("interface '" + name + "' is not a CAN interface (link type " +
                     std::to_string(req.ifr_hwaddr.sa_family) + ", expected CAN " + std::to_string(ARPHRD_CAN) + ")");
#endif
}

}  // namespace

#if AAKD_HAVE_SOCKETCAN

std::unique_ptr<SocketCanTransport> SocketCanTransport::open(const std::string& interface_name) {
  check_interface(interface_name);
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0)
    throw InputError("CAN interface '" + interface_name + "': this kernel has no SocketCAN support (socket(AF_CAN): " +
                     std::strerror(errno) + ")");
  std::unique_ptr<SocketCanTransport> t(new SocketCanTransport(fd, interface_name));
  const can_err_mask_t errors = CAN_ERR_MASK;  // every error class is reported as an error frame, then counted
  ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errors, sizeof errors);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(::if_nametoindex(interface_name.c_str()));
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0)
    throw InputError("CAN interface '" + interface_name + "': cannot bind (" + std::strerror(errno) + ")");
  return t;
}

bool SocketCanTransport::send(const CanFrame& frame) {
  if (!is_valid(frame)) {
    ++statistics_.errors;
    return false;
  }
  can_frame raw{};
  raw.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0u) | (frame.remote ? CAN_RTR_FLAG : 0u);
  raw.can_dlc = frame.dlc;
  std::memcpy(raw.data, frame.data.data(), frame.dlc);
  while (true) {
    const ssize_t n = ::write(fd_, &raw, sizeof raw);
    if (n == static_cast<ssize_t>(sizeof raw)) {
      ++statistics_.frames_sent;
      return true;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
      ++statistics_.errors;  // transmit queue full: the bus is saturated or down
      return false;
    }
    throw std::system_error(n < 0 ? errno : EIO, std::generic_category(), name() + ": write");
  }
}

std::optional<CanFrame> SocketCanTransport::receive(std::chrono::microseconds timeout) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + timeout;
  while (true) {
    can_frame raw{};
    const ssize_t n = ::read(fd_, &raw, sizeof raw);
    if (n == static_cast<ssize_t>(sizeof raw)) {
      if (raw.can_id & CAN_ERR_FLAG) {
        ++statistics_.errors;
        continue;
      }
      CanFrame f;
      f.extended = (raw.can_id & CAN_EFF_FLAG) != 0;
      f.remote = (raw.can_id & CAN_RTR_FLAG) != 0;
      f.id = raw.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
      f.dlc = raw.can_dlc;
      if (!is_valid(f)) {
        ++statistics_.garbage;
        continue;
      }
      std::memcpy(f.data.data(), raw.data, f.dlc);
      ++statistics_.frames_received;
      return f;
    }
    if (n >= 0) {
      ++statistics_.garbage;  // short read: not a classic CAN frame
      continue;
    }
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) throw std::system_error(errno, std::generic_category(), name() + ": read");
    const auto now = Clock::now();
    if (now >= deadline) return std::nullopt;
    pollfd p{fd_, POLLIN, 0};
    const int ms = static_cast<int>(std::chrono::ceil<std::chrono::milliseconds>(deadline - now).count());
    if (::poll(&p, 1, ms) < 0 && errno != EINTR)
      throw std::system_error(errno, std::generic_category(), name() + ": poll");
  }
}

SocketCanTransport::~SocketCanTransport() { ::close(fd_); }

#else  // no SocketCAN headers: the type exists, opening explains why it cannot work here

std::unique_ptr<SocketCanTransport> SocketCanTransport::open(const std::string& interface_name) {
  check_interface(interface_name);
  throw InputError("CAN interface '" + interface_name + "': this build has no SocketCAN support (no <linux/can.h>)");
}
bool SocketCanTransport::send(const CanFrame&) { return false; }
std::optional<CanFrame> SocketCanTransport::receive(std::chrono::microseconds) { return std::nullopt; }
SocketCanTransport::~SocketCanTransport() { ::close(fd_); }

#endif

}  // namespace aakd
