#pragma once
/// Each verb lives in its own cli/verb_*.cpp and registers its subcommand here; main.cpp lists them.
/// A verb's callback returns the process exit code (0 ok, 1 "the thing checked failed", 2 bad input).
#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <string>

namespace aakd::cli {

/// `file` with its extension replaced by `suffix` ("run.csv", ".sim.csv" → "run.sim.csv"): where a verb writes its
/// log when -o names none.
inline std::filesystem::path log_beside(const std::filesystem::path& file, const std::string& suffix) {
  std::filesystem::path out = file;
  out.replace_extension();
  return out.string() + suffix;
}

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
