// End to end: the front-flip report (plan + a lagging, over-rotating execution log) opened from disk in headless
// Chromium, scrubbed to mid-flight. Checks what a person would see: the page says it is ready with no console
// errors, it drew every plot, the robot covers part of the 3D view, and the screenshot is a real picture.
// Skipped when Chromium is not installed (scripts/setup.sh chromium).
#include <gtest/gtest.h>

#include <png.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <set>

#include "models/actuators.hpp"
#include "models/io.hpp"
#include "models/urdf_loader.hpp"
#include "tests/support/front_flip_trajectory.hpp"
#include "trajectories/trajectory_io.hpp"
#include "validate/report/report_html.hpp"

namespace aakd {
namespace {

namespace fs = std::filesystem;

const fs::path kUrdf = fs::path(AAKD_SOURCE_DIR) / "models" / "robots" / "mit_humanoid.urdf";
constexpr int kWindowWidth_px = 1400;
constexpr int kWindowHeight_px = 2600;
// Virtual time the page gets to load and draw: three.js and Chart.js on a software GL need a few seconds.
constexpr int kVirtualTimeBudget_ms = 20000;
// The robot must cover a visible part of the view: a model that failed to draw covers 0, a stray marker a few
// hundred; the humanoid at this camera distance covers tens of thousands.
constexpr int kMinRobotPixels = 3000;
// A real picture of plots and a lit 3D scene has thousands of colours; a blank or single-colour page has a few.
constexpr size_t kMinDistinctColours = 500;

std::string chromium() {
  for (const char* candidate : {"/usr/bin/chromium", "/usr/bin/chromium-browser"}) {
    if (fs::exists(candidate)) return candidate;
  }
  return "";
}

/// Runs headless Chromium on `url` with extra arguments; its stdout goes to `stdout_file`.
int run_chromium(const std::string& browser, const std::string& args, const std::string& url, const fs::path& stdout_file) {
  const std::string command = browser +
                              " --headless --no-sandbox --disable-gpu --use-angle=swiftshader "
                              "--enable-unsafe-swiftshader --hide-scrollbars --window-size=" +
                              std::to_string(kWindowWidth_px) + "," + std::to_string(kWindowHeight_px) +
                              " --virtual-time-budget=" + std::to_string(kVirtualTimeBudget_ms) + " " + args + " '" +
                              url + "' > '" + stdout_file.string() + "' 2> '" + stdout_file.string() + ".stderr'";
  return std::system(command.c_str());
}

struct Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgba;
};

Image read_png(const fs::path& path) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  Image out;
  if (!png_image_begin_read_from_file(&image, path.c_str())) return out;
  image.format = PNG_FORMAT_RGBA;
  out.rgba.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, out.rgba.data(), 0, nullptr)) return {};
  out.width = static_cast<int>(image.width);
  out.height = static_cast<int>(image.height);
  return out;
}

std::string attribute(const std::string& dom, const std::string& name) {
  const std::regex re("<div id=\"status\"[^>]*\\s" + name + "=\"([^\"]*)\"");
  std::smatch m;
  return std::regex_search(dom, m, re) ? m[1].str() : "";
}

TEST(ReportBrowser, FrontFlipReportDrawsRobotAndPlotsAtMidFlight) {
  const std::string browser = chromium();
  if (browser.empty()) GTEST_SKIP() << "chromium is not installed: install it with `scripts/setup.sh chromium`";

  const Model model = load_model(kUrdf);
  const JointActuatorModel actuators(load_actuator_file(default_actuator_file(kUrdf)));
  const fs::path dir = fs::path(AAKD_BINARY_DIR) / "tests" / "report" / "front_flip_report";
  fs::remove_all(dir);
  fs::create_directories(dir);
  test::FrontFlipOptions plan_options;
  plan_options.dt_s = 0.02;
  test::FrontFlipOptions log_options;
  log_options.kind = TrajectoryKind::Log;
  log_options.dt_s = 0.004;
  log_options.time_lag_s = 0.03;
  log_options.pitch_error_rad = 0.25;
  write_trajectory(test::make_front_flip(model, actuators, plan_options), dir / "front_flip.plan.csv");
  write_trajectory(test::make_front_flip(model, actuators, log_options), dir / "front_flip.sim.csv");
  const std::vector<fs::path> files = {dir / "front_flip.plan.csv", dir / "front_flip.sim.csv"};
  ReportRobot robot{model, &actuators, load_link_visuals(kUrdf, model)};
  ReportOptions options;
  options.generator = "aakd report (tests/report/test_report_browser.cpp)";
  const fs::path html = dir / "front_flip.html";
  write_report(files, robot, options, html);

  const double mid_flight = 0.5 * (test::kFlipLiftoff_s + test::kFlipTouchdown_s);
  const std::string url = "file://" + fs::absolute(html).string() + "#t=" + std::to_string(mid_flight);

  // The page's own account, after it drew: state, errors, plots, robot pixels, replay time.
  ASSERT_EQ(run_chromium(browser, "--dump-dom", url, dir / "dom.html"), 0) << read_text_file(dir / "dom.html.stderr");
  const std::string dom = read_text_file(dir / "dom.html");
  ASSERT_EQ(attribute(dom, "data-state"), "ready") << "status: " << dom.substr(std::min(dom.find("id=\"status\""), dom.size()), 600);
  EXPECT_EQ(attribute(dom, "data-errors"), "0");
  // 16 joints × (torque over time + torque-speed plane) + CoM, orientation, momentum, normal forces, cone, voltage.
  EXPECT_EQ(attribute(dom, "data-charts"), std::to_string(2 * model.n_joints + 6));
  EXPECT_NEAR(std::stod(attribute(dom, "data-time")), mid_flight, 1e-3);
  EXPECT_GT(std::stoi(attribute(dom, "data-scene-pixels")), kMinRobotPixels);

  // The screenshot: decoded, the right size, and a real picture.
  const fs::path shot = dir / "front_flip.png";
  ASSERT_EQ(run_chromium(browser, "--screenshot='" + shot.string() + "'", url, dir / "shot.log"), 0)
      << read_text_file(dir / "shot.log.stderr");
  const Image image = read_png(shot);
  ASSERT_EQ(image.width, kWindowWidth_px);
  ASSERT_EQ(image.height, kWindowHeight_px);
  std::set<unsigned> colours;
  for (size_t i = 0; i + 3 < image.rgba.size(); i += 4) {
    colours.insert(image.rgba[i] << 16 | image.rgba[i + 1] << 8 | image.rgba[i + 2]);
  }
  EXPECT_GT(colours.size(), kMinDistinctColours);
}

}  // namespace
}  // namespace aakd
