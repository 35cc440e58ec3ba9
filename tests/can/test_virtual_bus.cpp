// The in-process bus: broadcast semantics, statistics, seeded fault injection, and the multi-bus group.
#include <gtest/gtest.h>

#include <thread>

#include "executor/can/mit_protocol.hpp"
#include "executor/can/virtual_bus.hpp"

namespace aakd {
namespace {

using std::chrono::microseconds;
using std::chrono::milliseconds;

CanFrame frame(std::uint32_t id, std::uint8_t byte = 0) {
  CanFrame f;
  f.id = id;
  f.dlc = 2;
  f.data[0] = byte;
  f.data[1] = static_cast<std::uint8_t>(~byte);
  return f;
}

TEST(VirtualBus, BroadcastsToEveryOtherEndpointInOrder) {
  VirtualBus bus("leg");
  auto a = bus.connect("a");
  auto b = bus.connect("b");
  auto c = bus.connect("c");
  EXPECT_EQ(a->name(), "virtual:leg/a");
  ASSERT_TRUE(a->send(frame(1, 10)));
  ASSERT_TRUE(a->send(frame(2, 20)));
  for (auto* rx : {b.get(), c.get()}) {
    EXPECT_EQ(rx->receive(microseconds(0)), frame(1, 10));
    EXPECT_EQ(rx->receive(microseconds(0)), frame(2, 20));
    EXPECT_FALSE(rx->receive(microseconds(0)));
    EXPECT_EQ(rx->statistics().frames_received, 2u);
  }
  EXPECT_FALSE(a->receive(microseconds(0)));  // a sender does not hear itself
  EXPECT_EQ(a->statistics().frames_sent, 2u);

  CanFrame bad = frame(0x800);  // 12 bits in a standard id
  EXPECT_FALSE(a->send(bad));
  EXPECT_EQ(a->statistics().errors, 1u);
}

TEST(VirtualBus, ReceiveWaitsForAFrameFromAnotherThread) {
  VirtualBus bus("leg");
  auto host = bus.connect("host");
  auto motor = bus.connect("motor");
  std::thread sender([&] {
    std::this_thread::sleep_for(milliseconds(5));
    motor->send(frame(7));
  });
  const auto got = host->receive(milliseconds(2000));  // generous: only the arrival matters, not the time
  sender.join();
  EXPECT_EQ(got, frame(7));
}

TEST(VirtualBus, DropsAreSeededAndNearTheRate) {
  auto run = [](std::uint64_t seed) {
    VirtualBus bus("b");
    auto tx = bus.connect("tx");
    auto rx = bus.connect("rx");
    tx->set_faults({.drop_rate = 0.2, .seed = seed});
    std::vector<std::uint32_t> arrived;
    for (std::uint32_t i = 0; i < 2000; ++i) {
      tx->send(frame(i % 0x7FF));
      if (auto f = rx->receive(microseconds(0))) arrived.push_back(f->id);
    }
    EXPECT_EQ(tx->fault_counts().dropped + arrived.size(), 2000u);
    return arrived;
  };
  const auto first = run(3);
  EXPECT_EQ(first, run(3));   // deterministic
  EXPECT_NE(first, run(4));   // and the seed matters
  // 2000 trials at p = 0.2: mean 400 lost, σ ≈ 18; ±5σ.
  EXPECT_NEAR(2000.0 - first.size(), 400.0, 90.0);
}

TEST(VirtualBus, DelayHoldsFramesBackAndKeepsTheirOrder) {
  VirtualBus bus("b");
  auto tx = bus.connect("tx");
  auto rx = bus.connect("rx");
  tx->set_faults({.delay = milliseconds(30)});
  tx->send(frame(1));
  tx->send(frame(2));
  EXPECT_FALSE(rx->receive(microseconds(0)));  // 30 ms is far longer than the two calls between
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(rx->receive(milliseconds(2000)), frame(1));
  EXPECT_GE(std::chrono::steady_clock::now() - start, milliseconds(20));
  EXPECT_EQ(rx->receive(milliseconds(2000)), frame(2));
  EXPECT_EQ(tx->fault_counts().delayed, 2u);
}

TEST(VirtualBus, CorruptionGarbageSilenceAndSelectiveDrops) {
  VirtualBus bus("b");
  auto tx = bus.connect("tx");
  auto rx = bus.connect("rx");

  tx->set_faults({.corrupt_rate = 1.0});
  const CanFrame sent = frame(5, 0x5A);
  tx->send(sent);
  const auto corrupted = rx->receive(microseconds(0));
  ASSERT_TRUE(corrupted);
  EXPECT_EQ(corrupted->id, sent.id);
  const unsigned diff = (corrupted->data[0] ^ sent.data[0]) | (corrupted->data[1] ^ sent.data[1]) << 8;
  EXPECT_EQ(__builtin_popcount(diff), 1);  // exactly one bit flipped

  tx->set_faults({.garbage_rate = 1.0});
  tx->send(sent);
  EXPECT_EQ(rx->receive(microseconds(0)), sent);
  EXPECT_TRUE(rx->receive(microseconds(0)));  // the random frame after it
  EXPECT_EQ(tx->fault_counts().garbage, 1u);

  tx->set_faults({.silent = true});
  tx->send(sent);
  EXPECT_FALSE(rx->receive(microseconds(0)));

  tx->set_faults({.drop_if = [](const CanFrame& f) { return f.id == 2; }});
  tx->send(frame(2));
  tx->send(frame(3));
  EXPECT_EQ(rx->receive(microseconds(0)), frame(3));
  EXPECT_FALSE(rx->receive(microseconds(0)));
}

TEST(VirtualBus, EndpointsMayComeAndGo) {
  auto bus = std::make_unique<VirtualBus>("b");
  auto a = bus->connect("a");
  {
    auto gone = bus->connect("gone");
  }
  auto b = bus->connect("b");
  bus.reset();  // endpoints keep the bus alive
  a->send(frame(1));
  EXPECT_EQ(b->receive(microseconds(0)), frame(1));
}

TEST(CanBusGroup, ServesSeveralBusesInRotation) {
  // Four limbs, four motors each, as in a 500 Hz loop: commands out, then replies gathered from all buses.
  constexpr int kBuses = 4, kMotorsPerBus = 4;
  std::vector<VirtualBus> buses;
  for (int i = 0; i < kBuses; ++i) buses.emplace_back("limb" + std::to_string(i));
  CanBusGroup group;
  std::vector<std::unique_ptr<VirtualBusEndpoint>> motors;
  for (auto& bus : buses) {
    group.add(bus.connect("host"));
    motors.push_back(bus.connect("motors"));
  }
  const MotorProtocol spine = spine_protocol();
  for (int b = 0; b < kBuses; ++b)
    for (int m = 1; m <= kMotorsPerBus; ++m)
      motors[b]->send(encode_reply({static_cast<std::uint8_t>(m), 0.1 * b, 0, 0, std::nullopt, std::nullopt}, spine));

  std::vector<std::size_t> order;
  int replies = 0;
  while (auto r = group.receive_any(microseconds(0))) {
    order.push_back(r->bus);
    const auto reply = decode_reply(r->frame, spine);
    ASSERT_TRUE(reply);
    EXPECT_NEAR(reply->position_rad, 0.1 * r->bus, quantum(spine.ranges.position_rad, kPositionBits));
    ++replies;
  }
  EXPECT_EQ(replies, kBuses * kMotorsPerBus);
  for (std::size_t i = 0; i < order.size(); ++i) EXPECT_EQ(order[i], i % kBuses);  // no bus starves another

  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(group.receive_any(milliseconds(3)));
  EXPECT_GE(std::chrono::steady_clock::now() - start, milliseconds(3));  // it waited the whole timeout
}

}  // namespace
}  // namespace aakd
