// Issue 6's regression on shipped motions, as a user runs them: `aakd plan` the lateral and the forward jump (KD,
// ~8 s and ~30 s), then `aakd execute --sim` lands and stands on the nominal seed, and the robustness campaign (the
// issue's perturbations) keeps its success rate. Measured on seeds 0–19: lateral 19/20 (49/50 on seeds 0–49);
// forward 17/20 with the landing's CoM task (LandingMiddleTask::CenterOfMass), 15/20 with the paper's centroidal
// task, which this test therefore rejects.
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
const std::string kMotions = std::string(AAKD_SOURCE_DIR) + "/problems/motions/";
const std::string kUrdf = std::string(AAKD_SOURCE_DIR) + "/models/robots/mit_humanoid.urdf";
/// Campaign trials and the rate they must reach: 0.8 leaves the lateral jump (19/20) room for two more failures
/// from a different machine's round-off, the forward jump (17/20) for one.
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

/// Plans `motion` (problems/motions/MOTION.yaml) with KD, executes it on the nominal seed and runs the campaign.
void expect_lands_and_keeps_campaign_rate(const std::string& motion) {
  const fs::path dir = fs::temp_directory_path() / ("aakd_shipped_landing_" + motion + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path plan = dir / (motion + "_kd.csv");
  ASSERT_EQ(shell(kAakd + " plan " + kMotions + motion + ".yaml --planner kd --quiet -o " + plan.string() +
                  " > /dev/null 2> " + (dir / "plan.err").string()),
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
  // Measured: lateral roll −0.006, pitch −0.0002 rad, slide 0.02 mm; forward |roll|, |pitch| ≤ 0.01 rad, no slide.
  // The bounds are a quarter and two fifths of the landing criteria's (0.2 rad, 5 cm), as in test_landing_hard.
  EXPECT_LT(std::abs(run["final_roll_rad"].get<double>()), 0.05);
  EXPECT_LT(std::abs(run["final_pitch_rad"].get<double>()), 0.05);
  EXPECT_LT(run["max_slide_m"].get<double>(), 0.02);

  const fs::path campaign = dir / "campaign.json";
  shell(kAakd + " execute " + plan.string() + " --sim --model " + kUrdf + " --trials " + std::to_string(kTrials) +
        " --json > " + campaign.string() + " 2> /dev/null");
  const std::string trials = read_text(campaign);
  ASSERT_TRUE(nlohmann::json::accept(trials)) << trials;
  const double rate = nlohmann::json::parse(trials)["success_rate"].get<double>();
  std::cout << motion << " campaign: " << rate * 100 << " % of " << kTrials << " trials\n";
  EXPECT_GE(rate, kMinSuccess);
  fs::remove_all(dir);
}

TEST(ShippedLanding, LateralJumpKdLandsAndKeepsItsCampaignRate) {
  expect_lands_and_keeps_campaign_rate("lateral_jump");
}

TEST(ShippedLanding, ForwardJumpKdLandsAndKeepsItsCampaignRate) {
  expect_lands_and_keeps_campaign_rate("forward_jump");
}

}  // namespace
}  // namespace aakd
