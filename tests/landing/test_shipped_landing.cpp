// Issue 6's regression on shipped motions, as a user runs them: `aakd plan` the lateral and the forward jump (KD), the
// lateral jump and the 180° spin (AAKD, ~20–40 s each), then `aakd execute --sim` lands and stands on the nominal
// seed, and the robustness campaign (the issue's perturbations, seeds 0–19) keeps its success rate. Measured
// (session 7): 20/20 for both KD jumps, the AAKD lateral jump and the spin. The spin made 17–18/20 with the MPC's
// reference at the touchdown yaw and the 0.6 friction pyramid, 6/20 before the estimator's no-slip gate and the push as
// a force (the KD forward jump 17/20); with the paper's centroidal task instead of the CoM task (LandingMiddleTask)
// the forward jump made 15/20.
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
/// Campaign trials, and the rate they must reach: the issue's 90 % (20/20 measured; room for two failures from a
/// different machine's round-off).
constexpr int kTrials = 20;
constexpr double kIssueSuccess = 0.9;
/// Foot slide on the nominal seed (the criterion is 5 cm): the jumps slide < 0.1 mm; the spin's feet pivot 1.0 cm
/// while the landing stops its 3.6 N·m·s of yaw (2.8 cm with the reference at the touchdown yaw).
constexpr double kMaxSlide_m = 0.02;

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

/// Plans `motion` (problems/motions/MOTION.yaml) with `planner` (kd | aakd), executes it on the nominal seed (feet
/// sliding less than `max_slide_m`) and runs the campaign, which must reach `min_success`.
void expect_lands_and_keeps_campaign_rate(const std::string& motion, const std::string& planner, double max_slide_m,
                                          double min_success) {
  const fs::path dir =
      fs::temp_directory_path() / ("aakd_shipped_landing_" + motion + planner + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path plan = dir / (motion + "_" + planner + ".csv");
  ASSERT_EQ(shell(kAakd + " plan " + kMotions + motion + ".yaml --planner " + planner + " --quiet -o " + plan.string() +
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
  // The tilt bound is a quarter of the landing criterion's (0.2 rad), as in test_landing_hard.
  EXPECT_LT(std::abs(run["final_roll_rad"].get<double>()), 0.05);
  EXPECT_LT(std::abs(run["final_pitch_rad"].get<double>()), 0.05);
  EXPECT_LT(run["max_slide_m"].get<double>(), max_slide_m);

  const fs::path campaign = dir / "campaign.json";
  shell(kAakd + " execute " + plan.string() + " --sim --model " + kUrdf + " --trials " + std::to_string(kTrials) +
        " --json > " + campaign.string() + " 2> /dev/null");
  const std::string trials = read_text(campaign);
  ASSERT_TRUE(nlohmann::json::accept(trials)) << trials;
  const double rate = nlohmann::json::parse(trials)["success_rate"].get<double>();
  std::cout << motion << " campaign: " << rate * 100 << " % of " << kTrials << " trials\n";
  EXPECT_GE(rate, min_success);
  fs::remove_all(dir);
}

TEST(ShippedLanding, LateralJumpKdLandsAndKeepsItsCampaignRate) {
  expect_lands_and_keeps_campaign_rate("lateral_jump", "kd", kMaxSlide_m, kIssueSuccess);
}

TEST(ShippedLanding, ForwardJumpKdLandsAndKeepsItsCampaignRate) {
  expect_lands_and_keeps_campaign_rate("forward_jump", "kd", kMaxSlide_m, kIssueSuccess);
}

TEST(ShippedLanding, LateralJumpAakdLandsAndKeepsItsCampaignRate) {
  expect_lands_and_keeps_campaign_rate("lateral_jump", "aakd", kMaxSlide_m, kIssueSuccess);
}

TEST(ShippedLanding, Spin180AakdLandsAndKeepsItsCampaignRate) {
  expect_lands_and_keeps_campaign_rate("spin180", "aakd", kMaxSlide_m, kIssueSuccess);
}

}  // namespace
}  // namespace aakd
