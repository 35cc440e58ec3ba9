// `aakd plan MOTION.yaml [-o OUT.csv] [--planner kd|aakd] [--report FILE] [--json] [--quiet]`: solve the KD/AAKD
// NLP with Ipopt.
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/report_output.hpp"
#include "cli/verbs.hpp"
#include "models/urdf_loader.hpp"
#include "problems/kd_problem.hpp"
#include "trajectories/trajectory_io.hpp"

namespace aakd::cli {

namespace {

struct PlanOptions {
  std::string motion;
  std::string output;
  std::string planner;
  std::string actuators;
  std::string report;
  bool json = false;
  bool quiet = false;
};

int run_plan(const PlanOptions& options) {
  MotionSpec spec = load_motion_spec(options.motion);
  if (options.planner == "kd") spec.planner = PlannerKind::KD;
  if (options.planner == "aakd") spec.planner = PlannerKind::AAKD;
  const std::filesystem::path actuator_file =
      options.actuators.empty() ? default_actuator_file(spec.robot) : std::filesystem::path(options.actuators);
  const Model model = load_model(spec.robot, actuator_file);
  const ActuatorSet actuators = load_actuator_file(actuator_file);
  const std::string output = options.output.empty() ? spec.name + ".csv" : options.output;

  if (!options.quiet) {
    std::cerr << fmt::format("plan {} with {} on {} ({} knots of {:.3f} s)\n", spec.name, to_string(spec.planner),
                             model.name, spec.num_knots(), spec.knot_dt_s);
    std::cerr << fmt::format("{:>5} {:>14} {:>11} {:>11} {:>9}\n", "iter", "objective", "inf_pr", "inf_du",
                             "elapsed");
  }
  int solves_started = 0;
  const ProgressCallback progress = [&](const IterationProgress& p) {
    if (p.iteration == 0 && ++solves_started > 1 && !options.quiet) {
      std::cerr << fmt::format("-- refinement round {}: torque model re-expanded about the last solution\n",
                               solves_started - 1);
    }
    if (!options.quiet) {
      std::cerr << fmt::format("{:>5} {:>14.6e} {:>11.3e} {:>11.3e} {:>8.2f}s{}\n", p.iteration, p.objective,
                               p.primal_infeasibility, p.dual_infeasibility, p.elapsed_s,
                               p.restoration_phase ? " (restoration)" : "");
    }
    return true;
  };
  const PlanResult result = plan_motion(model, spec, actuators, progress);
  const bool ok = result.solve.succeeded();
  const auto refinement = result.trajectory.metadata.notes.find("refinement");
  if (!options.quiet && refinement != result.trajectory.metadata.notes.end()) std::cerr << refinement->second;
  if (ok) write_trajectory(result.trajectory, output);
  if (ok && !options.report.empty()) {
    ReportOptions report;
    report.generator = std::string("aakd plan ") + AAKD_VERSION;
    report.validation = {{"solver", fmt::format("{} ({}), {} iterations, {:.1f} s", to_string(result.solve.status),
                                                result.solve.ipopt_status, result.solve.iterations,
                                                result.solve.wall_time_s)}};
    const std::filesystem::path files[] = {output};
    write_report_of(files, spec.robot, model, JointActuatorModel(actuators), report, options.report);
  }

  if (options.json) {
    // Recorded per AAKD solve; a KD plan has none (null, not a residual of 0).
    const auto base_residual = [&](double RefinementRound::*field) {
      return result.rounds.empty() ? nlohmann::json(nullptr) : nlohmann::json(result.rounds.back().*field);
    };
    nlohmann::json out = {{"motion", spec.name},
                          {"planner", to_string(spec.planner)},
                          {"status", std::string(to_string(result.solve.status))},
                          {"ipopt_status", result.solve.ipopt_status},
                          {"succeeded", ok},
                          {"iterations", result.solve.iterations},
                          {"solve_time_s", result.solve.wall_time_s},
                          {"objective", result.solve.objective},
                          {"primal_infeasibility", result.solve.primal_infeasibility},
                          {"refinement_rounds", result.refinement_rounds},
                          {"torque_model_error_Nm", result.torque_model_error_Nm},
                          {"base_residual_force_N", base_residual(&RefinementRound::base_force_N)},
                          {"base_residual_moment_Nm", base_residual(&RefinementRound::base_moment_Nm)},
                          {"refinement_failure", result.refinement_failure},
                          {"worst_constraint", {{"set", result.solve.worst.constraint_set},
                                                {"row", result.solve.worst.row},
                                                {"knot", result.solve.worst.knot},
                                                {"violation", result.solve.worst.violation}}},
                          {"output", ok ? output : ""}};
    std::cout << out.dump(2) << "\n";
  } else {
    std::cout << fmt::format("{}: {} ({}), {} iterations, {:.3f} s, objective {:.6g}\n", spec.name,
                             ok ? "solved" : "FAILED", result.solve.ipopt_status, result.solve.iterations,
                             result.solve.wall_time_s, result.solve.objective);
    if (ok && spec.planner == PlannerKind::AAKD) {
      std::cout << fmt::format("AAKD torque model within {:.2f} N·m of the exact inverse dynamics after {} refinement "
                               "round(s)\n", result.torque_model_error_Nm, result.refinement_rounds);
    }
    if (ok) {
      std::cout << fmt::format("wrote {} ({} samples)\n", output, result.trajectory.samples());
    } else {
      std::cout << "no trajectory written: " << result.solve.summary() << "\n";
    }
  }
  return ok ? 0 : 1;
}

}  // namespace

void add_plan_verb(CLI::App& app, ExitCode& exit_code) {
  auto options = std::make_shared<PlanOptions>();
  CLI::App* plan = app.add_subcommand("plan", "Plan a motion: the KD / AAKD trajectory optimisation, solved with Ipopt");
  plan->add_option("MOTION", options->motion, "motion spec YAML (docs/motion-spec.md)")->required();
  plan->add_option("-o,--output", options->output, "trajectory to write (CSV + .meta.json; default NAME.csv)");
  plan->add_option("--planner", options->planner, "override the spec's planner")
      ->check(CLI::IsMember({"kd", "aakd"}));
  plan->add_option("--actuators", options->actuators, "actuator YAML (default: beside the robot URDF)");
  plan->add_option("--report", options->report, "also write the HTML report (docs/report.md) of the plan");
  plan->add_flag("--json", options->json, "print the result as JSON on stdout");
  plan->add_flag("--quiet", options->quiet, "no per-iteration progress on stderr");
  plan->callback([options, &exit_code] { exit_code.value = run_plan(*options); });
}

}  // namespace aakd::cli
