// SLCAN: syntax (the reference note's lines, §9–10), parser robustness, and both roles over a real pty (openpty, in
// process, no external tool).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <thread>

#include "executor/can/mit_protocol.hpp"
#include "executor/can/slcan.hpp"
#include "models/error.hpp"

namespace aakd {
namespace {

using std::chrono::microseconds;
using std::chrono::milliseconds;
using ::testing::HasSubstr;

/// Long enough for a pty round trip on a loaded 2-core machine; the tests never wait for it unless something is wrong.
constexpr milliseconds kPatience{2000};

CanFrame tv2_to_motor1() { return encode_command({1.0, -2.0, 20.0, 0.5, 3.0}, spine_protocol().ranges, 1).frame; }

// ---- syntax ----

TEST(Slcan, FormatsFramesLikePythonCan) {
  // python-can 4.1 sent exactly this line for TV2 to id 1 (reference note §10).
  EXPECT_EQ(slcan_format_frame(tv2_to_motor1()), "t00188A3C7C00A3199954\r");
  CanFrame ext;
  ext.id = 0x12345678;
  ext.extended = true;
  ext.dlc = 3;
  ext.data = {0x01, 0x02, 0xAB};
  EXPECT_EQ(slcan_format_frame(ext), "T1234567830102AB\r");
  CanFrame rtr;
  rtr.id = 0x7FF;
  rtr.remote = true;
  rtr.dlc = 4;
  EXPECT_EQ(slcan_format_frame(rtr), "r7FF4\r");
  EXPECT_EQ(slcan_format_frame(ext, 61234), "T1234567830102AB04D2\r");  // 61234 ms wraps to 1234 = 0x04D2
}

TEST(Slcan, ParsesFramesWithAndWithoutTimestamps) {
  const auto tv1 = slcan_parse_frame("t00187FFF7FF0000007FF1A2B", true);  // TV1 with a timestamp (note §10)
  ASSERT_TRUE(tv1);
  EXPECT_EQ(tv1->id, 1u);
  EXPECT_EQ(tv1->dlc, 8);
  EXPECT_EQ(tv1->data, (std::array<std::uint8_t, 8>{0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x07, 0xFF}));
  EXPECT_FALSE(slcan_parse_frame("t00187FFF7FF0000007FF1A2B", false));  // a host never sends timestamps
  const auto ext = slcan_parse_frame("T1234567830102ab", false);  // lowercase hex is accepted
  ASSERT_TRUE(ext);
  EXPECT_TRUE(ext->extended);
  EXPECT_EQ(ext->id, 0x12345678u);
  EXPECT_EQ(ext->data[2], 0xAB);
  const auto rtr = slcan_parse_frame("R000000012", false);
  ASSERT_TRUE(rtr);
  EXPECT_TRUE(rtr->remote && rtr->extended);
  EXPECT_EQ(rtr->dlc, 2);
  EXPECT_TRUE(slcan_parse_frame("t1000", false));  // DLC 0

  for (const char* bad : {"", "t", "t10", "t1001", "t10021", "t1002113", "t10021133F", "t8001AA", "tG0011A",
                          "t1009", "T2000000011A", "T123456781G0", "x1001AA", "t1001A\x01"})
    EXPECT_FALSE(slcan_parse_frame(bad, false)) << '"' << bad << '"';
}

TEST(Slcan, BitrateCodes) {
  EXPECT_EQ(slcan_bitrate_code(1'000'000), 8);
  EXPECT_EQ(slcan_bitrate_code(800'000), 7);  // Lawicel's S7; python-can sends S7 for 750k
  EXPECT_EQ(slcan_bitrate_code(10'000), 0);
  EXPECT_THROW(slcan_bitrate_code(750'000), InputError);
  EXPECT_EQ(slcan_bitrate_of_code(8), 1'000'000);
  EXPECT_EQ(slcan_bitrate_of_code(9), 83'300);
  EXPECT_FALSE(slcan_bitrate_of_code(10));
}

TEST(SlcanLineSplitter, ReassemblesSplitReadsAndBoundsGarbage) {
  SlcanLineSplitter s;
  const std::string stream = "t00188A3C7C00A3199954\r\r\az\rF00\r";
  for (char c : stream) s.feed(std::string_view(&c, 1));  // one byte per read: the worst split
  EXPECT_EQ(s.next()->text, "t00188A3C7C00A3199954");
  EXPECT_EQ(s.next()->text, "");
  const auto bel = s.next();
  EXPECT_EQ(bel->terminator, kSlcanError);
  EXPECT_EQ(s.next()->text, "z");
  EXPECT_EQ(s.next()->text, "F00");
  EXPECT_FALSE(s.next());

  s.feed(std::string(10000, 'x'));  // a runaway line stays bounded in memory
  EXPECT_LE(s.pending(), kSlcanMaxLineLength);
  s.feed("\rt1000\r\n");
  const auto overlong = s.next();
  ASSERT_TRUE(overlong);
  EXPECT_TRUE(overlong->overlong);
  EXPECT_EQ(s.next()->text, "t1000");  // the line feed after CR is ignored
  s.feed("t10");
  EXPECT_FALSE(s.next());  // a partial line waits for its terminator
  s.feed("0\r");
  EXPECT_EQ(s.next()->text, "t100");
}

// ---- both roles over a pty ----

/// An emulated adapter on a pty master, served by a thread while the host under test runs in the test's thread.
class PtyAdapter {
 public:
  PtyAdapter() : pty_(open_pseudo_terminal()), device_(std::move(pty_.master)) {}
  ~PtyAdapter() { stop(); }
  const std::string& path() const { return pty_.slave_path; }
  SlcanDevice& device() { return device_; }
  /// Serves commands in a thread, echoing every transmitted frame back with id + 1 (a stand-in for a motor).
  void serve() {
    server_ = std::thread([this] {
      while (!stop_) {
        if (auto f = device_.receive(milliseconds(5))) {
          CanFrame echo = *f;
          echo.id = f->id + 1;
          device_.send(echo);
        }
      }
    });
  }
  void stop() {
    stop_ = true;
    if (server_.joinable()) server_.join();
  }

 private:
  PseudoTerminal pty_;
  SlcanDevice device_;
  std::atomic<bool> stop_{false};
  std::thread server_;
};

TEST(SlcanOverPty, HostOpensTheAdapterAndFramesGoBothWays) {
  PtyAdapter adapter;
  adapter.serve();
  auto host = SlcanHost::open(adapter.path(), {.bitrate = 500'000});
  EXPECT_EQ(host->name(), "slcan:" + adapter.path());
  const CanFrame command = tv2_to_motor1();
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(host->send(command));
  for (int i = 0; i < 50; ++i) {
    const auto echo = host->receive(kPatience);
    ASSERT_TRUE(echo) << i;
    EXPECT_EQ(echo->id, 2u);
    EXPECT_EQ(echo->data, command.data);
  }
  adapter.stop();
  EXPECT_TRUE(adapter.device().is_open());
  EXPECT_EQ(adapter.device().bitrate(), 500'000);
  EXPECT_EQ(adapter.device().statistics().frames_received, 50u);
  EXPECT_EQ(host->statistics().frames_sent, 50u);
  EXPECT_EQ(host->statistics().frames_received, 50u);
  EXPECT_EQ(host->statistics().garbage, 0u);  // the z acknowledgements are not garbage
}

TEST(SlcanOverPty, DeviceAnswersLikeALenientLawicelAdapter) {
  PseudoTerminal pty = open_pseudo_terminal();
  SlcanDevice device(std::move(pty.master));
  SerialPort client = SerialPort::open(pty.slave_path, 115200);
  auto exchange = [&](const std::string& sent) {
    client.write_some(sent);
    while (device.receive(milliseconds(20))) {
    }
    std::string answer;
    for (int i = 0; i < 20 && client.wait_readable(milliseconds(20)); ++i) client.read_available(answer);
    return answer;
  };
  EXPECT_EQ(exchange("t1001AA\r"), "\a");           // transmit while closed: BEL
  EXPECT_EQ(exchange("C\rS8\rO\rO\r"), "\r\r\r\r");   // python-can's open sequence, double O included
  EXPECT_FALSE(device.listen_only());
  EXPECT_EQ(device.bitrate(), 1'000'000);
  EXPECT_EQ(exchange("S6\r"), "\a");                 // no bit-rate change while open
  EXPECT_EQ(exchange("V\rv\rN\rF\r"), "V0101\rv0101\rNAKD1\rF00\r");
  EXPECT_EQ(exchange("Q\rt1\rS\r"), "\a\a\a");       // unknown command, malformed frame, S with no digit
  EXPECT_EQ(device.statistics().garbage, 2u);        // Q and the malformed frame; a refused S is only an error
  client.write_some("t00188A3C7C00A3199954\r");
  const auto f = device.receive(kPatience);
  ASSERT_TRUE(f);
  EXPECT_EQ(*f, tv2_to_motor1());
  std::string ack;
  while (ack.size() < 2 && client.wait_readable(kPatience)) client.read_available(ack);
  EXPECT_EQ(ack, "z\r");
  EXPECT_EQ(exchange("C\rZ1\rO\r"), "\r\r\r");         // timestamps on
  ASSERT_TRUE(device.send(tv2_to_motor1()));
  std::string pushed;
  while (pushed.size() < 26 && client.wait_readable(kPatience)) client.read_available(pushed);
  ASSERT_EQ(pushed.size(), 26u);  // t + 3 + 1 + 16 + 4 timestamp digits + CR
  EXPECT_EQ(slcan_parse_frame(std::string_view(pushed).substr(0, 25), true), tv2_to_motor1());
  EXPECT_EQ(exchange("C\r"), "\r");
  EXPECT_FALSE(device.send(tv2_to_motor1()));  // a closed adapter forwards nothing
  EXPECT_EQ(exchange("L\r"), "\r");
  EXPECT_TRUE(device.listen_only());
  EXPECT_EQ(exchange("t1001AA\r"), "\a");  // listen-only: no transmit
}

TEST(SlcanOverPty, HostCountsGarbageAndBellAndSkipsThem) {
  PseudoTerminal pty = open_pseudo_terminal();
  SerialPort adapter = std::move(pty.master);
  auto host = std::make_unique<SlcanHost>(SerialPort::open(pty.slave_path, 115200),
                                          SlcanHostOptions{.require_open_ack = false});
  // What a flaky adapter might push: noise, a half line, an overlong line, BEL, then good frames split mid-line.
  adapter.write_some("hello\rt12\r" + std::string(100, '7') + "\r\a");
  adapter.write_some("t00188A3C7C00");
  adapter.write_some("A3199954\rz\rZ\rF08\rV1013\rt00187FFF7FF0000007FF1A2B\r");
  EXPECT_EQ(host->receive(kPatience), tv2_to_motor1());
  const auto tv1 = host->receive(kPatience);
  ASSERT_TRUE(tv1);
  EXPECT_EQ(tv1->data[0], 0x7F);
  EXPECT_FALSE(host->receive(milliseconds(10)));
  EXPECT_EQ(host->statistics().garbage, 3u);  // hello, t12, the overlong line
  EXPECT_EQ(host->statistics().errors, 1u);   // the BEL
  EXPECT_EQ(host->last_status(), 0x08);
  EXPECT_EQ(host->statistics().frames_received, 2u);
}

TEST(SlcanOverPty, OpenFailsClearly) {
  EXPECT_THAT(
      [] {
        try {
          SlcanHost::open("/dev/aakd-no-such-adapter");
        } catch (const InputError& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      HasSubstr("/dev/aakd-no-such-adapter: cannot open serial port"));

  PseudoTerminal silent = open_pseudo_terminal();  // nobody answers on the master side
  try {
    SlcanHost::open(silent.slave_path, {.open_timeout = milliseconds(50)});
    ADD_FAILURE() << "opened a silent port";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no answer from an SLCAN adapter within 50 ms"));
  }
  EXPECT_THROW(SlcanHost::open(silent.slave_path, {.bitrate = 750'000}), InputError);
}

}  // namespace
}  // namespace aakd
