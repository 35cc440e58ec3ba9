// Interop with an independent SLCAN and MIT-mode implementation: Debian's python3-can 4.1 (slcan interface) on the
// other end of a pty, with the MIT packing written again in Python (double precision) inside the script below.
//  - Python as the motors: our SlcanHost sends commands; Python decodes them, prints JSON, and replies.
//  - Python as the executor: Python sends commands through our SlcanDevice (the emulator's adapter role, which must
//    survive python-can's C, S8, O, O); our side replies; Python decodes and prints.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "executor/can/mit_protocol.hpp"
#include "executor/can/slcan.hpp"

extern char** environ;

namespace aakd {
namespace {

using std::chrono::milliseconds;

constexpr const char* kPython = "/usr/bin/python3";  // Debian's interpreter: the one that sees python3-can
/// Generous for a loaded 2-core machine (python-can's import alone takes a few hundred ms); only failures wait it out.
constexpr milliseconds kPatience{15000};

constexpr const char* kScript = R"PY(
import can, json, sys
mode, channel, count = sys.argv[1], sys.argv[2], int(sys.argv[3])
P, V, KP, KD, T = (-12.5, 12.5), (-65.0, 65.0), (0.0, 500.0), (0.0, 5.0), (-18.0, 18.0)
def to_float(u, r, bits): return u * (r[1] - r[0]) / ((1 << bits) - 1) + r[0]
def to_uint(x, r, bits):
    x = min(max(x, r[0]), r[1])
    return int((x - r[0]) * ((1 << bits) - 1) / (r[1] - r[0]))
def out(obj): print(json.dumps(obj), flush=True)
bus = can.Bus(interface="slcan", channel=channel, bitrate=1000000, sleep_after_open=0)
out({"ready": True})
if mode == "motor":
    for _ in range(count):
        msg = bus.recv(timeout=10)
        if msg is None:
            out({"timeout": True}); break
        d = msg.data
        cmd = [to_float(d[0] << 8 | d[1], P, 16), to_float(d[2] << 4 | d[3] >> 4, V, 12),
               to_float((d[3] & 15) << 8 | d[4], KP, 12), to_float(d[5] << 4 | d[6] >> 4, KD, 12),
               to_float((d[6] & 15) << 8 | d[7], T, 12)]
        pu, vu, tu = to_uint(cmd[0], P, 16), to_uint(cmd[1], V, 12), to_uint(cmd[4], T, 12)
        reply = bytes([msg.arbitration_id, pu >> 8, pu & 255, vu >> 4, (vu & 15) << 4 | tu >> 8, tu & 255])
        bus.send(can.Message(arbitration_id=0, is_extended_id=False, data=reply))
        out({"id": msg.arbitration_id, "ext": msg.is_extended_id, "dlc": msg.dlc, "data": d.hex(), "command": cmd})
else:
    commands = [(1.0, -2.0, 20.0, 0.5, 3.0), (0, 0, 0, 0, 0), (15, 70, 600, 10, -20)]
    for i in range(count):
        p, v, kp, kd, t = commands[i % len(commands)]
        pu, vu, kpu, kdu, tu = (to_uint(p, P, 16), to_uint(v, V, 12), to_uint(kp, KP, 12), to_uint(kd, KD, 12),
                                to_uint(t, T, 12))
        data = bytes([pu >> 8, pu & 255, vu >> 4, (vu & 15) << 4 | kpu >> 8, kpu & 255, kdu >> 4,
                      (kdu & 15) << 4 | tu >> 8, tu & 255])
        bus.send(can.Message(arbitration_id=1 + i % 3, is_extended_id=False, data=data))
        msg = bus.recv(timeout=10)
        if msg is None:
            out({"timeout": True}); break
        d = msg.data
        out({"id": msg.arbitration_id, "dlc": msg.dlc, "motor": d[0], "sent": data.hex(),
             "state": [to_float(d[1] << 8 | d[2], P, 16), to_float(d[3] << 4 | d[4] >> 4, V, 12),
                       to_float((d[4] & 15) << 8 | d[5], T, 12)]})
bus.shutdown()
)PY";

/// A Python child with stdout and stderr on one pipe. Killed (by its pid) if the test ends early.
class PythonChild {
 public:
  explicit PythonChild(const std::vector<std::string>& args) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) return;
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(kPython));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (::posix_spawn(&pid_, kPython, &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
    ::close(fds[1]);
    out_ = fds[0];
  }
  ~PythonChild() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (out_ >= 0) ::close(out_);
  }
  bool started() const { return pid_ > 0; }

  /// The next line of output, or nullopt at end of output or after `timeout`. Everything read is kept in transcript().
  std::optional<std::string> line(milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      if (const auto nl = pending_.find('\n'); nl != std::string::npos) {
        std::string l = pending_.substr(0, nl);
        pending_.erase(0, nl + 1);
        return l;
      }
      const auto left = std::chrono::duration_cast<milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return std::nullopt;
      pollfd p{out_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char buffer[4096];
      const ssize_t n = ::read(out_, buffer, sizeof buffer);
      if (n <= 0) return std::nullopt;
      pending_.append(buffer, static_cast<std::size_t>(n));
      transcript_.append(buffer, static_cast<std::size_t>(n));
    }
  }
  /// Waits for exit; the exit status.
  int wait() {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  const std::string& transcript() const { return transcript_; }

 private:
  pid_t pid_ = -1;
  int out_ = -1;
  std::string pending_, transcript_;
};

