// `aakd validate` end to end: trajectory files on disk, the CLI's exit codes, table, JSON and plots.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "models/io.hpp"
#include "tests/validate/validate_fixtures.hpp"
#include "trajectories/trajectory_io.hpp"

namespace aakd {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

class ValidateCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("aakd_validate_cli_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  CliRun run(const std::string& args) const {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = std::string(AAKD_BINARY_DIR) + "/cli/aakd validate " + args + " > " + out.string() +
                            " 2> " + err.string();
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = read_text_file(out);
    r.err = read_text_file(err);
    return r;
  }
  std::string model_args() const { return " --model " + test::kHumanoidUrdf; }

  fs::path dir_;
};

Model humanoid() { return load_model(test::kHumanoidUrdf); }

TEST_F(ValidateCliTest, StandingPlanPasses) {
  const Model model = humanoid();
  const fs::path plan = dir_ / "stand.csv";
  write_trajectory(test::standing_plan(model, 35), plan);
  const CliRun r = run(plan.string() + model_args());
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("PASS: all 16 joints within limits"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("left_knee"), std::string::npos);
}

TEST_F(ValidateCliTest, ForcePulseFailsWithIntervalJsonAndPlots) {
  const Model model = humanoid();
  Trajectory traj = test::standing_plan(model, 35);
  // Thirty times the standing forces on every foot contact at samples 10..12 (about 30 body weights): the legs
  // cannot hold it, and nothing else in the plan is near a limit.
  for (int k = 10; k <= 12; ++k) traj.contact_f_W.row(k) *= 30;
  const fs::path plan = dir_ / "push.csv";
  write_trajectory(traj, plan);
  const fs::path plots = dir_ / "plots";
  const CliRun r = run(plan.string() + model_args() + " --json --plot " + plots.string());
  ASSERT_EQ(r.exit_code, 1) << r.out << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["ok"].get<bool>());
  EXPECT_EQ(j["kind"], "plan");
  int intervals = 0;
  for (const auto& joint : j["joints"]) {
    for (const auto& iv : joint["violations"]) {
      ++intervals;
      EXPECT_EQ(iv["first_sample"], 10) << joint["joint"];
      EXPECT_EQ(iv["last_sample"], 12) << joint["joint"];
      EXPECT_DOUBLE_EQ(iv["start_s"].get<double>(), 10 * test::kFixtureDt_s);
    }
  }
  EXPECT_GT(intervals, 0);
  EXPECT_EQ(j["violation_intervals"], intervals);
  EXPECT_EQ(j["plots"].size(), 16u);
  EXPECT_TRUE(fs::exists(plots / "left_knee.svg"));
  // The plain table says the same.
  const CliRun table = run(plan.string() + model_args());
  EXPECT_EQ(table.exit_code, 1);
  EXPECT_NE(table.out.find("FAIL: "), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("violation: "), std::string::npos) << table.out;
}

TEST_F(ValidateCliTest, BadInputExitsTwoNamingTheFile) {
  const Model model = humanoid();
  const fs::path plan = dir_ / "stand.csv";
  write_trajectory(test::standing_plan(model, 5), plan);

  // Another robot.
  const std::string other = std::string(AAKD_SOURCE_DIR) + "/models/robots/mit_humanoid_18dof.urdf";
  CliRun r = run(plan.string() + " --model " + other);
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find(plan.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("mit_humanoid"), std::string::npos) << r.err;

  // A corrupted data file: the checksum in the sidecar no longer matches.
  std::string csv = read_text_file(plan);
  csv[csv.size() - 3] = csv[csv.size() - 3] == '1' ? '2' : '1';
  { std::ofstream(plan, std::ios::binary) << csv; }
  r = run(plan.string() + model_args());
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find(plan.string()), std::string::npos) << r.err;

  // A missing file.
  r = run((dir_ / "nothing.csv").string() + model_args());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("nothing"), std::string::npos) << r.err;

  // A plan without contact forces.
  ChannelSet ch;
  ch.v = ch.vdot = ch.tau = true;
  TrajectoryMetadata meta = metadata_for(model, TrajectoryKind::Plan);
  meta.phase_names = {"standing"};
  Trajectory bare = make_trajectory(std::move(meta), 3, ch);
  for (int k = 0; k < 3; ++k) bare.time[k] = k * test::kFixtureDt_s;
  const fs::path bare_path = dir_ / "bare.csv";
  write_trajectory(bare, bare_path);
  r = run(bare_path.string() + model_args());
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("contact forces"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace aakd
