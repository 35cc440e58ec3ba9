// `aakd execute PLAN --robot ROBOT.yaml` end to end, as a user runs it: `aakd emulate --create-ptys` stands in for
// the motor boards on the shipped robot config's four SLCAN buses (ptys linked at /tmp/aakd-can/*), the executor
// runs pre-flight, ramp, the landing controller on a standing plan, then damping and motor-off; the robot log
// validates like a simulation log, the robot stands (no fall in the emulator's summary) and the report shows it.
// Real time on shared device paths: label `realtime`.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "models/io.hpp"
#include "tests/validate/validate_fixtures.hpp"
#include "trajectories/trajectory_io.hpp"

namespace aakd {
namespace {

namespace fs = std::filesystem;

const std::string kAakd = std::string(AAKD_BINARY_DIR) + "/cli/aakd";
const std::string kRobot = std::string(AAKD_SOURCE_DIR) + "/models/robots/mit_humanoid.robot.yaml";
constexpr double kEmulatorSeconds = 30;          // outlives the run; killed at the end
constexpr auto kPtyWait = std::chrono::seconds(10);
constexpr auto kEmulatorExitWait = std::chrono::seconds(10);

int shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// The process is alive: it exists and is not a zombie (the emulator's parent shell is gone, and nothing may reap it).
bool alive(const std::string& pid) {
  std::ifstream stat("/proc/" + pid + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return false;
  const auto state = line.rfind(") ");  // the command name in parentheses may contain spaces
  return state != std::string::npos && line.compare(state + 2, 1, "Z") != 0;
}

TEST(ExecuteRobotCli, StandingPlanOverTheEmulatorCompletesAndItsLogValidates) {
  const fs::path dir = fs::temp_directory_path() / ("aakd_execute_robot_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path plan = dir / "stand.csv", log = dir / "stand.robot.csv", html = dir / "robot.html";
  write_trajectory(test::standing_plan(load_model(test::kHumanoidUrdf), 35), plan);

  const fs::path emulator_pid = dir / "emulator.pid";
  ASSERT_EQ(shell(kAakd + " emulate " + kRobot + " --create-ptys --plan " + plan.string() + " --duration " +
                  std::to_string(kEmulatorSeconds) + " > " + (dir / "emulator.log").string() + " 2>&1 & echo $! > " +
                  emulator_pid.string()),
            0);
  const auto deadline = std::chrono::steady_clock::now() + kPtyWait;
  while (!fs::exists("/tmp/aakd-can/left_arm") && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const int code = shell(kAakd + " execute " + plan.string() + " --robot " + kRobot + " -o " + log.string() +
                         " --json --report " + html.string() + " > " + (dir / "run.json").string() + " 2> " +
                         (dir / "run.err").string());
  // SIGTERM: the emulator stops and prints its summary; wait for it, the summary is checked below.
  std::string pid = read_text_file(emulator_pid);
  pid.erase(pid.find_last_not_of(" \n") + 1);
  shell("kill " + pid + " 2>/dev/null");
  const auto exit_deadline = std::chrono::steady_clock::now() + kEmulatorExitWait;
  while (alive(pid) && std::chrono::steady_clock::now() < exit_deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const std::string out = read_text_file(dir / "run.json");
  EXPECT_EQ(code, 0) << out << read_text_file(dir / "run.err");
  ASSERT_TRUE(nlohmann::json::accept(out)) << out;
  const nlohmann::json run = nlohmann::json::parse(out);
  EXPECT_TRUE(run["completed"].get<bool>()) << out;
  EXPECT_EQ(run["final_state"], "done");
  EXPECT_TRUE(fs::exists(html));
  // The robot log is a trajectory file that the validator judges like any other.
  const Trajectory t = read_trajectory(log);
  EXPECT_EQ(t.metadata.kind, TrajectoryKind::Log);
  EXPECT_EQ(t.samples(), run["ticks"].get<int>());
  EXPECT_EQ(shell(kAakd + " validate " + log.string() + " --model " + test::kHumanoidUrdf + " > /dev/null"), 0);
  // The robot stood: no collision point (knee, hand, head, torso) touched the ground while the host was in control.
  const std::string emulator = read_text_file(dir / "emulator.log");
  EXPECT_THAT(emulator, testing::HasSubstr("host engaged the motors, released them at"));
  EXPECT_THAT(emulator, testing::Not(testing::HasSubstr("FALL"))) << emulator;
  if (HasFailure()) std::cerr << "kept for inspection: " << dir << "\n";  // logs, plan, report
  else fs::remove_all(dir);
}

}  // namespace
}  // namespace aakd
