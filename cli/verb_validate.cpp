// `aakd validate TRAJ [--model URDF] [--actuators FILE] [--json] [--plot DIR] [--report FILE]`: every joint's torque against its
// torque-speed envelope at the bus voltage of each sample (docs/validate.md). Exit 0 within limits, 1 on a
// violation, 2 on bad input.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/report_output.hpp"
#include "cli/verbs.hpp"
#include "models/error.hpp"
#include "models/urdf_loader.hpp"
#include "trajectories/trajectory_io.hpp"
#include "validate/torque_validation.hpp"
#include "validate/validation_plots.hpp"

namespace aakd::cli {

namespace {

/// Above this run time the verb reports its timing on stderr.
constexpr double kReportTimingAfter_s = 1.0;

struct ValidateOptions {
  std::string trajectory;
  std::string model;
  std::string actuators;
  std::string plot_dir;
  std::string report;
  std::string regen = "charge_battery";
  double efficiency = kDefaultMotorEfficiency;
  bool no_droop = false;
  bool json = false;
};

/// --model, else the shipped URDF named after the trajectory's robot, relative to the current folder.
std::filesystem::path model_file(const ValidateOptions& o, const TrajectoryMetadata& meta) {
  if (!o.model.empty()) return o.model;
  const std::filesystem::path guess = std::filesystem::path("models/robots") / (meta.robot_name + ".urdf");
  if (!std::filesystem::exists(guess)) {
    throw InputError(o.trajectory + ": made for robot '" + meta.robot_name + "'; no " + guess.string() +
                     " here: pass its URDF with --model");
  }
  return guess;
}

std::string num(double x, int digits = 2) { return std::isfinite(x) ? fmt::format("{:.{}f}", x, digits) : "n/a"; }

nlohmann::json finite_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); }

nlohmann::json to_json(const ValidateOptions& o, const Trajectory& traj, const TorqueValidation& r,
                       const std::vector<std::filesystem::path>& plots) {
  nlohmann::json joints = nlohmann::json::array();
  for (const JointValidation& j : r.joints) {
    nlohmann::json intervals = nlohmann::json::array();
    for (const ViolationInterval& iv : j.violations) {
      intervals.push_back({{"first_sample", iv.first_sample}, {"last_sample", iv.last_sample},
                           {"start_s", iv.start_s}, {"end_s", iv.end_s}, {"worst_excess_Nm", iv.worst_excess_Nm},
                           {"worst_sample", iv.worst_sample}, {"worst_time_s", r.time[iv.worst_sample]}});
    }
    joints.push_back({{"joint", j.joint}, {"worst_margin_Nm", j.worst_margin_Nm}, {"worst_sample", j.worst_sample},
                      {"worst_time_s", j.worst_time_s}, {"worst_speed_rad_s", j.worst_speed_rad_s},
                      {"worst_voltage_V", j.worst_voltage_V}, {"worst_torque_Nm", j.worst_torque_Nm},
                      {"worst_limit_Nm", j.worst_limit_Nm}, {"max_abs_torque_Nm", j.max_abs_torque_Nm},
                      {"max_abs_speed_rad_s", j.max_abs_speed_rad_s},
                      {"max_approximation_error_Nm", finite_or_null(j.max_approximation_error_Nm)},
                      {"violations", intervals}});
  }
  nlohmann::json plot_files = nlohmann::json::array();
  for (const auto& p : plots) plot_files.push_back(p.string());
  return {{"trajectory", o.trajectory},
          {"kind", std::string(to_string(traj.metadata.kind))},
          {"robot", traj.metadata.robot_name},
          {"samples", traj.samples()},
          {"duration_s", traj.time[traj.samples() - 1] - traj.time[0]},
          {"judged_torques", r.kind == TrajectoryKind::Plan ? "inverse dynamics" : "log tau channel"},
          {"tolerance", {{"abs_Nm", r.options.tolerance_abs_Nm}, {"rel", r.options.tolerance_rel}}},
          {"motor_efficiency", r.options.motor_efficiency},
          {"battery_droop", r.options.battery_droop},
          {"min_voltage_V", r.min_voltage_V},
          {"min_voltage_time_s", r.time[r.min_voltage_sample]},
          {"unattainable_power_samples", r.unattainable_power_samples},
          {"max_base_residual_force_N", finite_or_null(r.max_base_residual_force_N)},
          {"max_base_residual_moment_Nm", finite_or_null(r.max_base_residual_moment_Nm)},
          {"max_discretization_gap_Nm", finite_or_null(r.max_discretization_gap_Nm)},
          {"max_contact_position_error_m", finite_or_null(r.max_contact_position_error_m)},
          {"notes", r.notes},
          {"joints", joints},
          {"violation_intervals", r.violation_count()},
          {"ok", r.ok()},
          {"plots", plot_files}};
}

