// `aakd report TRAJ [TRAJ...] --model URDF [--actuators FILE] -o report.html`: one self-contained HTML file with a
// 3D replay and plots of plans and execution logs (docs/report.md).
#include <filesystem>
#include <memory>

#include "cli/report_output.hpp"
#include "cli/verbs.hpp"
#include "models/actuators.hpp"
#include "models/urdf_loader.hpp"
#include "validate/report/report_html.hpp"

namespace aakd::cli {

namespace {

struct ReportVerbOptions {
  std::vector<std::filesystem::path> trajectories;
  std::filesystem::path urdf;
  std::filesystem::path actuators;
  std::filesystem::path out;
  std::string title;
};

int run_report(const ReportVerbOptions& o) {
  const std::filesystem::path actuator_file = o.actuators.empty() ? default_actuator_file(o.urdf) : o.actuators;
  const Model model = load_model(o.urdf, actuator_file);
  const JointActuatorModel actuators(load_actuator_file(actuator_file));
  ReportOptions options;
  options.title = o.title;
  options.generator = std::string("aakd report ") + AAKD_VERSION;
  write_report_of(o.trajectories, o.urdf, model, actuators, options, o.out);
  return 0;
}

}  // namespace

void add_report_verb(CLI::App& app, ExitCode& exit_code) {
  auto options = std::make_shared<ReportVerbOptions>();
  CLI::App* report = app.add_subcommand(
      "report", "Write a self-contained HTML report (3D replay, torque envelopes, momentum, contact forces) of "
                "trajectories; the first is drawn solid, the others as ghosts");
  report->add_option("TRAJ", options->trajectories, "trajectory files (.csv with its .meta.json): plans, logs")
      ->required()
      ->check(CLI::ExistingFile);
  report->add_option("--model,--robot", options->urdf, "robot URDF the trajectories were made for")
      ->required()
      ->check(CLI::ExistingFile);
  report->add_option("--actuators", options->actuators, "actuator YAML (default: beside the URDF)")
      ->check(CLI::ExistingFile);
  report->add_option("-o,--output", options->out, "HTML file to write")->required();
  report->add_option("--title", options->title, "page title (default: motion and robot)");
  report->callback([options, &exit_code] { exit_code.value = run_report(*options); });
}

}  // namespace aakd::cli
