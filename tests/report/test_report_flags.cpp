// `--report FILE` on validate, simulate and execute (plan's is exercised by scripts/demo.sh, its solve takes minutes):
// each writes the same self-contained page as `aakd report`, with the run's trajectories in it and its verdict in
// the header, and keeps stdout clean for --json.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "models/io.hpp"
#include "tests/validate/validate_fixtures.hpp"
#include "trajectories/trajectory_io.hpp"

namespace aakd {
namespace {

namespace fs = std::filesystem;

class ReportFlags : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("aakd_report_flags_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    plan_ = dir_ / "stand.csv";
    write_trajectory(test::standing_plan(load_model(test::kHumanoidUrdf), 35), plan_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Runs `aakd ARGS`; returns the exit code, with stdout in out_.
  int aakd(const std::string& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = std::string(AAKD_BINARY_DIR) + "/cli/aakd " + args + " > " + out.string() + " 2> " +
                            err.string();
    const int status = std::system(cmd.c_str());
    out_ = read_text_file(out);
    err_ = read_text_file(err);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  /// The report's embedded data (the JSON the page draws).
  static nlohmann::json report_data(const fs::path& html) {
    const std::string page = read_text_file(html);
    const std::string open = "<script type=\"application/json\" id=\"aakd-data\">";
    const size_t begin = page.find(open);
    EXPECT_NE(begin, std::string::npos) << html;
    const size_t end = page.find("</script>", begin);
    return nlohmann::json::parse(page.substr(begin + open.size(), end - begin - open.size()));
  }

  static std::vector<std::string> files_of(const nlohmann::json& data) {
    std::vector<std::string> files;
    for (const auto& t : data["trajectories"]) files.push_back(fs::path(t["file"].get<std::string>()).filename());
    return files;
  }

  static std::string header_value(const nlohmann::json& data, const std::string& name) {
    for (const auto& row : data["validation"]) {
      if (row[0] == name) return row[1];
    }
    return "";
  }

  fs::path dir_, plan_;
  std::string out_, err_;
};

TEST_F(ReportFlags, ValidateWritesTheReportAndKeepsJsonClean) {
  const fs::path html = dir_ / "validate.html";
  ASSERT_EQ(aakd("validate " + plan_.string() + " --model " + test::kHumanoidUrdf + " --json --report " +
                 html.string()),
            0)
      << out_ << err_;
  EXPECT_TRUE(nlohmann::json::accept(out_)) << out_;
  const nlohmann::json data = report_data(html);
  EXPECT_EQ(files_of(data), std::vector<std::string>{"stand.csv"});
  EXPECT_EQ(header_value(data, "verdict"), "PASS");
  EXPECT_NE(err_.find("report: " + html.string()), std::string::npos) << err_;
}

TEST_F(ReportFlags, SimulateReportsTheLogOverThePlan) {
  const fs::path html = dir_ / "sim.html", log = dir_ / "stand.sim.csv";
  ASSERT_EQ(aakd("simulate " + plan_.string() + " --model " + test::kHumanoidUrdf + " -o " + log.string() +
                 " --report " + html.string()),
            0)
      << out_ << err_;
  const nlohmann::json data = report_data(html);
  EXPECT_EQ(files_of(data), (std::vector<std::string>{"stand.sim.csv", "stand.csv"}));
  EXPECT_EQ(data["trajectories"][0]["kind"], "log");
  EXPECT_EQ(header_value(data, "simulation"), "only the feet touched the terrain");
}

TEST_F(ReportFlags, ExecuteLogsBesideThePlanWhenOnlyAReportIsAsked) {
  const fs::path html = dir_ / "exec.html";
  const int code = aakd("execute " + plan_.string() + " --sim --model " + test::kHumanoidUrdf + " --report " +
                        html.string());
  ASSERT_TRUE(code == 0 || code == 1) << out_ << err_;  // the verdict is the landing's; the report is written either way
  EXPECT_TRUE(fs::exists(dir_ / "stand.exec.csv")) << out_;
  const nlohmann::json data = report_data(html);
  EXPECT_EQ(files_of(data), (std::vector<std::string>{"stand.exec.csv", "stand.csv"}));
  EXPECT_NE(header_value(data, "landing"), "");
}

TEST_F(ReportFlags, ACampaignRefusesAReport) {
  EXPECT_EQ(aakd("execute " + plan_.string() + " --sim --trials 2 --model " + test::kHumanoidUrdf + " --report " +
                 (dir_ / "x.html").string()),
            2);
  EXPECT_NE(err_.find("--report"), std::string::npos) << err_;
  EXPECT_FALSE(fs::exists(dir_ / "x.html"));
}

}  // namespace
}  // namespace aakd