bool python_can_available() {
  PythonChild probe({"-c", "import can"});
  return probe.started() && probe.wait() == 0;
}

nlohmann::json next_json(PythonChild& py) {
  while (auto l = py.line(kPatience)) {
    if (!l->empty() && l->front() == '{') return nlohmann::json::parse(*l);
  }
  return nlohmann::json();
}

#define SKIP_WITHOUT_PYTHON_CAN()                                                                   \
  if (::access(kPython, X_OK) != 0 || !python_can_available())                                       \
  GTEST_SKIP() << kPython << " with python-can is not available (Debian: apt-get install python3-can)"

TEST(PythonCanInterop, PythonMotorsDecodeOurCommandsAndWeDecodeTheirReplies) {
  SKIP_WITHOUT_PYTHON_CAN();
  PseudoTerminal pty = open_pseudo_terminal();
  SlcanHost host(std::move(pty.master), {.require_open_ack = false});  // python-can answers no commands
  const std::vector<MotorCommand> commands = {
      {1.0, -2.0, 20.0, 0.5, 3.0}, {0, 0, 0, 0, 0}, {-7.25, 31.0, 250.0, 2.5, -11.0}, {12.0, -64.0, 499.0, 4.9, 17.0}};
  PythonChild py({"-c", kScript, "motor", pty.slave_path, std::to_string(commands.size())});
  ASSERT_TRUE(py.started());
  ASSERT_TRUE(next_json(py).contains("ready")) << py.transcript();

  const MotorProtocol spine = spine_protocol();
  const MotorRanges& r = spine.ranges;
  for (std::size_t i = 0; i < commands.size(); ++i) {
    const std::uint32_t motor = 1 + static_cast<std::uint32_t>(i % 3);
    const EncodedCommand e = encode_command(commands[i], r, motor);
    ASSERT_TRUE(host.send(e.frame));
    const nlohmann::json seen = next_json(py);
    ASSERT_TRUE(seen.contains("command")) << py.transcript();
    EXPECT_EQ(seen["id"].get<std::uint32_t>(), motor);
    EXPECT_FALSE(seen["ext"].get<bool>());
    EXPECT_EQ(seen["dlc"].get<int>(), 8);
    // Python decodes the same bytes in double precision; ours is float32: they agree to float rounding (1e-5 is
    // ~100 float ulps at 500), and both sit within one quantum below the commanded value.
    const auto d = decode_command(e.frame, r);
    ASSERT_TRUE(d);
    const double py_cmd[5] = {seen["command"][0], seen["command"][1], seen["command"][2], seen["command"][3],
                              seen["command"][4]};
    const double ours[5] = {d->position_rad, d->velocity_radps, d->kp_Nm_per_rad, d->kd_Nms_per_rad, d->torque_ff_Nm};
    for (int k = 0; k < 5; ++k) EXPECT_NEAR(py_cmd[k], ours[k], 1e-5) << "field " << k << " of command " << i;
    EXPECT_NEAR(py_cmd[0], commands[i].position_rad, quantum(r.position_rad, kPositionBits));

    const auto frame = host.receive(kPatience);
    ASSERT_TRUE(frame) << py.transcript();
    const auto reply = decode_reply(*frame, spine);
    ASSERT_TRUE(reply) << to_string(*frame);
    EXPECT_EQ(reply->motor_id, motor);
    // The state Python reports is the command quantised twice (command, then reply): within two quanta.
    EXPECT_NEAR(reply->position_rad, commands[i].position_rad, 2 * quantum(r.position_rad, kPositionBits));
    EXPECT_NEAR(reply->velocity_radps, commands[i].velocity_radps, 2 * quantum(r.velocity_radps, kVelocityBits));
    EXPECT_NEAR(reply->effort, commands[i].torque_ff_Nm, 2 * quantum(r.reply_effort, kTorqueBits));
  }
  EXPECT_EQ(py.wait(), 0) << py.transcript();
  EXPECT_EQ(host.statistics().frames_received, commands.size());
}