void print_table(const ValidateOptions& o, const Trajectory& traj, const TorqueValidation& r) {
  const bool plan = r.kind == TrajectoryKind::Plan;
  std::cout << fmt::format("{}: {} of '{}', {} samples over {:.3f} s; judged: {}\n", o.trajectory,
                           to_string(traj.metadata.kind), traj.metadata.robot_name, traj.samples(),
                           traj.time[traj.samples() - 1] - traj.time[0],
                           plan ? "exact inverse-dynamics torques" : "the log's tau channel");
  std::cout << fmt::format("bus: lowest {} V at t = {} s (η = {}, droop {}); tolerance max({} N·m, {} %)\n",
                           num(r.min_voltage_V), num(r.time[r.min_voltage_sample], 3), r.options.motor_efficiency,
                           r.options.battery_droop ? "on" : "off", r.options.tolerance_abs_Nm,
                           100 * r.options.tolerance_rel);
  if (std::isfinite(r.max_base_residual_force_N)) {
    std::cout << fmt::format("dynamic consistency: base residual ≤ {} N, {} N·m; contact points within {} mm\n",
                             num(r.max_base_residual_force_N, 1), num(r.max_base_residual_moment_Nm, 1),
                             num(1e3 * r.max_contact_position_error_m, 1));
  }
  if (std::isfinite(r.max_discretization_gap_Nm)) {
    std::cout << fmt::format("discretization: knot and interval-midpoint torques within {} N·m ({} at t = {} s)\n",
                             num(r.max_discretization_gap_Nm, 1), r.joints[r.discretization_gap_joint].joint,
                             num(r.time[r.discretization_gap_sample], 3));
  }
  for (const std::string& note : r.notes) std::cout << "note: " << note << "\n";
  std::cout << fmt::format("{:<22} {:>11} {:>8} {:>10} {:>8} {:>9} {:>9} {:>9} {:>5}\n", "joint", "margin N·m",
                           "at t s", "speed r/s", "bus V", "τ N·m", "limit", "|ex−ap|", "viol");
  for (const JointValidation& j : r.joints) {
    std::cout << fmt::format("{:<22} {:>11} {:>8} {:>10} {:>8} {:>9} {:>9} {:>9} {:>5}\n", j.joint,
                             num(j.worst_margin_Nm), num(j.worst_time_s, 3), num(j.worst_speed_rad_s),
                             num(j.worst_voltage_V, 1), num(j.worst_torque_Nm), num(j.worst_limit_Nm),
                             num(j.max_approximation_error_Nm), j.violations.size());
  }
  for (const JointValidation& j : r.joints) {
    for (const ViolationInterval& iv : j.violations) {
      std::cout << fmt::format("violation: {} from t = {:.3f} to {:.3f} s (samples {}–{}), worst {:.2f} N·m beyond "
                               "the limit at t = {:.3f} s\n",
                               j.joint, iv.start_s, iv.end_s, iv.first_sample, iv.last_sample, iv.worst_excess_Nm,
                               r.time[iv.worst_sample]);
    }
  }
  for (int k : r.unattainable_power_samples) {
    std::cout << fmt::format("violation: the battery cannot deliver {:.0f} W at t = {:.3f} s\n", r.bus_power_W[k],
                             r.time[k]);
  }
  const JointValidation& w = r.worst_joint();
  if (r.ok()) {
    std::cout << fmt::format("PASS: all {} joints within limits; smallest margin {:.2f} N·m ({} at t = {:.3f} s)\n",
                             r.joints.size(), w.worst_margin_Nm, w.joint, w.worst_time_s);
  } else {
    int joints_violating = 0;
    for (const JointValidation& j : r.joints) joints_violating += !j.violations.empty();
    std::cout << fmt::format("FAIL: {} violation intervals on {} joints{}; worst {} by {:.2f} N·m at t = {:.3f} s\n",
                             r.violation_count(), joints_violating,
                             r.unattainable_power_samples.empty() ? "" : ", battery power unattainable", w.joint,
                             -w.worst_margin_Nm, w.worst_time_s);
  }
}

