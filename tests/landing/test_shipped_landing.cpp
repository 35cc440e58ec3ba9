// Issue 6's regression on a shipped motion, as a user runs it: `aakd plan` the lateral jump (KD, ~8 s), then
// `aakd execute --sim` lands and stands on the nominal seed, and the robustness campaign (the issue's
// perturbations) keeps its success rate. Measured when written: 49/50 on seeds 0–49, 19/20 on seeds 0–19.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace aakd {
namespace {

namespace fs = std::filesystem;

const std::string kAakd = std::string(AAKD_BINARY_DIR) + "/cli/aakd";
const std::string kMotion = std::string(AAKD_SOURCE_DIR) + "/problems/motions/lateral_jump.yaml";
const std::string kUrdf = std::string(AAKD_SOURCE_DIR) + "/models/robots/mit_humanoid.urdf";
/// Campaign trials and the rate they must reach: 20 trials at 19/20 measured; 0.8 leaves room for two more
/// failures from a different machine's round-off before the test calls it a regression.
constexpr int kTrials = 20;
constexpr double kMinSuccess = 0.8;

int shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ShippedLanding, LateralJumpKdLandsAndKeepsItsCampaignRate) {
  const fs::path dir = fs::temp_directory_path() / ("aakd_shipped_landing_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path plan = dir / "lateral_kd.csv";
  ASSERT_EQ(shell(kAakd + " plan " + kMotion + " --planner kd --quiet -o " + plan.string() + " > /dev/null 2> " +
                  (dir / "plan.err").string()),
            0)
      << read_text(dir / "plan.err");

  const fs::path nominal = dir / "nominal.json";
  const int code = shell(kAakd + " execute " + plan.string() + " --sim --model " + kUrdf + " --json > " +
                         nominal.string());
  const std::string out = read_text(nominal);
  ASSERT_TRUE(nlohmann::json::accept(out)) << out;
  const nlohmann::json run = nlohmann::json::parse(out);
  EXPECT_EQ(code, 0) << out;
  EXPECT_TRUE(run["standing"].get<bool>()) << run["reason"];
  // Measured: roll −0.006, pitch −0.0002 rad, slide 0.02 mm; the bounds are a quarter and two fifths of the
  // landing criteria's (0.2 rad, 5 cm), as in test_landing_hard.
  EXPECT_LT(std::abs(run["final_roll_rad"].get<double>()), 0.05);
  EXPECT_LT(std::abs(run["final_pitch_rad"].get<double>()), 0.05);
  EXPECT_LT(run["max_slide_m"].get<double>(), 0.02);

  const fs::path campaign = dir / "campaign.json";
  shell(kAakd + " execute " + plan.string() + " --sim --model " + kUrdf + " --trials " + std::to_string(kTrials) +
        " --json > " + campaign.string() + " 2> /dev/null");
  const std::string trials = read_text(campaign);
  ASSERT_TRUE(nlohmann::json::accept(trials)) << trials;
  const double rate = nlohmann::json::parse(trials)["success_rate"].get<double>();
  std::cout << "campaign: " << rate * 100 << " % of " << kTrials << " trials\n";
  EXPECT_GE(rate, kMinSuccess);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace aakd