TEST(PythonCanInterop, PythonExecutorTalksToOurEmulatedAdapter) {
  SKIP_WITHOUT_PYTHON_CAN();
  PseudoTerminal pty = open_pseudo_terminal();
  SlcanDevice device(std::move(pty.master));
  constexpr int kCommands = 6;
  PythonChild py({"-c", kScript, "executor", pty.slave_path, std::to_string(kCommands)});
  ASSERT_TRUE(py.started());
  ASSERT_TRUE(next_json(py).contains("ready")) << py.transcript();  // python-can sends without waiting for us

  const MotorProtocol spine = spine_protocol();
  const std::vector<MotorCommand> expected = {{1.0, -2.0, 20.0, 0.5, 3.0}, {0, 0, 0, 0, 0}, {15, 70, 600, 10, -20}};
  for (int i = 0; i < kCommands; ++i) {
    const auto frame = device.receive(kPatience);
    ASSERT_TRUE(frame) << py.transcript();
    // Python packed TV2, TV1, TV3 itself: the bytes must be ours, bit for bit.
    const auto motor = static_cast<std::uint32_t>(1 + i % 3);
    EXPECT_EQ(*frame, encode_command(expected[static_cast<std::size_t>(i % 3)], spine.ranges, motor).frame) << i;
    // The reference note's reply example: (0.5, −1, 2) → 01 85 1E 7E 08 E3 → (0.499924, −1, 2).
    ASSERT_TRUE(device.send(encode_reply({static_cast<std::uint8_t>(motor), 0.5, -1.0, 2.0, std::nullopt, std::nullopt},
                                         spine)));
    const nlohmann::json seen = next_json(py);
    ASSERT_TRUE(seen.contains("state")) << py.transcript();
    EXPECT_EQ(seen["id"].get<int>(), 0);
    EXPECT_EQ(seen["dlc"].get<int>(), 6);
    EXPECT_EQ(seen["motor"].get<std::uint32_t>(), motor);
    // The note's figures have 6 decimals; Python computes in double, the firmware in float32: 5e-6.
    EXPECT_NEAR(seen["state"][0].get<double>(), 0.499924, 5e-6);
    EXPECT_NEAR(seen["state"][1].get<double>(), -1.0, 5e-6);
    EXPECT_NEAR(seen["state"][2].get<double>(), 2.0, 5e-6);
  }
  EXPECT_TRUE(device.is_open());  // C, S8, O, O accepted
  EXPECT_EQ(device.bitrate(), 1'000'000);
  EXPECT_EQ(py.wait(), 0) << py.transcript();
  while (device.receive(milliseconds(50))) {
  }
  EXPECT_FALSE(device.is_open());  // python-can's shutdown() sends C
  EXPECT_EQ(device.statistics().garbage, 0u);
  EXPECT_EQ(device.statistics().errors, 0u);
}

}  // namespace
}  // namespace aakd
