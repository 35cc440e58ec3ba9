#include "executor/sim/sim_run.hpp"

#include <cmath>
#include <vector>

#include "executor/sim/sensors.hpp"
#include "executor/sim/sim_log.hpp"
#include "executor/sim/simulator.hpp"

namespace aakd {

namespace {

/// A motor counts as saturated when the envelope cut its request by more than this (N·m).
constexpr double kSaturationTolerance_Nm = 1e-9;

void account_step(const Simulator& sim, RunSummary& summary) {
  const StepReport& r = sim.report();
  const Model& model = sim.model();
  summary.max_penetration_m = std::max(summary.max_penetration_m, r.max_penetration_m);
  summary.min_bus_voltage_V = std::min(summary.min_bus_voltage_V, r.bus_voltage_V);
  if (((r.tau_request - r.tau_motor).array().abs() > kSaturationTolerance_Nm).any()) ++summary.saturated_steps;
  if (!r.solver.converged) ++summary.unconverged_steps;
  if (summary.non_foot_contact) return;
  for (int c : sim.contact_points()) {
    if (model.contacts[c].role == ContactRole::Collision && r.contact_normal_force_N[c] > 0) {
      summary.non_foot_contact = true;
      summary.first_non_foot_contact = model.contacts[c].name;
      summary.first_non_foot_contact_time_s = sim.time();
      return;
    }
  }
}

}  // namespace

RunSummary run_simulation(Simulator& sim, SensorModel& sensors, Controller& controller, const RunOptions& options,
                          SimLogWriter* log) {
  const Model& model = sim.model();
  const double dt = sim.time_step();
  std::vector<JointCommand> commands(model.n_joints);
  SensorReadings readings;
  RunSummary summary;
  summary.min_bus_voltage_V = sim.bus_voltage();

  sensors.record(sim);
  sensors.read(readings);
  controller.start(readings);
  if (log) log->append(sim, commands, readings);
  const double start = sim.time();
  double next_control = start;
  double next_progress = start;
  // Half a step of slack so that a period that is a multiple of dt is honoured exactly despite rounding.
  const double slack = 0.5 * dt;
  const int steps = static_cast<int>(std::lround(options.duration_s / dt));
  for (int k = 0; k < steps; ++k) {
    if (sim.time() + slack >= next_control) {
      sensors.read(readings);
      controller.update(readings, commands);
      next_control += controller.period_s();
    }
    sim.step(commands);
    sensors.record(sim);
    // A row holds the state after the step with the commands, torques and forces of that step.
    if (log && (k + 1) % options.log_every == 0) log->append(sim, commands, readings);
    account_step(sim, summary);
    ++summary.steps;
    if (options.progress && sim.time() + slack >= next_progress) {
      options.progress(sim.time());
      next_progress += options.progress_period_s;
    }
    if (options.stop_when_finished && controller.finished()) break;
  }
  summary.simulated_s = sim.time() - start;
  summary.final_q = sim.q();
  return summary;
}

}  // namespace aakd
