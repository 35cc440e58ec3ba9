#pragma once
/// Each verb lives in its own cli/verb_*.cpp and registers its subcommand here; main.cpp lists them.
/// A verb's callback returns the process exit code (0 ok, 1 "the thing checked failed", 2 bad input).
#include <CLI/CLI.hpp>

#include <functional>

namespace aakd::cli {

/// Set by a verb's callback; main returns it.
struct ExitCode {
  int value = 0;
};

void add_model_verb(CLI::App& app, ExitCode& exit_code);
void add_plan_verb(CLI::App& app, ExitCode& exit_code);
void add_dyno_verb(CLI::App& app, ExitCode& exit_code);
void add_fit_verb(CLI::App& app, ExitCode& exit_code);
void add_validate_verb(CLI::App& app, ExitCode& exit_code);
void add_simulate_verb(CLI::App& app, ExitCode& exit_code);
void add_execute_verb(CLI::App& app, ExitCode& exit_code);
void add_report_verb(CLI::App& app, ExitCode& exit_code);
void add_emulate_verb(CLI::App& app, ExitCode& exit_code);
void add_robot_verb(CLI::App& app, ExitCode& exit_code);

}  // namespace aakd::cli