/// The HTML report (docs/report.md) of the trajectory, with the verdict in its header.
void write_html_report(const ValidateOptions& o, const std::filesystem::path& urdf, const Model& model,
                       const JointActuatorModel& actuators, const TorqueValidation& r) {
  ReportOptions options;
  options.generator = std::string("aakd validate ") + AAKD_VERSION;
  options.drivetrain_efficiency = r.options.motor_efficiency;
  const JointValidation& w = r.worst_joint();
  options.validation = {
      {"verdict", r.ok() ? "PASS" : "FAIL"},
      {"violation intervals", std::to_string(r.violation_count())},
      {"smallest margin", fmt::format("{:.2f} N·m ({} at t = {:.3f} s)", w.worst_margin_Nm, w.joint, w.worst_time_s)},
      {"lowest bus voltage", fmt::format("{:.1f} V at t = {:.3f} s", r.min_voltage_V, r.time[r.min_voltage_sample])}};
  const std::filesystem::path files[] = {o.trajectory};
  write_report_of(files, urdf, model, actuators, options, o.report);
}

int run_validate(const ValidateOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const Trajectory traj = read_trajectory(o.trajectory);
  const std::filesystem::path urdf = model_file(o, traj.metadata);
  const std::filesystem::path actuator_file =
      o.actuators.empty() ? default_actuator_file(urdf) : std::filesystem::path(o.actuators);
  const Model model = load_model(urdf, actuator_file);
  check_robot(traj.metadata, model, o.trajectory);
  const JointActuatorModel actuators(load_actuator_file(actuator_file));

  TorqueValidationOptions options;
  options.motor_efficiency = o.efficiency;
  options.battery_droop = !o.no_droop;
  options.regen = o.regen == "dissipate" ? RegenPolicy::kDissipate : RegenPolicy::kChargeBattery;
  const TorqueValidation result = validate_torques(model, actuators, traj, options, o.trajectory);
  std::vector<std::filesystem::path> plots;
  if (!o.plot_dir.empty()) plots = write_validation_plots(actuators, traj, result, o.plot_dir);
  if (!o.report.empty()) write_html_report(o, urdf, model, actuators, result);

  if (o.json) {
    std::cout << to_json(o, traj, result, plots).dump(2) << "\n";
  } else {
    print_table(o, traj, result);
    if (!plots.empty()) std::cout << fmt::format("wrote {} plots to {}\n", plots.size(), o.plot_dir);
  }
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (elapsed_s > kReportTimingAfter_s) {
    std::cerr << fmt::format("validated {} samples in {:.2f} s\n", traj.samples(), elapsed_s);
  }
  return result.ok() ? 0 : 1;
}

}  // namespace

void add_validate_verb(CLI::App& app, ExitCode& exit_code) {
  auto o = std::make_shared<ValidateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "validate", "Check a plan's or a log's joint torques against the torque-speed envelope with battery droop");
  cmd->add_option("TRAJ", o->trajectory, "trajectory CSV (plan or log; its .meta.json beside it)")->required();
  cmd->add_option("--model", o->model, "robot URDF (default: models/robots/<robot>.urdf in the current folder)");
  cmd->add_option("--actuators", o->actuators, "actuator YAML (default: beside the URDF)");
  cmd->add_option("--plot", o->plot_dir, "write one SVG per joint into this folder");
  cmd->add_option("--report", o->report, "also write the HTML report (docs/report.md) to this file");
  cmd->add_option("--efficiency", o->efficiency, "motor efficiency η in P = Σ q̇τ/η")
      ->check(CLI::Range(0.01, 1.0));
  cmd->add_option("--regen", o->regen, "braking power: charge_battery or dissipate")
      ->check(CLI::IsMember({"charge_battery", "dissipate"}));
  cmd->add_flag("--no-droop", o->no_droop, "judge every sample at the battery's open-circuit voltage");
  cmd->add_flag("--json", o->json, "print the result as JSON on stdout");
  cmd->callback([o, &exit_code] { exit_code.value = run_validate(*o); });
}

}  // namespace aakd::cli
