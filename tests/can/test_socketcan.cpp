// SocketCAN: clear errors where there is no CAN; a loopback test where a vcan0 interface exists.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <net/if.h>

#include "executor/can/socketcan.hpp"
#include "models/error.hpp"

namespace aakd {
namespace {

using ::testing::HasSubstr;

std::string open_error(const std::string& name) {
  try {
    SocketCanTransport::open(name);
  } catch (const InputError& e) {
    return e.what();
  }
  return "opened";
}

TEST(SocketCan, MissingInterfaceIsAClearInputError) {
  EXPECT_THAT(open_error("can0x9"), HasSubstr("no CAN interface 'can0x9'"));
  EXPECT_THAT(open_error(""), HasSubstr("no CAN interface ''"));
}

TEST(SocketCan, NonCanInterfaceIsRefused) {
  // Loopback exists everywhere and is not CAN.
  EXPECT_THAT(open_error("lo"), HasSubstr("'lo'"));
  EXPECT_THAT(open_error("lo"), ::testing::Not(HasSubstr("opened")));
}

TEST(SocketCan, LoopbackOnVcan0) {
  if (::if_nametoindex("vcan0") == 0)
    GTEST_SKIP() << "no vcan0 here (needs 'modprobe vcan; ip link add dev vcan0 type vcan; ip link set up vcan0')";
  auto a = SocketCanTransport::open("vcan0");
  auto b = SocketCanTransport::open("vcan0");
  CanFrame f;
  f.id = 0x123;
  f.dlc = 3;
  f.data = {1, 2, 3};
  ASSERT_TRUE(a->send(f));
  EXPECT_EQ(b->receive(std::chrono::milliseconds(1000)), f);
  CanFrame ext = f;
  ext.extended = true;
  ext.id = 0x1ABCDEF0;
  ASSERT_TRUE(b->send(ext));
  EXPECT_EQ(a->receive(std::chrono::milliseconds(1000)), ext);
}

}  // namespace
}  // namespace aakd
