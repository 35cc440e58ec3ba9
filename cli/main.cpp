// The aakd command: parses arguments, dispatches to one verb, maps errors to exit codes.
#include <iostream>

#include "cli/verbs.hpp"
#include "models/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"aakd: actuation-aware kino-dynamic planning and landing control for acrobatic humanoids"};
  app.set_version_flag("--version", std::string("aakd ") + AAKD_VERSION);
  app.require_subcommand(1);
  aakd::cli::ExitCode exit_code;
  aakd::cli::add_model_verb(app, exit_code);
  aakd::cli::add_plan_verb(app, exit_code);
  aakd::cli::add_dyno_verb(app, exit_code);
  aakd::cli::add_fit_verb(app, exit_code);
  aakd::cli::add_validate_verb(app, exit_code);
  aakd::cli::add_simulate_verb(app, exit_code);
  aakd::cli::add_execute_verb(app, exit_code);
  aakd::cli::add_report_verb(app, exit_code);
  aakd::cli::add_emulate_verb(app, exit_code);
  aakd::cli::add_robot_verb(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const aakd::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return 3;
  }
  return exit_code.value;
}
