// `aakd execute --sim` simulates the terrain the plan was solved on (its motion spec), not a flat floor: a robot
// standing on the back flip's 0.4 m platform stays up there and stands; with a config whose terrain is the bare
// floor, the same plan starts 0.4 m in the air and falls.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "landing_test_models.hpp"
#include "models/io.hpp"
#include "trajectories/trajectory_io.hpp"

namespace aakd {
namespace {

namespace fs = std::filesystem;

const std::string kAakd = std::string(AAKD_BINARY_DIR) + "/cli/aakd";
const fs::path kBackflip = fs::path(AAKD_SOURCE_DIR) / "problems/motions/backflip.yaml";
constexpr double kPlatformTop_m = 0.4;  // backflip.yaml: a box 0.4 m high under the start

int shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct ExecuteRun {
  int code = -1;
  nlohmann::json outcome;
};

ExecuteRun execute(const fs::path& plan, const std::string& extra) {
  const fs::path out = plan.parent_path() / "run.json";
  ExecuteRun r;
  r.code = shell(kAakd + " execute " + plan.string() + " --sim --json --model " + testing::landing_humanoid_urdf() +
                 " " + extra + " > " + out.string() + " 2> /dev/null");
  const std::string text = read_text_file(out);
  if (nlohmann::json::accept(text)) r.outcome = nlohmann::json::parse(text);
  return r;
}

TEST(ExecuteTerrain, ThePlansPlatformHoldsTheRobot) {
  const fs::path dir = fs::temp_directory_path() / ("aakd_execute_terrain_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const Model& model = testing::landing_humanoid();
  VecXd q = testing::crouched_configuration(model, 0);
  q[2] += kPlatformTop_m;  // on the platform, at x = y = 0 (inside its footprint)
  constexpr double kKnot_s = 0.025;
  constexpr int kKnots = 9;
  Trajectory plan = testing::still_plan(model, q, kKnots, kKnots, kKnot_s);  // no flight: it stands to the end
  plan.metadata.motion_spec_yaml = read_text_file(kBackflip);
  const fs::path path = dir / "stand_on_platform.csv";
  write_trajectory(plan, path);

  const ExecuteRun on_platform = execute(path, "");
  ASSERT_TRUE(on_platform.outcome.is_object()) << "no JSON outcome";
  EXPECT_EQ(on_platform.code, 0) << on_platform.outcome.dump(2);
  // Standing on the platform's top: the base stays within a few cm of where it started.
  EXPECT_NEAR(on_platform.outcome["base_height_m"].get<double>(), q[2], 0.05) << on_platform.outcome.dump(2);

  const fs::path flat = dir / "flat.yaml";
  {
    std::ofstream f(flat);
    f << "terrain: {ground_height: 0.0, friction: 0.8}\n";
  }
  const ExecuteRun on_floor = execute(path, "--config " + flat.string());
  EXPECT_EQ(on_floor.code, 1) << on_floor.outcome.dump(2);  // a 0.4 m fall: no longer standing as planned
  fs::remove_all(dir);
}

}  // namespace
}  // namespace aakd
