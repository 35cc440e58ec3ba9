#include "executor/can/transport.hpp"

#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <system_error>
#include <thread>

#include "models/error.hpp"

namespace aakd {

std::size_t CanBusGroup::add(std::unique_ptr<CanTransport> bus) {
  AAKD_DEMAND(bus != nullptr, "CanBusGroup::add: null bus");
  buses_.push_back(std::move(bus));
  return buses_.size() - 1;
}

std::optional<CanBusGroup::Received> CanBusGroup::take_ready() {
  for (std::size_t k = 0; k < buses_.size(); ++k) {
    const std::size_t i = (next_ + k) % buses_.size();
    if (auto frame = buses_[i]->receive(std::chrono::microseconds::zero())) {
      next_ = (i + 1) % buses_.size();
      return Received{i, *frame};
    }
  }
  return std::nullopt;
}

std::optional<CanBusGroup::Received> CanBusGroup::receive_any(std::chrono::microseconds timeout) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + timeout;
  std::vector<pollfd> fds;
  bool has_virtual = false;
  for (const auto& bus : buses_) {
    const int fd = bus->wait_descriptor();
    if (fd >= 0) fds.push_back(pollfd{fd, POLLIN, 0});
    else has_virtual = true;
  }
  while (true) {
    if (auto r = take_ready()) return r;
    const auto now = Clock::now();
    if (now >= deadline) return std::nullopt;
    const auto wait = std::chrono::ceil<std::chrono::microseconds>(deadline - now);
    if (has_virtual || fds.empty()) {
      std::this_thread::sleep_for(std::min(wait, kVirtualRecheck));  // virtual buses have nothing to poll
      continue;
    }
    // poll() counts in milliseconds; round up so a short wait still waits rather than spinning.
    const int wait_ms = static_cast<int>(std::chrono::ceil<std::chrono::milliseconds>(wait).count());
    if (::poll(fds.data(), fds.size(), wait_ms) < 0 && errno != EINTR)
      throw std::system_error(errno, std::generic_category(), "CanBusGroup: poll");
  }
}

}  // namespace aakd
