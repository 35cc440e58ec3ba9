#include "executor/can/virtual_bus.hpp"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <vector>

#include "models/error.hpp"

namespace aakd {
namespace detail {

struct QueuedFrame {
  std::chrono::steady_clock::time_point due;
  std::uint64_t sequence;  // ties at equal due time keep send order
  CanFrame frame;
};

struct Inbox {
  bool connected = true;
  std::vector<QueuedFrame> frames;  // sorted by (due, sequence)
  std::uint64_t overflowed = 0;     // frames lost because the inbox was full, not yet reported
};

struct VirtualBusState {
  std::string name;
  std::mutex mutex;
  std::condition_variable arrived;
  std::deque<Inbox> inboxes;  // one per endpoint slot; a deque, so references survive new connections
  std::uint64_t next_sequence = 0;

  /// Delivers to every connected endpoint except `from`. Caller holds the mutex.
  void deliver(std::size_t from, const CanFrame& frame, std::chrono::steady_clock::time_point due) {
    const QueuedFrame q{due, next_sequence++, frame};
    for (std::size_t i = 0; i < inboxes.size(); ++i) {
      Inbox& in = inboxes[i];
      if (i == from || !in.connected) continue;
      if (in.frames.size() >= VirtualBus::kInboxCapacity) {
        ++in.overflowed;
        continue;
      }
      const auto at = std::upper_bound(in.frames.begin(), in.frames.end(), q, [](const QueuedFrame& a, const QueuedFrame& b) {
        return a.due != b.due ? a.due < b.due : a.sequence < b.sequence;
      });
      in.frames.insert(at, q);
    }
  }
};

}  // namespace detail

VirtualBus::VirtualBus(std::string name) : state_(std::make_shared<detail::VirtualBusState>()) {
  state_->name = std::move(name);
}

const std::string& VirtualBus::name() const { return state_->name; }

std::unique_ptr<VirtualBusEndpoint> VirtualBus::connect(const std::string& endpoint_name) {
  std::size_t slot = 0;
  {
    std::lock_guard lock(state_->mutex);
    state_->inboxes.emplace_back();
    slot = state_->inboxes.size() - 1;
  }
  return std::unique_ptr<VirtualBusEndpoint>(new VirtualBusEndpoint(state_, slot, endpoint_name));
}

VirtualBusEndpoint::VirtualBusEndpoint(std::shared_ptr<detail::VirtualBusState> state, std::size_t slot,
                                       std::string name)
    : state_(std::move(state)), slot_(slot), name_(std::move(name)), rng_(faults_.seed) {}

VirtualBusEndpoint::~VirtualBusEndpoint() {
  std::lock_guard lock(state_->mutex);
  state_->inboxes[slot_].connected = false;
  state_->inboxes[slot_].frames.clear();
}

std::string VirtualBusEndpoint::name() const { return "virtual:" + state_->name + "/" + name_; }

void VirtualBusEndpoint::set_faults(CanFaultPlan plan) {
  faults_ = std::move(plan);
  rng_.seed(faults_.seed);
}

double VirtualBusEndpoint::uniform() {
  constexpr double kTwoToMinus53 = 1.0 / 9007199254740992.0;
  return static_cast<double>(rng_() >> 11) * kTwoToMinus53;  // 53 random bits: same sequence on every platform
}

CanFrame VirtualBusEndpoint::random_frame() {
  CanFrame f;
  f.id = static_cast<std::uint32_t>(rng_() % (CanFrame::kMaxStandardId + 1));
  f.dlc = static_cast<std::uint8_t>(rng_() % (CanFrame::kMaxDataLength + 1));
  for (std::size_t i = 0; i < f.dlc; ++i) f.data[i] = static_cast<std::uint8_t>(rng_());
  return f;
}

bool VirtualBusEndpoint::send(const CanFrame& frame) {
  if (!is_valid(frame)) {
    ++statistics_.errors;
    return false;
  }
  ++statistics_.frames_sent;
  const bool lost = faults_.silent || (faults_.drop_if && faults_.drop_if(frame)) ||
                    (faults_.drop_rate > 0 && uniform() < faults_.drop_rate);
  if (lost) {
    ++fault_counts_.dropped;
    return true;  // the sender cannot tell: on a real bus the frame just never arrives
  }
  CanFrame wire = frame;
  if (faults_.corrupt_rate > 0 && wire.dlc > 0 && !wire.remote && uniform() < faults_.corrupt_rate) {
    const auto bit = static_cast<std::size_t>(rng_() % (wire.dlc * 8u));
    wire.data[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    ++fault_counts_.corrupted;
  }
  const bool add_garbage = faults_.garbage_rate > 0 && uniform() < faults_.garbage_rate;
  const CanFrame garbage = add_garbage ? random_frame() : CanFrame{};
  const auto due = std::chrono::steady_clock::now() + faults_.delay;
  if (faults_.delay.count() > 0) ++fault_counts_.delayed;
  {
    std::lock_guard lock(state_->mutex);
    state_->deliver(slot_, wire, due);
    if (add_garbage) {
      state_->deliver(slot_, garbage, due);
      ++fault_counts_.garbage;
    }
  }
  state_->arrived.notify_all();
  return true;
}

std::optional<CanFrame> VirtualBusEndpoint::receive(std::chrono::microseconds timeout) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + timeout;
  std::unique_lock lock(state_->mutex);
  detail::Inbox& in = state_->inboxes[slot_];
  statistics_.errors += in.overflowed;
  in.overflowed = 0;
  while (true) {
    const auto now = Clock::now();
    if (!in.frames.empty() && in.frames.front().due <= now) {
      const CanFrame f = in.frames.front().frame;
      in.frames.erase(in.frames.begin());
      ++statistics_.frames_received;
      return f;
    }
    if (now >= deadline) return std::nullopt;
    // Wake for a new frame, for the first queued frame falling due, or at the deadline.
    const auto wake = in.frames.empty() ? deadline : std::min(deadline, in.frames.front().due);
    state_->arrived.wait_until(lock, wake);
  }
}

}  // namespace aakd
